#pragma once
// A camera that replays one side of a recorded sequence with its recorded
// timing: frame i is released (t_i - t_0) / speed after start() and stamped as
// if a camera had just delivered it, so the capture session, pairing and writer
// run exactly as with a live rig (tests, dry runs of a rig file, re-recording).
// t_0 is the recording's first stamp over BOTH sides, and the stamps keep the
// recorded spacing at every speed, so the two sides of a recording pair again
// exactly as they were recorded (same skews, same partners).
#include <chrono>
#include <memory>

#include "capture/camera_source.hpp"
#include "capture/capture_rig.hpp"

namespace noctua::capture {

// config.sequence: a manifest (or a capture pair directory holding manifest.json);
// config.role: "left" | "right"; config.speed: 1 = recorded timing, 0 = no waiting
// (speed-0 sources of a process advance in step, in recorded time order).
// Frame times come from each image's sidecar device_ns and host_ns, else the
// frame's "t", else frame_rate_hz (30 Hz when unset). Frames are released in
// the order of the clock the recording paired by (its rig block's "clock").
// The replayed frame_id is the recorded one (the sidecar's), else the index. Throws a usage Error naming the sequence
// when it cannot be read or has no frames.
std::unique_ptr<CameraSource> open_replay_source(const CameraConfig& config);

}  // namespace noctua::capture
