#pragma once
// A camera the capture session reads frames from. Backends: Aravis (GigE Vision,
// USB3 Vision), V4L2, and replay of a recorded sequence. Each instance is used by
// one acquisition thread (start, next..., stop); stats() and software_trigger()
// may be called from other threads.
#include <chrono>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "capture/raw_frame.hpp"

namespace noctua::capture {

// Device-side losses, counted by the backend. A frame that arrived incomplete
// (missing packets, short buffer) is counted here and never returned by next().
struct SourceStats {
  uint64_t delivered = 0;       // complete frames returned by next()
  uint64_t incomplete = 0;      // frames received broken (missing packets, size mismatch)
  uint64_t missed = 0;          // frame-counter gaps: frames the device made but never sent
  uint64_t resent_packets = 0;  // GigE Vision packets recovered by resend (0 elsewhere)
  uint64_t missing_packets = 0; // GigE Vision packets never recovered
  nlohmann::json to_json() const;
};

// The device went away (unplugged, process died, heartbeat lost). The session
// stops cleanly: what was written stays, the manifest is closed.
class DeviceLost : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  // "aravis:Aravis-Fake-CAML (127.0.0.1)", for logs and capture.json.
  virtual std::string describe() const = 0;
  // Starts streaming with the configured settings.
  virtual void start() = 0;
  // The next complete frame, or nullopt when none arrived within `timeout`.
  // Throws DeviceLost when the device is gone; other failures throw noctua::Error.
  virtual std::optional<RawFrame> next(std::chrono::milliseconds timeout) = 0;
  // Stops streaming; safe to call twice and after DeviceLost.
  virtual void stop() = 0;
  virtual SourceStats stats() const = 0;
  // True once a finite source (a replay) has delivered its last frame; cameras never are.
  virtual bool exhausted() const { return false; }
  // Fires one software trigger (trigger = "software"); a no-op for sources without one.
  virtual void software_trigger() {}
  // Settings as applied (after the device rounded them): pixel_format, width,
  // height, exposure_us, gain_db, frame_rate_hz, trigger, packet_size, ...
  virtual nlohmann::json applied_settings() const = 0;
};

// One device found by discovery, with what it can do.
struct CameraInfo {
  std::string backend;  // "aravis" | "v4l2"
  std::string id;       // what a rig file's "id" names (Aravis device id, V4L2 device path)
  std::string serial, vendor, model, address;
  nlohmann::json features;  // {"pixel_formats": [...], "exposure_us": [lo, hi], "gain_db": [lo, hi],
                            //  "frame_rate_hz": [lo, hi], "triggers": [...], "width": .., "height": ..}
  nlohmann::json to_json() const;
};

}  // namespace noctua::capture
