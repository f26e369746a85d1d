#pragma once
// One error type for the whole toolkit. Its message always names the stage and,
// where they apply, the file, the key and the offending value, so that a user sees
// one line that says what to fix. Tools map Error::code() to the process exit code.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace noctua {

// Documented process exit codes (README "Exit codes").
enum class ExitCode : int {
  kOk = 0,
  kRuntime = 1,       // I/O failure, corrupt file, algorithm failure
  kUsage = 2,         // bad command line, bad config, invalid option value
  kSomeFramesFailed = 3,
};

class Error : public std::runtime_error {
 public:
  Error(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ExitCode code() const { return code_; }

 private:
  ExitCode code_;
};

// Values longer than this are cut (with "... (N bytes)") wherever a message prints
// one: a hostile file must not turn one error line into megabytes of stderr.
inline constexpr size_t kMaxShownValue = 200;
std::string shorten_value(const std::string& value);

// JSON (every sidecar, manifest and log) holds UTF-8 only: names that are not
// valid UTF-8 are refused where they enter, and shown with escape_bytes.
bool is_utf8(const std::string& s);
// `s` with control bytes and bytes that are not part of valid UTF-8 as \xHH.
std::string escape_bytes(const std::string& s);

// Builders that keep message shapes uniform:
//   "<stage>: <file>: <key> = <value>: <what>"  (empty parts are left out; the
//   value is shortened as above)
std::string format_message(const std::string& stage, const std::string& file,
                           const std::string& key, const std::string& value,
                           const std::string& what);

[[noreturn]] void throw_usage(const std::string& stage, const std::string& file,
                              const std::string& key, const std::string& value,
                              const std::string& what);
// Throws one usage Error "<stage>: v1; v2; ..." when `violations` is not empty:
// option checks report every violation at once, not the first one.
// "<key> = <value>: <why>" (value as an ostream prints a double): one entry of
// an options struct's violations().
std::string violation(const std::string& key, double value, const std::string& why);

void throw_violations(const std::string& stage, const std::vector<std::string>& violations);

[[noreturn]] void throw_runtime(const std::string& stage, const std::string& file,
                                const std::string& what);

}  // namespace noctua
