#pragma once
// Options are declared once, as OptionSpec entries in an OptionSet. That single
// declaration drives the command-line flags (--key VALUE), JSON configs
// ({"key": VALUE} or nested {"area": {"key": VALUE}} for dotted keys), --set
// key=value, --print-config, --help (unit, default, range, choices) and
// validation. Precedence: defaults < --config file < --set / flags.
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace noctua {

enum class OptionType { kBool, kInt, kDouble, kString };
const char* option_type_name(OptionType t);

struct OptionSpec {
  std::string key;                   // dotted name, e.g. "sgbm.P1"; same in JSON and CLI
  OptionType type = OptionType::kString;
  nlohmann::json default_value;      // must match type
  std::string unit;                  // "px", "m", "s", "" when unitless
  std::string help;                  // one sentence, no trailing period needed
  std::optional<double> min, max;    // inclusive bounds for numeric options
  std::vector<std::string> choices;  // allowed values of a string option (empty = any)
  // false for options that cannot change output content (paths, threads, logging):
  // they are left out of the options hash that --resume compares.
  bool affects_output = true;
  std::string group = "options";     // heading in --help
};

class OptionSet {
 public:
  // Throws std::logic_error on a duplicate key or a default of the wrong type
  // (programming errors, caught by every tool's tests).
  void declare(OptionSpec spec);

  const std::vector<OptionSpec>& specs() const { return specs_; }
  const OptionSpec* find(const std::string& key) const;
  std::vector<std::string> keys() const;

  // Apply a JSON object (nested or dotted keys). `source` names the file in errors.
  // Unknown keys and type mismatches throw a usage Error naming source, key, value.
  void apply_json(const nlohmann::json& config, const std::string& source);
  // Apply "key=value" (from --set); value parsed as the option's type.
  void apply_assignment(const std::string& assignment, const std::string& source);
  // Apply a raw textual value for a known key (from a CLI flag).
  void apply_text(const std::string& key, const std::string& text, const std::string& source);

  // Checks a value from elsewhere (a manifest field that stands in for the option)
  // against the option's type and declared range, as if it had been set; throws a
  // usage Error "<source>: <key> = <value>: must be in [a, b]". Does not store it.
  void check_value(const std::string& key, const nlohmann::json& v, const std::string& source) const;

  const nlohmann::json& value(const std::string& key) const;
  bool is_default(const std::string& key) const;
  bool get_bool(const std::string& key) const { return value(key).get<bool>(); }
  int get_int(const std::string& key) const { return value(key).get<int>(); }
  double get_double(const std::string& key) const { return value(key).get<double>(); }
  std::string get_string(const std::string& key) const { return value(key).get<std::string>(); }

  // Every range / choice violation, each "key = value: must be ..." (empty when valid).
  std::vector<std::string> violations() const;

  // Effective configuration as nested JSON (dotted keys become objects).
  nlohmann::json effective_json() const;
  // Effective values of options that affect output, as nested JSON, and its sha256.
  // `keep` narrows it further (e.g. to the selected matcher's options).
  using KeyFilter = std::function<bool(const std::string&)>;
  nlohmann::json output_options_json(const KeyFilter& keep = {}) const;
  std::string options_hash(const KeyFilter& keep = {}) const;

  // Description for --help: "help [unit] (default: X; range [a, b]; one of a|b)".
  std::string describe(const OptionSpec& spec) const;

 private:
  void set_checked(const OptionSpec& spec, const nlohmann::json& v, const std::string& source);
  std::vector<OptionSpec> specs_;
  nlohmann::json values_ = nlohmann::json::object();  // flat: key -> value
};

// Nearest candidate by edit distance, or "" when nothing is reasonably close.
std::string nearest_name(const std::string& word, const std::vector<std::string>& candidates);

// Flatten nested JSON objects into dotted keys ("a": {"b": 1} -> "a.b": 1).
nlohmann::json flatten_json(const nlohmann::json& nested);
nlohmann::json unflatten_json(const nlohmann::json& flat);

}  // namespace noctua
