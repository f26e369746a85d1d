#include "io/sidecar.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <sstream>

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

int checked_level(const json& v, const std::string& source, const std::string& key) {
  const bool ok = v.is_number_unsigned() ? v.get<uint64_t>() <= kMaxLevel
                                         : v.is_number_integer() && v.get<int64_t>() >= 0 && v.get<int64_t>() <= kMaxLevel;
  if (!ok) throw_usage("", source, key, v.dump(), "must be a whole number in [0, 8]");
  return v.get<int>();
}

std::optional<json> read_level_sidecar(const std::string& file) {
  auto j = read_sidecar(file);
  if (j && j->contains("level")) checked_level((*j)["level"], sidecar_path(file), "level");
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
  auto fail = [&](const char* key, double v, const std::string& why) {
    throw_usage("", source, std::string("camera.") + key, json(v).dump(), why);
  };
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
  // lo < v <= hi (open_lo) or lo <= v <= hi; `what` says why in the message.
  auto within = [&](const char* key, double v, double lo, double hi, bool open_lo, const std::string& what) {
    if ((open_lo ? v > lo : v >= lo) && v <= hi) return v;
    std::ostringstream m;
    m << "must be in " << (open_lo ? "(" : "[") << lo << ", " << hi << "] (" << what << ")";
    throw_usage("", source, std::string("camera.") + key, json(v).dump(), m.str());
  };
  auto whole = [&](const char* key, double v, double lo, double hi) {
    if (v != std::floor(v)) fail(key, v, "must be a whole number");
    return static_cast<int>(within(key, v, lo, hi, false, "a whole number"));
  };
  CameraModel c;
  c.width = whole("width", number("width", true), 1, kMaxCameraSide);
  c.height = whole("height", number("height", true), 1, kMaxCameraSide);
  c.fx = within("fx", number("fx", true), 0, kMaxFocalPx, true, "focal length in pixels");
  c.fy = within("fy", number("fy", true), 0, kMaxFocalPx, true, "focal length in pixels");
  c.cx = within("cx", number("cx", true), -c.width, 2.0 * c.width, false, "principal point near the image");
  c.cy = within("cy", number("cy", true), -c.height, 2.0 * c.height, false, "principal point near the image");
  c.baseline_m = within("baseline_m", number("baseline_m", true), kMinBaselineM, kMaxBaselineM, false,
                        "metres; a zero baseline gives no range");
  c.doffs = within("doffs", number("doffs", false), -c.width, c.width, false, "cx_right - cx_left in pixels");
  c.level = whole("level", number("level", false), 0, kMaxLevel);
  return c;
}

}  // namespace noctua::io
