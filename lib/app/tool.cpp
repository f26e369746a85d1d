#include "app/tool.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <set>
#include <iostream>

#include "app/dir_lock.hpp"
#include "app/reproducible.hpp"
#include "core/version.hpp"
#include "io/atomic_file.hpp"
#include "io/json_file.hpp"

namespace noctua::app {

namespace {

OptionSpec run_spec(const std::string& key, OptionType t, nlohmann::json def, std::string unit,
                    std::string help, std::vector<std::string> choices = {}) {
  OptionSpec s;
  s.key = key;
  s.type = t;
  s.default_value = std::move(def);
  s.unit = std::move(unit);
  s.help = std::move(help);
  s.choices = std::move(choices);
  s.affects_output = false;
  s.group = "run";
  return s;
}

std::optional<Shard> parse_shard(const std::string& text) {
  Shard s;
  char slash = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &s.index, &slash, &s.count, &extra) != 3 || slash != '/')
    return std::nullopt;
  if (s.count < 1 || s.index < 0 || s.index >= s.count) return std::nullopt;
  return s;
}

// The arguments (without argv[0]) with GNU spellings of keys rewritten to the
// declared key: "--dry-run" is "--dry_run" when only dry_run is declared.
// Configs and --set take the key itself; --help lists it once.
std::vector<std::string> gnu_spellings(int argc, char** argv, const std::vector<OptionSpec>& specs) {
  auto declared = [&](const std::string& k) {
    return std::any_of(specs.begin(), specs.end(), [&](const OptionSpec& s) { return s.key == k; });
  };
  std::vector<std::string> out;
  bool options_ended = false;  // after "--" everything is positional
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--") options_ended = true;
    if (!options_ended && a.rfind("--", 0) == 0) {
      size_t eq = a.find('=');
      std::string name = a.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
      std::string key = name;
      std::replace(key.begin(), key.end(), '-', '_');
      if (key != name && !declared(name) && declared(key))
        a = "--" + key + (eq == std::string::npos ? "" : a.substr(eq));
    }
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace

Tool::Tool(std::string name, std::string summary) : name_(std::move(name)), summary_(std::move(summary)) {
  using T = OptionType;
  OptionSpec threads = run_spec("threads", T::kInt, 0, "", "Worker threads (0 = all cores); results do not depend on it");
  threads.min = 0, threads.max = 1024;  // a pool of 70000 threads exhausts the process before the summary
  options_.declare(threads);
  options_.declare(run_spec("progress", T::kString, "auto", "", "Progress bar on stderr (auto: when it is a terminal)",
                            {"auto", "always", "never"}));
  options_.declare(run_spec("log-level", T::kString, "info", "", "Least severe message shown on stderr",
                            {"error", "warn", "info", "debug"}));
  options_.declare(run_spec("log-json", T::kString, "", "path", "Append one JSON object per event to this file"));
  options_.declare(run_spec("overwrite", T::kBool, false, "", "Replace existing outputs"));
  options_.declare(run_spec("resume", T::kBool, false, "",
                            "Skip frames whose outputs exist with the same options hash; redo the rest"));
  options_.declare(run_spec("shard", T::kString, "0/1", "K/N", "Process only frames i with i % N == K"));
}

Tool::~Tool() = default;

void Tool::check_io(IoPlan plan, bool lock) {
  if (!config_path_.empty()) plan.settings.push_back(config_path_);
  if (!options_.get_string("log-json").empty()) plan.logs.push_back(options_.get_string("log-json"));
  check_no_overlap(name_, plan);
  for (const auto& p : plan.inputs) io::protect_input(p), io::protect_input(p + ".json");
  for (const auto& p : plan.settings) io::protect_input(p);
  log_.open_json();
  if (lock) lock_output_dirs(plan.output_dirs);
}

void Tool::lock_output_dirs(const std::vector<std::string>& dirs) {
  // One lock per directory, however it is spelled: a second flock of it would conflict with the first.
  for (const auto& d : dirs) {
    std::error_code ec;
    const std::string c = std::filesystem::weakly_canonical(std::filesystem::absolute(d, ec), ec).string();
    if (locked_.insert(ec ? d : c).second) locks_.push_back(std::make_unique<DirLock>(name_, d, shard()));
  }
}

void Tool::io_option(const std::string& key, const std::string& help, const std::string& unit) {
  OptionSpec s = run_spec(key, OptionType::kString, "", unit, help);
  s.group = "inputs and outputs";
  options_.declare(std::move(s));
}

void Tool::positionals(std::vector<std::string> keys, std::string help) {
  positional_keys_ = std::move(keys);
  positional_help_ = std::move(help);
}

bool* Tool::action_flag(const std::string& flag, const std::string& help) {
  actions_.emplace_back(flag + "\n" + help, std::make_unique<bool>(false));
  return actions_.back().second.get();
}

Shard Tool::shard() const { return *parse_shard(options_.get_string("shard")); }

std::optional<int> Tool::parse(int argc, char** argv) {
  CLI::App app{summary_, name_};
  app.allow_extras();
  app.set_help_flag("-h,--help", "Print this help and exit");
  app.footer(epilog_);
  std::string config_path;
  std::vector<std::string> sets, positional;
  bool print_config = false, version = false;
  app.add_option("--config", config_path, "JSON config file (nested or dotted keys)")->group("config");
  app.add_option("--set", sets, "KEY=VALUE, repeatable; overrides --config")->group("config");
  app.add_flag("--print-config", print_config, "Print the effective configuration as JSON and exit")->group("config");
  app.add_flag("--version", version, "Print version and git revision and exit")->group("config");
  for (auto& [spec, flag] : actions_) {
    auto nl = spec.find('\n');
    app.add_flag(spec.substr(0, nl), *flag, spec.substr(nl + 1))->group("actions");
  }
  if (!positional_keys_.empty()) app.add_option("inputs", positional, positional_help_);

  // One CLI11 option per declared key; values are applied after --config and --set.
  std::vector<std::pair<const OptionSpec*, CLI::Option*>> flags;
  std::vector<std::string> texts(options_.specs().size());
  std::unique_ptr<bool[]> bools(new bool[options_.specs().size()]());
  for (size_t i = 0; i < options_.specs().size(); ++i) {
    const OptionSpec& s = options_.specs()[i];
    CLI::Option* o;
    if (s.type == OptionType::kBool) {
      o = app.add_flag("--" + s.key, bools[i], options_.describe(s));
    } else {
      o = app.add_option("--" + s.key, texts[i], options_.describe(s));
      o->type_name(s.type == OptionType::kString ? (s.unit == "path" ? "PATH" : "TEXT")
                   : s.type == OptionType::kInt  ? "INT"
                                                 : "NUMBER");
    }
    o->group(s.group);
    flags.emplace_back(&s, o);
  }

  try {
    std::vector<std::string> args = gnu_spellings(argc, argv, options_.specs());
    std::reverse(args.begin(), args.end());  // CLI11 takes a vector in reverse order
    app.parse(args);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    throw Error(ExitCode::kUsage, name_ + ": " + e.what());
  }
  if (version) {
    std::cout << name_ << " " << kVersion << " (git " << kGitRevision << ")\n";
    return 0;
  }
  for (const auto& extra : app.remaining()) {
    if (extra.rfind("-", 0) == 0) {
      std::string flag = extra.substr(0, extra.find('='));
      std::vector<std::string> names{"--config", "--set", "--print-config", "--version", "--help"};
      for (const auto& s : options_.specs()) names.push_back("--" + s.key);
      for (const auto& a : actions_) names.push_back(a.first.substr(0, a.first.find('\n')));
      std::string near = nearest_name(flag, names);
      throw Error(ExitCode::kUsage, name_ + ": unknown option " + flag +
                                        (near.empty() ? "" : " (did you mean " + near + "?)"));
    }
    throw Error(ExitCode::kUsage, name_ + ": unexpected argument " + extra);
  }

  config_path_ = config_path;
  if (!config_path.empty()) options_.apply_json(io::read_json_file(config_path), name_ + ": " + config_path);
  for (const auto& s : sets) options_.apply_assignment(s, name_ + ": --set");
  for (size_t i = 0; i < flags.size(); ++i) {
    auto [spec, opt] = flags[i];
    if (opt->count() == 0) continue;
    options_.apply_text(spec->key, spec->type == OptionType::kBool ? (bools[i] ? "true" : "false") : texts[i],
                        name_ + ": --" + spec->key);
  }
  if (positional.size() > positional_keys_.size())
    throw Error(ExitCode::kUsage, name_ + ": too many arguments (expected " + positional_help_ + ")");
  for (size_t i = 0; i < positional.size(); ++i)
    options_.apply_text(positional_keys_[i], positional[i], name_ + ": argument " + std::to_string(i + 1));

  std::vector<std::string> v = options_.violations();
  if (!parse_shard(options_.get_string("shard")))
    v.push_back("shard = " + options_.get_string("shard") + ": expected K/N with 0 <= K < N");
  for (const auto& check : validators_)
    for (auto& m : check(options_)) v.push_back(std::move(m));
  try {
    source_date_epoch();  // a malformed SOURCE_DATE_EPOCH is a usage error before any work
  } catch (const Error& e) {
    v.push_back(e.what());
  }
  throw_violations(name_, v);

  if (print_config) {
    std::cout << options_.effective_json().dump(2) << "\n";
    return 0;
  }
  for (const auto& check : requirements_)
    for (auto& m : check(options_)) v.push_back(std::move(m));
  throw_violations(name_, v);
  log_.configure(name_, options_.get_string("log-level"), options_.get_string("log-json"));
  return std::nullopt;
}

int guarded_main(const std::string& tool, const std::function<int()>& body) {
  auto one_line = [](std::string s) {
    for (char& c : s)
      if (c == '\n') c = ' ';
    return s;
  };
  try {
    return body();
  } catch (const Error& e) {
    std::string m = e.what();
    // Messages from lower layers do not know which tool raised them.
    if (m.rfind(tool + ":", 0) != 0) m = tool + ": " + m;
    std::cerr << one_line(m) << "\n";
    return static_cast<int>(e.code());
  } catch (const std::exception& e) {
    std::cerr << tool << ": error: " << one_line(e.what()) << "\n";
    return static_cast<int>(ExitCode::kRuntime);
  }
}

}  // namespace noctua::app
