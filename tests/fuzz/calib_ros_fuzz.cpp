// Calibration import: ROS camera_info YAML (left, optionally right) (calib_import.hpp).
#include "calib_import.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  noctua::fuzz::import_calibration(noctua::fuzz::CalibFormat::kRos, noctua::fuzz::as_text(data, size));
  return 0;
}
