#pragma once
// Backend dispatch: the one place that knows which backends exist.
#include <memory>
#include <vector>

#include "capture/camera_source.hpp"
#include "capture/capture_rig.hpp"

namespace noctua::capture {

// Opens and configures the camera (settings applied, not yet streaming).
std::unique_ptr<CameraSource> open_camera(const CameraConfig& config);

// Every camera the backends find ("aravis", "v4l2"; empty = all).
std::vector<CameraInfo> list_cameras(const std::string& backend);

}  // namespace noctua::capture
