#include "capture/capture_rig.hpp"

#include <set>

#include "core/error.hpp"
#include "io/object_reader.hpp"

namespace noctua::capture {
using io::ObjectReader;
using nlohmann::json;

namespace {

const std::vector<std::string> kBackends = {"aravis", "v4l2", "replay"};
const std::vector<std::string> kTriggers = {"free-run", "software", "hardware"};

template <class T>
std::optional<T> optional_number(ObjectReader& r, const std::string& key, io::Bounds b) {
  if (!r.has(key)) return std::nullopt;
  if constexpr (std::is_integral_v<T>) return r.integer(key, 0, b);
  else return r.number(key, 0, b);
}

CameraConfig parse_camera(ObjectReader r) {
  CameraConfig c;
  c.name = r.required_text("name");
  if (c.name.empty() || c.name.find('/') != std::string::npos)
    r.fail("name", c.name, "must be a non-empty name without '/'");
  c.backend = r.required_text("backend", kBackends);
  c.id = r.text("id", "");
  c.serial = r.text("serial", "");
  c.pixel_format = r.text("pixel_format", "");
  c.width = optional_number<int>(r, "width", io::between(1, 1 << 16));
  c.height = optional_number<int>(r, "height", io::between(1, 1 << 16));
  c.exposure_us = optional_number<double>(r, "exposure_us", io::positive());
  c.gain_db = optional_number<double>(r, "gain_db", io::between(-100, 100));
  c.frame_rate_hz = optional_number<double>(r, "frame_rate_hz", io::between(1e-3, 1e5));
  c.trigger = r.text("trigger", c.trigger, kTriggers);
  c.trigger_source = r.text("trigger_source", c.trigger_source);
  c.packet_size = optional_number<int>(r, "packet_size", io::between(576, 65536));
  c.packet_resend = r.boolean("packet_resend", c.packet_resend);
  c.packet_timeout_ms = optional_number<int>(r, "packet_timeout_ms", io::between(1, 60000));
  c.frame_retention_ms = optional_number<int>(r, "frame_retention_ms", io::between(1, 60000));
  if (c.backend == "replay") {
    c.sequence = r.required_text("sequence");
    c.role = r.required_text("role", {"left", "right"});
    c.speed = r.number("speed", c.speed, io::between(0, 1000));
  }
  if (c.backend == "v4l2" && c.id.empty()) r.missing("id");
  r.finish();
  return c;
}

PairConfig parse_pair(ObjectReader r) {
  PairConfig p;
  p.name = r.required_text("name");
  if (p.name.empty() || p.name.find('/') != std::string::npos || p.name == "..")
    r.fail("name", p.name, "must be a non-empty directory name");
  p.left = r.required_text("left");
  p.right = r.required_text("right");
  if (p.left == p.right) r.fail("right", p.right, "a pair needs two different cameras");
  // Tolerances beyond a frame period would pair a frame with its neighbour's partner.
  p.tolerance_ms = r.number("tolerance_ms", p.tolerance_ms, io::between(0, 1000));
  p.clock = r.text("clock", p.clock, {"device", "host"});
  p.calibration = r.text("calibration", "");
  r.finish();
  return p;
}

}  // namespace

const CameraConfig& CaptureRig::camera(const std::string& name) const {
  for (const auto& c : cameras)
    if (c.name == name) return c;
  throw Error(ExitCode::kUsage, source + ": no camera named \"" + name + "\"");
}

json CameraConfig::to_json() const {
  json j = {{"name", name}, {"backend", backend}, {"trigger", trigger}};
  if (backend == "aravis") j["packet_resend"] = packet_resend;
  auto put = [&](const char* key, const auto& v) {
    if (v) j[key] = *v;
  };
  if (!id.empty()) j["id"] = id;
  if (!serial.empty()) j["serial"] = serial;
  if (!pixel_format.empty()) j["pixel_format"] = pixel_format;
  put("width", width);
  put("height", height);
  put("exposure_us", exposure_us);
  put("gain_db", gain_db);
  put("frame_rate_hz", frame_rate_hz);
  if (trigger == "hardware") j["trigger_source"] = trigger_source;
  put("packet_size", packet_size);
  put("packet_timeout_ms", packet_timeout_ms);
  put("frame_retention_ms", frame_retention_ms);
  if (backend == "replay") {
    j["sequence"] = sequence;
    j["role"] = role;
    j["speed"] = speed;
  }
  return j;
}

json CaptureRig::to_json() const {
  json j = {{"version", 1}, {"cameras", json::array()}, {"pairs", json::array()}};
  for (const auto& c : cameras) j["cameras"].push_back(c.to_json());
  for (const auto& p : pairs) {
    json pj = {{"name", p.name}, {"left", p.left}, {"right", p.right}, {"tolerance_ms", p.tolerance_ms}, {"clock", p.clock}};
    if (!p.calibration.empty()) pj["calibration"] = p.calibration;
    j["pairs"].push_back(pj);
  }
  if (software_trigger_hz) j["software_trigger_hz"] = *software_trigger_hz;
  return j;
}

CaptureRig parse_capture_rig(const json& j, const std::string& source) {
  ObjectReader r(j, source, "");
  CaptureRig rig;
  rig.source = source;
  r.integer("version", 1, io::between(1, 1));  // the only format so far
  for (auto& c : r.objects("cameras", true)) rig.cameras.push_back(parse_camera(c));
  for (auto& p : r.objects("pairs", true)) rig.pairs.push_back(parse_pair(p));
  if (r.has("software_trigger_hz")) rig.software_trigger_hz = r.number("software_trigger_hz", 0, io::between(1e-3, 1e4));
  r.finish();

  auto fail = [&](const std::string& key, const std::string& value, const std::string& what) {
    throw_usage("", source, key, value, what);
  };
  if (rig.cameras.empty()) fail("cameras", "[]", "a rig needs at least two cameras");
  if (rig.pairs.empty()) fail("pairs", "[]", "a rig needs at least one pair");
  std::set<std::string> names, pair_names, devices;
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const auto& c = rig.cameras[i];
    std::string key = "cameras[" + std::to_string(i) + "]";
    if (!names.insert(c.name).second) fail(key + ".name", c.name, "duplicate camera name");
    if (c.backend != "replay") {
      if (c.id.empty() && c.serial.empty() && rig.cameras.size() > 1)
        fail(key + ".id", "\"\"", "a rig of several cameras names each one (id or serial)");
      // Two rig cameras on one device would each get part of its frames (a
      // camera in two pairs is named once and listed in both pairs instead).
      if (!devices.insert(c.backend + ":" + c.id + ":" + c.serial).second)
        fail(key, c.name, "opens the same device as another camera");
    }
    if (c.trigger == "software" && !rig.software_trigger_hz)
      fail("software_trigger_hz", "missing", "camera \"" + c.name + "\" has trigger = \"software\"");
  }
  for (size_t i = 0; i < rig.pairs.size(); ++i) {
    const auto& p = rig.pairs[i];
    std::string key = "pairs[" + std::to_string(i) + "]";
    if (!pair_names.insert(p.name).second) fail(key + ".name", p.name, "duplicate pair name");
    if (!names.count(p.left)) fail(key + ".left", p.left, "no camera of that name");
    if (!names.count(p.right)) fail(key + ".right", p.right, "no camera of that name");
  }
  return rig;
}

}  // namespace noctua::capture
