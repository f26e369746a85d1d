#pragma once
// The Aravis backend of noctua-capture: GigE Vision and USB3 Vision cameras.
//
// Opening finds the camera by serial (CameraConfig::serial), by device id or
// address (CameraConfig::id: "Aravis-Fake-CAML", "127.0.0.2"), or takes the first
// one found; a camera that is not there is a runtime Error that lists what
// discovery did find. Every setting the rig sets is applied (left out = the
// device's own value) in the order the features depend on each other: pixel
// format, size, exposure, gain, frame rate, trigger, packet size. A setting the
// device cannot take (a feature it lacks, a value outside its bounds, a packed
// pixel format) is a usage Error naming the setting, the camera and why.
//
// Frames: next() hands out complete frames only. Broken buffers (missing packets,
// timeouts, size mismatch) are counted in stats().incomplete and recycled; frame
// counter gaps are counted as missed (FrameIdTracker). Pixels are copied out of
// the Aravis buffer into pooled Mats (FramePool) as CV_8UC1 / CV_16UC1 (10-16 bit
// samples, LSB-aligned as GenICam PFNC sends them) / CV_8UC3 for RGB8; Bayer
// stays raw. Exposure and gain come from the values read back after configuring
// (a per-frame read would cost a GVCP round trip per frame); DeviceTemperature is
// read at most once a second where the camera has it.
//
// Timestamps: device_ns is arv_buffer_get_timestamp (the camera's clock, in ns);
// host_ns is Aravis's system timestamp (CLOCK_REALTIME when the frame completed).
//
// Disconnection: the device's "control-lost" signal (emitted from Aravis's
// heartbeat thread: no GLib main loop is needed) and, faster, a stream that stays
// silent for a second while a GVCP probe (gvcp_probe.hpp) gets no answer make
// next() throw DeviceLost — within about 2 s of a camera process dying. stop() and
// the destructor then return at once: they skip talking to the device, and the
// Aravis objects of a dead camera are released on a detached thread (Aravis's
// teardown of a dead GigE device waits ~10 s for its register writes and
// heartbeat to time out; a process that exits sooner does not wait for it).
#include <memory>
#include <vector>

#include "capture/camera_source.hpp"
#include "capture/capture_rig.hpp"

namespace noctua::capture {

std::unique_ptr<CameraSource> open_aravis_camera(const CameraConfig& config);

// Every camera Aravis discovers, each opened briefly to read its features (a
// camera another application controls is listed with features {"error": ...}).
std::vector<CameraInfo> list_aravis_cameras();

}  // namespace noctua::capture
