// Image sizes that OpenCV cannot count in int are refused by validate_calibration
// (every calibration is checked by it before rectifying), not overflowed. Found by fuzzing
// (tests/fuzz/corpus/calib_middlebury/finding-height-19881988-area-int-overflow.txt).
#include <gtest/gtest.h>

#include "calib/calibration_formats.hpp"
#include "calib/calibration_json.hpp"
#include "expect_error.hpp"
#include "synthetic_rig.hpp"

namespace noctua::calib {
namespace {
using noctua::test::error_message;

// The importers bound sizes themselves (formats_test); a calibration JSON written by
// hand reaches validate_calibration directly.
TEST(CalibrationBounds, ASideTooLargeForOpenCv) {
  Calibration c = synth::truth_rig();
  c.left.size = c.right->size = cv::Size(2964, 19881988);
  EXPECT_CONTAINS(error_message([&] { validate_calibration(c, "rig.json"); }, ExitCode::kUsage),
                  "rig.json: cameras.left.size = 2964x19881988: image size must be at most 100000 px a side");
}

TEST(CalibrationBounds, PixelCountBeyondInt) {
  Calibration c = synth::truth_rig();
  c.left.size = c.right->size = cv::Size(100000, 30000);  // each side allowed, 3e9 pixels not
  EXPECT_CONTAINS(error_message([&] { validate_calibration(c, "rig.json"); }, ExitCode::kUsage),
                  "rig.json: cameras.left.size = 100000x30000");
  c.left.size = c.right->size = cv::Size(100000, 20000);
  EXPECT_NO_THROW(validate_calibration(c, "rig.json"));
}

}  // namespace
}  // namespace noctua::calib
