#pragma once
// V4L2 cameras through libv4l2 (v4l2_open / v4l2_ioctl / v4l2_mmap, so that
// libv4l2 may convert formats a device does not offer natively, e.g. RGB3 from
// MJPG). mmap streaming with a poll() timeout; v4l2_format.hpp negotiates the
// format and converts the buffers.
//
// Settings (CameraConfig), applied when the camera is opened:
//  - id: the device path ("/dev/video0", "/dev/v4l/by-id/..."); it must be a
//    single-planar capture device with streaming I/O;
//  - pixel_format, width, height, frame_rate_hz: negotiate_v4l2_format(); the
//    frame rate needs a driver that sets its frame interval (V4L2_CAP_TIMEPERFRAME);
//  - exposure_us: sets V4L2_CID_EXPOSURE_AUTO to manual and
//    V4L2_CID_EXPOSURE_ABSOLUTE (100 us units, rounded to the nearest unit);
//    a value outside the control's range is an error;
//  - gain_db: refused. V4L2_CID_GAIN is in device units with no unit reported
//    anywhere in the API, so a dB value cannot be translated, and writing the
//    raw value under "gain_db" would mislabel every sidecar. Set the gain
//    beforehand (v4l2-ctl -d DEV --set-ctrl gain=N; the driver keeps it) and
//    leave gain_db out: applied_settings() reports it as "gain_raw";
//  - trigger: only "free-run" (V4L2 has no standard trigger control);
//    packet_*, frame_retention_ms: GigE Vision only, refused here.
//
// Frames: frame_id is the driver's buffer sequence number extended to 64 bits;
// a gap counts as `missed`. device_ns is the buffer timestamp, CLOCK_MONOTONIC
// when the driver says so (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC, every UVC and
// modern driver: cameras on one host then share a clock and pair by device
// time); a driver with unknown timestamps gets CLOCK_MONOTONIC at dequeue.
// Buffers flagged V4L2_BUF_FLAG_ERROR, short buffers and undecodable JPEGs count
// as `incomplete` and are not returned. (In a format libv4l2 emulates, frames
// its converter rejects are requeued inside libv4l2 and show as `missed`.) exposure_us is reported per frame when
// exposure is manual (the value read back at start); gain_db never.
// ENODEV / EIO from VIDIOC_DQBUF or POLLERR from poll() throw DeviceLost.
#include <memory>
#include <vector>

#include "capture/camera_source.hpp"
#include "capture/capture_rig.hpp"

namespace noctua::capture {

// Opens and configures the device (no streaming until start()). A missing or
// unopenable path, a device that is not a V4L2 capture device, or settings it
// cannot take: an Error naming the camera, the device and the setting.
std::unique_ptr<CameraSource> open_v4l2_camera(const CameraConfig& config);

// Every /dev/video* that is a capture device, in path order, with its card name
// (model), driver (vendor), bus info (address) and, as features, its
// pixel_formats, formats (sizes and frame rates per size), the current width,
// height and current_frame_rate_hz, and [lo, hi] of frame_rate_hz, exposure_us
// and gain_raw. A node that cannot be opened (permissions) is listed with
// features {"error": "..."} rather than left out.
std::vector<CameraInfo> list_v4l2_cameras();

}  // namespace noctua::capture
