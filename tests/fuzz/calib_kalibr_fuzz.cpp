// Calibration import: Kalibr camchain YAML (calib_import.hpp).
#include "calib_import.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  noctua::fuzz::import_calibration(noctua::fuzz::CalibFormat::kKalibr, noctua::fuzz::as_text(data, size));
  return 0;
}
