#pragma once
// The frame every noctua-* executable's main() is built on: it declares the
// shared flags, turns each declared option into a flag, reads --config/--set,
// handles --help/--version/--print-config, validates, and maps every error to
// the documented exit codes with a one-line message on stderr.
//
// Shared flags: --config FILE, --set KEY=VALUE (repeatable), --print-config,
// --version, --help, and the run options threads, progress, log-level, log-json,
// overwrite, resume, shard (also settable from a config file). Every option key
// is its flag (--max_disparity); keys with '_' also take the '-' spelling
// (--max-disparity), while configs and --set use the key itself.
//
// CLI11 stays inside tool.cpp: its header-only build costs every includer
// about 5 s of CPU (parse plus its namespace-scope validators), and nothing in
// this interface needs it.
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "app/io_overlap.hpp"
#include "app/log.hpp"
#include "core/error.hpp"
#include "core/option_set.hpp"

namespace noctua::app {

struct Shard {
  int index = 0, count = 1;  // frames i with i % count == index
  bool selects(size_t i) const { return static_cast<int>(i % count) == index; }
};

class DirLock;

class Tool {
 public:
  Tool(std::string name, std::string summary);
  ~Tool();

  const std::string& name() const { return name_; }
  OptionSet& options() { return options_; }
  const OptionSet& options() const { return options_; }
  Logger& log() { return log_; }

  // Positional arguments fill these declared string options, in order.
  void positionals(std::vector<std::string> keys, std::string help);
  // Extra CLI-only flag (an action such as --list-matchers), not part of the config.
  bool* action_flag(const std::string& flag, const std::string& help);
  // Text appended to --help (examples).
  void epilog(const std::string& text) { epilog_ = text; }
  // Extra validation run after all sources are applied; returns violations.
  void validator(std::function<std::vector<std::string>(const OptionSet&)> v) {
    validators_.push_back(std::move(v));
  }

  // Checks of what a run needs (inputs given, outputs named). They run after
  // --print-config, so a partial configuration can still be printed and edited.
  void requirement(std::function<std::vector<std::string>(const OptionSet&)> v) {
    requirements_.push_back(std::move(v));
  }

  // Parses argv. Returns an exit code when the tool should stop now (--help,
  // --version, --print-config); throws a usage Error on any mistake.
  std::optional<int> parse(int argc, char** argv);

  // Declares a string option of group "io" (paths; not part of the options hash).
  void io_option(const std::string& key, const std::string& help, const std::string& unit = "path");

  // Before the run writes anything: checks that no output, output directory or
  // --log-json of `plan` is or holds an input (--config included), by device and
  // inode (check_no_overlap; usage Error); registers the inputs with
  // io::protect_input; opens the JSON log; and locks every output directory for
  // the rest of the run (DirLock, shared between shards of one run). run_batch
  // calls it; tools without a batch call it themselves.
  // It may run more than once (each directory is locked once). With lock =
  // false the directories are checked but not locked (nor created) yet:
  // lock_output_dirs() does that before the first write.
  void check_io(IoPlan plan, bool lock = true);
  void lock_output_dirs(const std::vector<std::string>& dirs);

  int threads() const { return options_.get_int("threads"); }
  std::string progress_mode() const { return options_.get_string("progress"); }
  bool overwrite() const { return options_.get_bool("overwrite"); }
  bool resume() const { return options_.get_bool("resume"); }
  Shard shard() const;

 private:
  std::string name_, summary_;
  OptionSet options_;
  Logger log_;
  std::vector<std::string> positional_keys_;
  std::string positional_help_, epilog_;
  std::vector<std::pair<std::string, std::unique_ptr<bool>>> actions_;
  std::vector<std::function<std::vector<std::string>(const OptionSet&)>> validators_, requirements_;
  std::string config_path_;
  std::vector<std::unique_ptr<DirLock>> locks_;
  std::set<std::string> locked_;  // canonical paths of the locked directories
};

// Runs body() and turns everything it throws into "<tool>: <message>" on stderr
// and the documented exit code (Error::code(), 1 for anything else).
int guarded_main(const std::string& tool, const std::function<int()>& body);


}  // namespace noctua::app
