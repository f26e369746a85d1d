// Calibration import: Middlebury calib.txt (calib_import.hpp).
#include "calib_import.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  noctua::fuzz::import_calibration(noctua::fuzz::CalibFormat::kMiddlebury, noctua::fuzz::as_text(data, size));
  return 0;
}
