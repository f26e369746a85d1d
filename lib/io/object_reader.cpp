#include "io/object_reader.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "core/option_set.hpp"

namespace noctua::io {
using nlohmann::json;

std::string Bounds::describe() const {
  std::ostringstream s;
  s.precision(10);
  bool has_lo = lo > -1e299, has_hi = hi < 1e299;
  if (has_lo && has_hi) s << "must be in " << (open_lo ? "(" : "[") << lo << ", " << hi << "]";
  else if (has_lo) s << "must be " << (open_lo ? "> " : ">= ") << lo;
  else s << "must be <= " << hi;
  return s.str();
}
Bounds positive() { return {0.0, 1e300, true}; }
Bounds non_negative() { return {0.0, 1e300, false}; }
Bounds between(double lo, double hi) { return {lo, hi, false}; }

ObjectReader::ObjectReader(const json& j, std::string file, std::string path)
    : j_(j), file_(std::move(file)), path_(std::move(path)) {
  if (!j_.is_object()) throw_usage("", file_, path_.empty() ? "(document)" : path_, j_.dump(), "expected an object");
}

std::string ObjectReader::key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void ObjectReader::fail(const std::string& key, const json& value, const std::string& what) const {
  std::string v = value.dump();
  if (v.size() > 60) v = v.substr(0, 57) + "...";
  throw_usage("", file_, key_path(key), v, what);
}

bool ObjectReader::has(const std::string& key) {
  if (std::find(asked_.begin(), asked_.end(), key) == asked_.end()) asked_.push_back(key);
  return j_.contains(key);
}

void ObjectReader::missing(const std::string& key) const { throw_usage("", file_, key_path(key), "missing", "required"); }

const json& ObjectReader::get(const std::string& key) {
  has(key);
  return j_.at(key);
}

double ObjectReader::check(const std::string& key, const json& v, Bounds b) const {
  if (!v.is_number()) fail(key, v, "expected a number");
  double x = v.get<double>();
  bool ok = std::isfinite(x) && (b.open_lo ? x > b.lo : x >= b.lo) && x <= b.hi;
  if (!ok) fail(key, v, b.describe());
  return x;
}

double ObjectReader::number(const std::string& key, double def, Bounds b) {
  return has(key) ? check(key, get(key), b) : def;
}

double ObjectReader::required_number(const std::string& key, Bounds b) {
  if (!has(key)) missing(key);
  return check(key, get(key), b);
}

int ObjectReader::integer(const std::string& key, int def, Bounds b) {
  if (!has(key)) return def;
  const json& v = get(key);
  if (!v.is_number_integer()) fail(key, v, "expected a whole number");
  // Narrowed only inside int: 4294967296 must not become 0.
  b.lo = std::max<double>(b.lo, INT_MIN), b.hi = std::min<double>(b.hi, INT_MAX);
  return static_cast<int>(check(key, v, b));
}

bool ObjectReader::boolean(const std::string& key, bool def) {
  if (!has(key)) return def;
  const json& v = get(key);
  if (!v.is_boolean()) fail(key, v, "expected true or false");
  return v.get<bool>();
}

std::string ObjectReader::text(const std::string& key, const std::string& def, const std::vector<std::string>& choices) {
  if (!has(key)) return def;
  const json& v = get(key);
  if (!v.is_string()) fail(key, v, "expected a string");
  std::string s = v.get<std::string>();
  if (!choices.empty() && std::find(choices.begin(), choices.end(), s) == choices.end()) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : "|") + c;
    std::string near = nearest_name(s, choices);
    fail(key, v, "expected one of " + list + (near.empty() ? "" : " (did you mean " + near + "?)"));
  }
  return s;
}

std::string ObjectReader::required_text(const std::string& key, const std::vector<std::string>& choices) {
  if (!has(key)) missing(key);
  return text(key, "", choices);
}

namespace {
template <int N>
Eigen::Matrix<double, N, 1> read_vec(ObjectReader& r, const std::string& key, const json& v, Bounds b) {
  if (!v.is_array() || v.size() != N) r.fail(key, v, "expected an array of " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) {
    const json& e = v[i];
    bool ok = e.is_number() && std::isfinite(e.get<double>()) &&
              (b.open_lo ? e.get<double>() > b.lo : e.get<double>() >= b.lo) && e.get<double>() <= b.hi;
    if (!ok) r.fail(key + "[" + std::to_string(i) + "]", e, e.is_number() ? b.describe() : "expected a number");
    out[i] = e.get<double>();
  }
  return out;
}
}  // namespace

Eigen::Vector3d ObjectReader::vec3(const std::string& key, const Eigen::Vector3d& def, Bounds b) {
  return has(key) ? read_vec<3>(*this, key, get(key), b) : def;
}
Eigen::Vector2d ObjectReader::vec2(const std::string& key, const Eigen::Vector2d& def, Bounds b) {
  return has(key) ? read_vec<2>(*this, key, get(key), b) : def;
}
Eigen::Vector3d ObjectReader::required_vec3(const std::string& key, Bounds b) {
  if (!has(key)) missing(key);
  return vec3(key, {}, b);
}
Eigen::Vector2d ObjectReader::required_vec2(const std::string& key, Bounds b) {
  if (!has(key)) missing(key);
  return vec2(key, {}, b);
}

ObjectReader ObjectReader::object(const std::string& key) {
  if (!has(key)) return ObjectReader(json::object(), file_, key_path(key));
  return ObjectReader(get(key), file_, key_path(key));
}

std::optional<ObjectReader> ObjectReader::optional_object(const std::string& key) {
  if (!has(key)) return std::nullopt;
  return ObjectReader(get(key), file_, key_path(key));
}

std::vector<ObjectReader> ObjectReader::objects(const std::string& key, bool required) {
  std::vector<ObjectReader> out;
  if (!has(key)) {
    if (required) missing(key);
    return out;
  }
  const json& v = get(key);
  if (!v.is_array()) fail(key, v, "expected an array of objects");
  for (size_t i = 0; i < v.size(); ++i) out.emplace_back(v[i], file_, key_path(key) + "[" + std::to_string(i) + "]");
  return out;
}

const json* ObjectReader::raw(const std::string& key) { return has(key) ? &get(key) : nullptr; }

void ObjectReader::finish() const {
  for (auto it = j_.begin(); it != j_.end(); ++it) {
    if (std::find(asked_.begin(), asked_.end(), it.key()) != asked_.end()) continue;
    std::string near = nearest_name(it.key(), asked_);
    fail(it.key(), *it, near.empty() ? "unknown key" : "unknown key (did you mean " + near + "?)");
  }
}

}  // namespace noctua::io
