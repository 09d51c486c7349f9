#include "common/error.h"

#include <mujoco/mujoco.h>

#include <cstdio>

namespace crowdbench {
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
