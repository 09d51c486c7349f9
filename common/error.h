#pragma once
// Errors of the bench: one exception type, thrown by one checking macro, with a message that
// says what went wrong and where (file, key path, line) so a user can act on one line.

#include <sstream>
#include <stdexcept>
#include <string>

namespace crowdbench {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace internal {
[[noreturn]] void ThrowError(const std::string& message);
}  // namespace internal

/// Routes MuJoCo's mju_user_error into crowdbench::Error and its warnings to stderr.
/// Idempotent; call before the first MuJoCo call.
void InstallMujocoErrorHandlers();

}  // namespace crowdbench

/// Throws crowdbench::Error with the streamed message unless `cond` holds:
///   CB_CHECK(speed > 0, "agents[" << i << "].speed_mps must be > 0, got " << speed);
#define CB_CHECK(cond, msg)                                   \
  do {                                                        \
    if (!(cond)) {                                            \
      std::ostringstream cb_check_stream_;                    \
      cb_check_stream_ << msg;                                \
      ::crowdbench::internal::ThrowError(cb_check_stream_.str()); \
    }                                                         \
  } while (false)

#define CB_FAIL(msg) CB_CHECK(false, msg)
