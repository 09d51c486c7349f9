#include "common/error.h"

#include <mujoco/mujoco.h>

#include <cstdio>

namespace crowdbench {

std::string OneLine(std::string text) {
  for (char& c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return text;
}

namespace internal {
void ThrowError(const std::string& message) { throw Error(message); }
}  // namespace internal

namespace {
void MujocoError(const char* msg) { throw Error(std::string("MuJoCo: ") + msg); }
void MujocoWarning(const char* msg) { std::fprintf(stderr, "warning: MuJoCo: %s\n", msg); }
}  // namespace

void InstallMujocoErrorHandlers() {
  mju_user_error = MujocoError;
  mju_user_warning = MujocoWarning;
}

}  // namespace crowdbench
