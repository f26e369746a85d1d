// Calibration import: KITTI calib_cam_to_cam.txt (calib_import.hpp).
#include "calib_import.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  noctua::fuzz::import_calibration(noctua::fuzz::CalibFormat::kKitti, noctua::fuzz::as_text(data, size));
  return 0;
}
