#include "capture/camera_source.hpp"

namespace noctua::capture {

nlohmann::json SourceStats::to_json() const {
  return {{"delivered", delivered},         {"incomplete", incomplete},
          {"missed", missed},               {"resent_packets", resent_packets},
          {"missing_packets", missing_packets}};
}

nlohmann::json CameraInfo::to_json() const {
  return {{"backend", backend}, {"id", id},           {"serial", serial},    {"vendor", vendor},
          {"model", model},     {"address", address}, {"features", features}};
}

}  // namespace noctua::capture
