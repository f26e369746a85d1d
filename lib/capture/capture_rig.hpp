#pragma once
// The capture rig file: which cameras to open, with which settings, and how
// they pair into stereo pairs (docs/noctua-capture.md has the full format).
//
//   {"version": 1,
//    "cameras": [{"name": "left", "backend": "aravis", "id": "Aravis-Fake-CAML",
//                 "pixel_format": "Mono16", "width": 640, "height": 512,
//                 "exposure_us": 5000, "gain_db": 0, "frame_rate_hz": 30,
//                 "trigger": "software", "packet_size": 1500, "packet_resend": true}, ...],
//    "pairs": [{"name": "main", "left": "left", "right": "right", "tolerance_ms": 2}],
//    "software_trigger_hz": 20}
//
// Settings left out keep the device's own value. A camera may belong to more
// than one pair (a trinocular rig shares its middle camera).
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace noctua::capture {

struct CameraConfig {
  std::string name;     // unique within the rig
  std::string backend;  // "aravis" | "v4l2" | "replay"
  // aravis: device id ("Aravis-Fake-CAML"), serial ("serial": "CAML") or address;
  // v4l2: device path ("/dev/video0"). Empty id + serial: the first device found.
  std::string id, serial;
  std::string pixel_format;  // "" = device default; Aravis names (Mono8, Mono12, Mono14, Mono16, BayerRG8 ...) or V4L2 fourcc (GREY, Y16, YUYV, MJPG)
  std::optional<int> width, height;
  std::optional<double> exposure_us, gain_db, frame_rate_hz;
  std::string trigger = "free-run";  // "free-run" | "software" | "hardware"
  std::string trigger_source = "Line0";  // input line for trigger = "hardware"
  // GigE Vision transport.
  std::optional<int> packet_size;        // bytes; nullopt = negotiate (auto packet size)
  bool packet_resend = true;
  std::optional<int> packet_timeout_ms, frame_retention_ms;
  // replay: a manifest or capture directory, the role to read, and the speed
  // (1 = the recorded timing, 0 = as fast as the reader takes frames).
  std::string sequence, role;
  double speed = 1.0;
  nlohmann::json to_json() const;
};

struct PairConfig {
  std::string name, left, right;  // camera names
  double tolerance_ms = 2.0;      // |t(left) - t(right)| that still pairs
  // Which timestamps pair: "device" needs cameras on one clock (PTP, one host's
  // V4L2 devices, hardware trigger with synchronised clocks); "host" pairs by
  // arrival time, for cameras whose clocks are independent.
  std::string clock = "device";
  std::string calibration;        // optional: a noctua-calibrate file recorded in the manifest
};

struct CaptureRig {
  std::vector<CameraConfig> cameras;
  std::vector<PairConfig> pairs;
  std::optional<double> software_trigger_hz;  // required when a camera has trigger = "software"
  std::string source;  // the file it came from, for messages

  const CameraConfig& camera(const std::string& name) const;
  nlohmann::json to_json() const;
};

// Validates everything (unknown keys, duplicate names, pairs naming unknown
// cameras, ranges); throws a usage Error "<source>: <key> = <value>: <why>".
CaptureRig parse_capture_rig(const nlohmann::json& j, const std::string& source);

}  // namespace noctua::capture
