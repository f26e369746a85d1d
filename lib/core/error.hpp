#pragma once
// One error type for the whole toolkit. Its message always names the stage and,
// where they apply, the file, the key and the offending value, so that a user sees
// one line that says what to fix. Tools map Error::code() to the process exit code.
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

// Builders that keep message shapes uniform:
//   "<stage>: <file>: <key> = <value>: <what>"  (empty parts are left out)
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
