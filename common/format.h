#pragma once
#include <cstdio>
#include <string>

namespace crowdbench {

/// printf-style formatting into a std::string (for MJCF, CSV and tables).
template <typename... Args>
std::string Format(const char* fmt, Args... args) {
  const int n = std::snprintf(nullptr, 0, fmt, args...);
  std::string out(n > 0 ? n : 0, '\0');
  std::snprintf(out.data(), out.size() + 1, fmt, args...);
  return out;
}

}  // namespace crowdbench
