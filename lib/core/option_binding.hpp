#pragma once
// Binds a plain options struct to an OptionSet so that its fields are declared once.
// A struct opts in with a visit() member listing every field:
//
//   struct SgbmOptions {
//     int P1 = 200;  // smoothness penalty for disparity changes of 1
//     template <class V> void visit(V& v) {
//       v("P1", P1, Meta("Penalty for a disparity change of 1 px").min(0));
//     }
//   };
//
// declare_options(set, "sgbm.", SgbmOptions{}) declares "sgbm.P1" with the member
// initializer as default; load_options<SgbmOptions>(set, "sgbm.") reads it back.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>
#include <vector>

#include "core/option_set.hpp"

namespace noctua {

struct Meta {
  explicit Meta(std::string help_text) : help(std::move(help_text)) {}
  Meta& in(std::string u) { unit = std::move(u); return *this; }
  Meta& min(double v) { lo = v; return *this; }
  Meta& max(double v) { hi = v; return *this; }
  Meta& range(double a, double b) { lo = a; hi = b; return *this; }
  Meta& one_of(std::vector<std::string> c) { choices = std::move(c); return *this; }
  Meta& no_hash() { affects_output = false; return *this; }
  std::string help, unit;
  std::optional<double> lo, hi;
  std::vector<std::string> choices;
  bool affects_output = true;
};

template <class T>
constexpr OptionType option_type_of() {
  if constexpr (std::is_same_v<T, bool>) return OptionType::kBool;
  else if constexpr (std::is_integral_v<T>) return OptionType::kInt;
  else if constexpr (std::is_floating_point_v<T>) return OptionType::kDouble;
  else return OptionType::kString;
}

namespace detail {
struct DeclareVisitor {
  OptionSet& set;
  std::string prefix, group;
  template <class T>
  void operator()(const std::string& name, const T& field, const Meta& m) {
    OptionSpec s;
    s.key = prefix + name;
    s.type = option_type_of<T>();
    s.default_value = field;
    s.help = m.help;
    s.unit = m.unit;
    s.min = m.lo;
    s.max = m.hi;
    s.choices = m.choices;
    s.affects_output = m.affects_output;
    s.group = group;
    set.declare(std::move(s));
  }
};
struct LoadVisitor {
  const OptionSet& set;
  std::string prefix;
  template <class T>
  void operator()(const std::string& name, T& field, const Meta&) {
    field = set.value(prefix + name).template get<T>();
  }
};
// Range and choice checks of a struct's values against its Meta; numbers shown
// with %g (NaN as "nan"), so library callers get the same words as the CLI.
struct RangeVisitor {
  std::string prefix;
  std::vector<std::string> out;
  static std::string num(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", x);
    return b;
  }
  template <class T>
  void operator()(const std::string& name, const T& field, const Meta& m) {
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      const double x = double(field);
      if (!std::isfinite(x))
        out.push_back(prefix + name + " = " + num(x) + ": must be a finite number");
      else if ((m.lo && x < *m.lo) || (m.hi && x > *m.hi))
        out.push_back(prefix + name + " = " + num(x) + ": must be in [" + (m.lo ? num(*m.lo) : "-inf") + ", " +
                      (m.hi ? num(*m.hi) : "inf") + "]");
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!m.choices.empty() && std::find(m.choices.begin(), m.choices.end(), field) == m.choices.end()) {
        std::string all;
        for (const auto& c : m.choices) all += (all.empty() ? "" : "|") + c;
        out.push_back(prefix + name + " = " + field + ": must be one of " + all);
      }
    }
  }
};
}  // namespace detail

template <class T>
void declare_options(OptionSet& set, const std::string& prefix, T defaults,
                     const std::string& group = "options") {
  detail::DeclareVisitor v{set, prefix, group};
  defaults.visit(v);
}

// Every field of `opts` outside its visit() range or choices, in OptionSet's
// words ("<prefix><key> = <value>: must be in [lo, hi]"). So a library entry point
// checks the ranges declared once in visit(); its violations() adds only the
// checks across fields.
template <class T>
std::vector<std::string> range_violations(T opts, const std::string& prefix) {
  detail::RangeVisitor v{prefix, {}};
  opts.visit(v);
  return v.out;
}

template <class T>
T load_options(const OptionSet& set, const std::string& prefix) {
  T out;
  detail::LoadVisitor v{set, prefix};
  out.visit(v);
  return out;
}

}  // namespace noctua
