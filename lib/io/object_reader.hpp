#pragma once
// Typed reading of a user-written JSON document (a scene, a capture rig) with one-line errors
// "<file>: <key path> = <value>: <what>" — the same shape as every Noctua config
// error. Each ObjectReader remembers which keys it read; finish() rejects any key
// it did not, suggesting the nearest valid name, so a typo is never silently ignored.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace noctua::io {

// Inclusive numeric bounds; `open_lo` makes the lower bound exclusive (> lo).
struct Bounds {
  double lo = -1e300, hi = 1e300;
  bool open_lo = false;
  std::string describe() const;
};
Bounds positive();                  // > 0
Bounds non_negative();              // >= 0
Bounds between(double lo, double hi);

class ObjectReader {
 public:
  // `j` must be an object (else a usage error naming path); `path` is "" at the root.
  ObjectReader(const nlohmann::json& j, std::string file, std::string path);

  // Every key asked about (present or not) counts as known to finish().
  bool has(const std::string& key);
  // A number: the default when the key is absent; out of bounds or not a number is an error.
  double number(const std::string& key, double def, Bounds b = {});
  double required_number(const std::string& key, Bounds b = {});
  int integer(const std::string& key, int def, Bounds b = {});
  bool boolean(const std::string& key, bool def);
  std::string text(const std::string& key, const std::string& def, const std::vector<std::string>& choices = {});
  std::string required_text(const std::string& key, const std::vector<std::string>& choices = {});
  // Fixed-length number arrays ([x, y, z]); each element checked against b.
  Eigen::Vector3d vec3(const std::string& key, const Eigen::Vector3d& def, Bounds b = {});
  Eigen::Vector2d vec2(const std::string& key, const Eigen::Vector2d& def, Bounds b = {});
  Eigen::Vector3d required_vec3(const std::string& key, Bounds b = {});
  Eigen::Vector2d required_vec2(const std::string& key, Bounds b = {});

  // Sub-objects and arrays of objects; absent optional ones give nullopt / empty.
  ObjectReader object(const std::string& key);
  std::optional<ObjectReader> optional_object(const std::string& key);
  std::vector<ObjectReader> objects(const std::string& key, bool required = false);
  // The raw value (for values that may be a name or an inline object).
  const nlohmann::json* raw(const std::string& key);

  // Rejects unread keys ("did you mean ...?").
  void finish() const;

  [[noreturn]] void fail(const std::string& key, const nlohmann::json& value, const std::string& what) const;
  [[noreturn]] void missing(const std::string& key) const;
  std::string key_path(const std::string& key) const;
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

 private:
  const nlohmann::json& get(const std::string& key);
  double check(const std::string& key, const nlohmann::json& v, Bounds b) const;
  nlohmann::json j_;
  std::string file_, path_;
  std::vector<std::string> asked_;
};

}  // namespace noctua::io
