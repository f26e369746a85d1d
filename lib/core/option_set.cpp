#include "core/option_set.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "core/sha256.hpp"

namespace noctua {
using nlohmann::json;

const char* option_type_name(OptionType t) {
  switch (t) {
    case OptionType::kBool: return "bool";
    case OptionType::kInt: return "int";
    case OptionType::kDouble: return "number";
    case OptionType::kString: return "string";
  }
  return "?";
}

namespace {

bool type_matches(OptionType t, const json& v) {
  switch (t) {
    case OptionType::kBool: return v.is_boolean();
    case OptionType::kInt: return v.is_number_integer();
    case OptionType::kDouble: return v.is_number();
    case OptionType::kString: return v.is_string();
  }
  return false;
}

std::string show(const json& v) { return shorten_value(v.is_string() ? v.get<std::string>() : v.dump()); }

bool fits_int(const json& v) {
  if (v.is_number_unsigned()) return v.get<unsigned long long>() <= static_cast<unsigned long long>(INT_MAX);
  return v.is_number_integer() && v.get<long long>() >= INT_MIN && v.get<long long>() <= INT_MAX;
}

// "must be in [a, b]" when a number is outside the option's declared range, or
// "must be a finite number"; nullopt when it is inside (or not a number).
std::optional<std::string> out_of_range(const OptionSpec& spec, const json& v) {
  if (!v.is_number() || spec.type == OptionType::kBool) return std::nullopt;
  const double x = v.get<double>();
  if (!std::isfinite(x)) return std::string("must be a finite number");
  double lo = spec.min.value_or(-std::numeric_limits<double>::infinity());
  double hi = spec.max.value_or(std::numeric_limits<double>::infinity());
  if (spec.type == OptionType::kInt) lo = std::max<double>(lo, INT_MIN), hi = std::min<double>(hi, INT_MAX);
  bool inside = x >= lo && x <= hi;
  // Integers are compared exactly: 2^53 + 1 must not round into range.
  if (inside && spec.type == OptionType::kInt) {
    const auto lo_i = static_cast<long long>(std::ceil(lo)), hi_i = static_cast<long long>(std::floor(hi));
    if (v.is_number_unsigned())
      inside = hi_i >= 0 && v.get<unsigned long long>() <= static_cast<unsigned long long>(hi_i);
    else if (v.is_number_integer())
      inside = v.get<long long>() >= lo_i && v.get<long long>() <= hi_i;
  }
  if (inside) return std::nullopt;
  auto bound = [&](double b) {
    if (std::isinf(b)) return std::string(b < 0 ? "-inf" : "inf");
    return spec.type == OptionType::kInt ? std::to_string(static_cast<long long>(b)) : json(b).dump();
  };
  return "must be in [" + bound(lo) + ", " + bound(hi) + "]";
}

// Parse text the way a user writes it on a command line.
std::optional<json> parse_text(OptionType t, const std::string& s) {
  try {
    size_t pos = 0;
    switch (t) {
      case OptionType::kBool:
        if (s == "true" || s == "1" || s == "yes" || s == "on") return json(true);
        if (s == "false" || s == "0" || s == "no" || s == "off") return json(false);
        return std::nullopt;
      case OptionType::kInt: {
        long long v = std::stoll(s, &pos);
        if (pos != s.size()) return std::nullopt;
        return json(v);
      }
      case OptionType::kDouble: {
        double v = std::stod(s, &pos);
        if (pos != s.size()) return std::nullopt;
        return json(v);
      }
      case OptionType::kString: return json(s);
    }
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t sub = prev[j - 1] + (std::tolower(a[i - 1]) == std::tolower(b[j - 1]) ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

}  // namespace

std::string nearest_name(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_d = std::string::npos;
  for (const auto& c : candidates) {
    size_t d = edit_distance(word, c);
    // A key typed with the wrong area prefix ("blokSize" for "sgbm.blockSize").
    auto dot = c.rfind('.');
    if (dot != std::string::npos) d = std::min(d, edit_distance(word, c.substr(dot + 1)) + 1);
    if (d < best_d) best_d = d, best = c;
  }
  // Farther than about a third of the word is not a typo any more.
  if (best_d == std::string::npos || best_d > std::max<size_t>(2, word.size() / 3)) return "";
  return best;
}

json flatten_json(const json& nested) {
  json flat = json::object();
  for (auto it = nested.begin(); it != nested.end(); ++it) {
    if (it->is_object()) {
      // Keep the temporary alive: items() only references it.
      const json inner = flatten_json(*it);
      for (auto& [k, v] : inner.items()) flat[it.key() + "." + k] = v;
    } else {
      flat[it.key()] = *it;
    }
  }
  return flat;
}

json unflatten_json(const json& flat) {
  json out = json::object();
  for (auto& [key, v] : flat.items()) {
    json* node = &out;
    size_t start = 0, dot;
    while ((dot = key.find('.', start)) != std::string::npos) {
      node = &(*node)[key.substr(start, dot - start)];
      start = dot + 1;
    }
    (*node)[key.substr(start)] = v;
  }
  return out;
}

void OptionSet::declare(OptionSpec spec) {
  if (find(spec.key)) throw std::logic_error("option declared twice: " + spec.key);
  if (!type_matches(spec.type, spec.default_value))
    throw std::logic_error("option " + spec.key + ": default of the wrong type");
  if (spec.type == OptionType::kDouble) spec.default_value = spec.default_value.get<double>();
  values_[spec.key] = spec.default_value;
  specs_.push_back(std::move(spec));
}

const OptionSpec* OptionSet::find(const std::string& key) const {
  for (const auto& s : specs_)
    if (s.key == key) return &s;
  return nullptr;
}

std::vector<std::string> OptionSet::keys() const {
  std::vector<std::string> k;
  for (const auto& s : specs_) k.push_back(s.key);
  return k;
}

void OptionSet::set_checked(const OptionSpec& spec, const json& v, const std::string& source) {
  json value = v;
  // JSON writes 3 and 3.0 alike for a number option; an integral double is a fine int.
  if (spec.type == OptionType::kInt && v.is_number_float() && std::abs(v.get<double>()) < 9e18 &&
      std::floor(v.get<double>()) == v.get<double>())
    value = static_cast<long long>(v.get<double>());
  if (!type_matches(spec.type, value))
    throw_usage(source, "", spec.key, show(v),
                std::string("expected ") + option_type_name(spec.type));
  if (spec.type == OptionType::kDouble) value = value.get<double>();
  // The effective options go into every sidecar and log as JSON, which holds UTF-8 only.
  if (spec.type == OptionType::kString && !is_utf8(value.get<std::string>()))
    throw_usage(source, "", spec.key, value.get<std::string>(),
                "not valid UTF-8: Noctua's JSON sidecars and logs cannot hold it (rename the file)");
  // get_int reads an int: a wider value would wrap (4294967296 -> 0), so it is
  // refused before it is stored. Values inside int are range-checked by violations().
  if (spec.type == OptionType::kInt && !fits_int(value))
    throw_usage(source, "", spec.key, show(v), out_of_range(spec, value).value_or("does not fit an int"));
  values_[spec.key] = value;
}

void OptionSet::check_value(const std::string& key, const json& v, const std::string& source) const {
  const OptionSpec* spec = find(key);
  if (!spec) throw std::logic_error("option not declared: " + key);
  if (!type_matches(spec->type, v))
    throw_usage(source, "", key, show(v), std::string("expected ") + option_type_name(spec->type));
  if (auto why = out_of_range(*spec, v)) throw_usage(source, "", key, show(v), *why);
}

void OptionSet::apply_json(const json& config, const std::string& source) {
  if (!config.is_object()) throw_usage(source, "", "", "", "a config must be a JSON object");
  const json flat = flatten_json(config);
  for (auto& [key, v] : flat.items()) {
    const OptionSpec* spec = find(key);
    if (!spec) {
      std::string near = nearest_name(key, keys());
      throw_usage(source, "", key, show(v),
                  "unknown option" + (near.empty() ? "" : " (did you mean " + near + "?)"));
    }
    set_checked(*spec, v, source);
  }
}

void OptionSet::apply_text(const std::string& key, const std::string& text,
                           const std::string& source) {
  const OptionSpec* spec = find(key);
  if (!spec) {
    std::string near = nearest_name(key, keys());
    throw_usage(source, "", key, text,
                "unknown option" + (near.empty() ? "" : " (did you mean " + near + "?)"));
  }
  auto parsed = parse_text(spec->type, text);
  if (!parsed)
    throw_usage(source, "", key, text, std::string("expected ") + option_type_name(spec->type));
  set_checked(*spec, *parsed, source);
}

void OptionSet::apply_assignment(const std::string& assignment, const std::string& source) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw_usage(source, "", "", assignment, "expected key=value");
  apply_text(assignment.substr(0, eq), assignment.substr(eq + 1), source);
}

const json& OptionSet::value(const std::string& key) const {
  auto it = values_.find(key);
  if (it == values_.end()) throw std::logic_error("option not declared: " + key);
  return *it;
}

bool OptionSet::is_default(const std::string& key) const {
  const OptionSpec* s = find(key);
  return s && value(key) == s->default_value;
}

std::vector<std::string> OptionSet::violations() const {
  std::vector<std::string> out;
  for (const auto& s : specs_) {
    const json& v = value(s.key);
    if (auto why = out_of_range(s, v)) {
      out.push_back(s.key + " = " + show(v) + ": " + *why);
      continue;
    }
    if (v.is_string() && !s.choices.empty() &&
        std::find(s.choices.begin(), s.choices.end(), v.get<std::string>()) == s.choices.end()) {
      std::string all;
      for (const auto& c : s.choices) all += (all.empty() ? "" : "|") + c;
      out.push_back(s.key + " = " + show(v) + ": must be one of " + all);
    }
  }
  return out;
}

json OptionSet::effective_json() const { return unflatten_json(values_); }

json OptionSet::output_options_json(const KeyFilter& keep) const {
  json flat = json::object();
  for (const auto& s : specs_)
    if (s.affects_output && (!keep || keep(s.key))) flat[s.key] = value(s.key);
  return unflatten_json(flat);
}

std::string OptionSet::options_hash(const KeyFilter& keep) const {
  return sha256_hex(output_options_json(keep).dump());
}

std::string OptionSet::describe(const OptionSpec& s) const {
  std::ostringstream d;
  d << s.help;
  if (!s.unit.empty()) d << " [" << s.unit << "]";
  d << " (default: " << (s.default_value.is_string() && s.default_value.get<std::string>().empty()
                             ? std::string("none")
                             : show(s.default_value));
  auto bound = [&](const std::optional<double>& b, const char* none) {
    if (!b) return std::string(none);
    return s.type == OptionType::kInt ? std::to_string(static_cast<long long>(*b)) : json(*b).dump();
  };
  if (s.min || s.max) d << "; range [" << bound(s.min, "-inf") << ", " << bound(s.max, "inf") << "]";
  if (!s.choices.empty()) {
    d << "; one of ";
    for (size_t i = 0; i < s.choices.size(); ++i) d << (i ? "|" : "") << s.choices[i];
  }
  d << ")";
  return d.str();
}

}  // namespace noctua
