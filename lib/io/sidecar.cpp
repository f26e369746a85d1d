#include "io/sidecar.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>

#include "core/error.hpp"
#include "core/sha256.hpp"
#include "io/atomic_file.hpp"
#include "io/json_file.hpp"

namespace noctua::io {
using nlohmann::json;

std::string sidecar_path(const std::string& file) { return file + ".json"; }

std::optional<json> read_sidecar(const std::string& file) {
  std::string p = sidecar_path(file);
  if (!file_exists(p)) return std::nullopt;
  json j = read_json_file(p);
  if (!j.is_object()) throw_usage("", p, "", "", "a sidecar must be a JSON object");
  return j;
}

void write_sidecar(const std::string& file, json sidecar) {
  sidecar["schema"] = kSidecarSchema;
  sidecar["file"] = file_block(file);
  write_json_atomic(sidecar_path(file), sidecar);
}

json file_block(const std::string& file) {
  std::error_code ec;
  const std::uintmax_t bytes = std::filesystem::file_size(file, ec);
  if (ec) throw_runtime("", file, "cannot describe in a sidecar: " + ec.message());
  return {{"bytes", bytes}, {"sha256", sha256_file(file)}};
}

bool file_matches_block(const json& block, const std::string& file) {
  if (!block.is_object()) return false;
  const auto size = block.find("bytes"), hash = block.find("sha256");
  if (size == block.end() || !size->is_number_unsigned() || hash == block.end() || !hash->is_string()) return false;
  std::error_code ec;
  const std::uintmax_t bytes = std::filesystem::file_size(file, ec);
  if (ec || bytes != size->get<std::uintmax_t>()) return false;
  try {
    return sha256_file(file) == hash->get<std::string>();
  } catch (const Error&) {
    return false;
  }
}

bool sidecar_describes(const json& sidecar, const std::string& file) {
  if (!sidecar.is_object()) return false;
  const auto block = sidecar.find("file");
  return block != sidecar.end() && file_matches_block(*block, file);
}

json CameraModel::to_json() const {
  return {{"width", width}, {"height", height}, {"fx", fx},       {"fy", fy},
          {"cx", cx},       {"cy", cy},         {"baseline_m", baseline_m},
          {"doffs", doffs}, {"level", level}};
}

CameraModel CameraModel::from_json(const json& j, const std::string& source) {
  if (!j.is_object()) throw_usage("", source, "camera", j.dump(), "expected an object");
  auto number = [&](const char* key, bool required) -> double {
    if (!j.contains(key)) {
      if (required) throw_usage("", source, std::string("camera.") + key, "missing", "required");
      return 0.0;
    }
    const json& v = j[key];
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      throw_usage("", source, std::string("camera.") + key, v.dump(), "expected a finite number");
    return v.get<double>();
  };
  auto positive = [&](const char* key, const char* why) {
    double v = number(key, true);
    if (!(v > 0)) throw_usage("", source, std::string("camera.") + key, json(v).dump(), why);
    return v;
  };
  auto whole = [&](const char* key, double v) {
    if (v != std::floor(v) || std::abs(v) > 1e6)
      throw_usage("", source, std::string("camera.") + key, json(v).dump(), "must be a whole number");
    return static_cast<int>(v);
  };
  CameraModel c;
  c.width = whole("width", positive("width", "must be > 0"));
  c.height = whole("height", positive("height", "must be > 0"));
  c.fx = positive("fx", "must be > 0 (focal length in pixels)");
  c.fy = positive("fy", "must be > 0 (focal length in pixels)");
  c.cx = number("cx", true);
  c.cy = number("cy", true);
  c.baseline_m = positive("baseline_m", "must be > 0 (a zero baseline gives no range)");
  c.doffs = number("doffs", false);
  c.level = whole("level", number("level", false));
  if (c.level < 0 || c.level > 8)
    throw_usage("", source, "camera.level", std::to_string(c.level), "must be in [0, 8]");
  return c;
}

}  // namespace noctua::io
