// Image sizes that OpenCV cannot count in int are refused by validate_calibration
// (every importer runs it before rectifying), not overflowed. Found by fuzzing
// (tests/fuzz/findings/calib_middlebury/height-19881988-area-int-overflow.txt).
#include <gtest/gtest.h>

#include "calib/calibration_formats.hpp"
#include "calib/calibration_json.hpp"
#include "expect_error.hpp"
#include "synthetic_rig.hpp"

namespace noctua::calib {
namespace {
using noctua::test::error_message;

TEST(CalibrationBounds, MiddleburyImageTooLargeForOpenCv) {
  const std::string text =
      "cam0=[3997.684 0 1176.728; 0 3997.684 1011.728; 0 0 1]\ncam1=[3997.684 0 1307.839; 0 3997.684 1011.728; 0 0 1]\n"
      "doffs=131.111\nbaseline=193.001\nwidth=2964\nheight=19881988\n";
  EXPECT_CONTAINS(error_message([&] { import_middlebury({"calib.txt", text}); }, ExitCode::kUsage),
                  "calib.txt: cameras.left.size = 2964x19881988: image size must be at most 100000 px a side");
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
