#include "capture/open_camera.hpp"

#include "capture/aravis_camera.hpp"
#include "capture/replay_source.hpp"
#include "capture/v4l2_camera.hpp"
#include "core/error.hpp"

namespace noctua::capture {

std::unique_ptr<CameraSource> open_camera(const CameraConfig& config) {
  if (config.backend == "aravis") return open_aravis_camera(config);
  if (config.backend == "v4l2") return open_v4l2_camera(config);
  if (config.backend == "replay") return open_replay_source(config);
  throw Error(ExitCode::kUsage, "camera \"" + config.name + "\": backend = \"" + config.backend +
                                    "\": unknown (aravis, v4l2, replay)");
}

std::vector<CameraInfo> list_cameras(const std::string& backend) {
  std::vector<CameraInfo> all;
  if (backend.empty() || backend == "aravis")
    for (auto& c : list_aravis_cameras()) all.push_back(std::move(c));
  if (backend.empty() || backend == "v4l2")
    for (auto& c : list_v4l2_cameras()) all.push_back(std::move(c));
  return all;
}

}  // namespace noctua::capture
