#pragma once
// Errors of the bench: one exception type, thrown by one checking macro, with a message that
// says what went wrong and where (file, key path, line) so a user can act on one line.

#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace crowdbench {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An error about one entry of a configuration, named structurally by its key path relative to
/// the configuration that was checked ("events[3]", "groups[1].agents", "flows[0].source").
/// The scenario reader puts the entry's file position in front of the message from `key_path`;
/// nobody parses the text. what() is "KEY_PATH: MESSAGE" for callers that only print it.
class ConfigError : public Error {
 public:
  ConfigError(std::string key_path, std::string message)
      : Error(key_path.empty() ? message : key_path + ": " + message),
        key_path_(std::move(key_path)),
        message_(std::move(message)) {}
  const std::string& key_path() const { return key_path_; }
  /// The message without the key path.
  const std::string& message() const { return message_; }

 private:
  std::string key_path_, message_;
};

/// `text` with control characters (newline, NUL's neighbours, escape, …) shown as '?', so that
/// a message that quotes a user's text stays one line.
std::string OneLine(std::string text);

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

/// Throws crowdbench::ConfigError about the entry at `key_path` unless `cond` holds:
///   CB_CHECK_KEY(g.agent_ids.size() >= 2, "groups[" << i << "]", "needs at least two agents");
#define CB_CHECK_KEY(cond, key_path, msg)                                          \
  do {                                                                             \
    if (!(cond)) {                                                                 \
      std::ostringstream cb_key_stream_, cb_msg_stream_;                           \
      cb_key_stream_ << key_path;                                                  \
      cb_msg_stream_ << msg;                                                       \
      throw ::crowdbench::ConfigError(cb_key_stream_.str(), cb_msg_stream_.str()); \
    }                                                                              \
  } while (false)

#define CB_FAIL_KEY(key_path, msg) CB_CHECK_KEY(false, key_path, msg)
