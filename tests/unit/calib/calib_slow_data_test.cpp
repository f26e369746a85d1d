// Whole-dataset calibration checks that take tens of seconds (LABELS slow):
//  - XIMEA 640x512 (25 pairs, 6x9, 24 mm): the author's OpenCV stereo_calib result
//    (intrinsics.yml, extrinsics.yml) is reproduced within 1 % (focal, T) with the
//    author's model: same focal, fixed aspect, no tangential terms, rational k1-k3, k6.
//  - VIMS LWIR heated board (5003 / 5270, 8 frames each, 16-bit): the thermal front
//    end finds the 9x6 board with all 54 corners in >= 10 of 16 frames, and the
//    thermal stereo calibration converges.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "calib/calibration_formats.hpp"
#include "dataset_views.hpp"
#include "io/atomic_file.hpp"

namespace noctua::calib {
namespace {

TEST(CalibSlowData, XimeaMatchesTheAuthorsResult) {
  const std::string dir = data::data_dir() + "/calibration/ximea-640x512";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "SKIPPED: " << dir << " not found";
  TargetSpec t;
  t.cols = 6, t.rows = 9, t.square_m = 0.024;
  std::vector<std::string> ids;
  for (int i = 1; i <= 25; ++i) ids.push_back((i < 10 ? "0" : "") + std::to_string(i));
  cv::Size size;
  auto views = data::detect_pairs(dir, ids, "left", "right", ".jpg", t, DetectOptions{}, &size);
  CalibOptions o;
  o.model = "rational", o.same_focal = true, o.fix_aspect = true, o.zero_tangent = true;
  Calibration c = calibrate_stereo(views, size, o);
  ImportOptions io;
  io.size = size, io.metres_per_unit = 0.001;  // the author's T is in millimetres (24 mm squares)
  Calibration ref = import_opencv_yaml({{dir + "/intrinsics.yml", io::read_text_file(dir + "/intrinsics.yml")},
                                        {dir + "/extrinsics.yml", io::read_text_file(dir + "/extrinsics.yml")}},
                                       io);
  const double df_l = std::abs(c.left.fx / ref.left.fx - 1), df_r = std::abs(c.right->fx / ref.right->fx - 1);
  const double dT = cv::norm(c.T - ref.T) / cv::norm(ref.T);
  EXPECT_LT(df_l, 0.01);
  EXPECT_LT(df_r, 0.01);
  EXPECT_LT(dT, 0.01) << "T = " << c.T << ", published " << ref.T;
  std::printf("ximea: fx %.2f vs %.2f (%.2f %%), T (%.2f, %.2f, %.2f) mm vs (%.2f, %.2f, %.2f) mm (|dT| %.2f %%), "
              "rms %.3f px, epipolar %.3f px\n",
              c.left.fx, ref.left.fx, 100 * df_l, 1e3 * c.T[0], 1e3 * c.T[1], 1e3 * c.T[2], 1e3 * ref.T[0],
              1e3 * ref.T[1], 1e3 * ref.T[2], 100 * dT, c.rms_px, c.epipolar_mean_px);
}

TEST(CalibSlowData, ThermalHeatedBoard) {
  const std::string dir = data::data_dir() + "/calibration/lwir-visible-vimslab";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "SKIPPED: " << dir << " not found";
  TargetSpec t;
  t.cols = 9, t.rows = 6, t.square_m = 0.0231;
  DetectOptions o;
  o.frontend = "thermal";
  cv::Size size;
  int found = 0;
  auto views = data::detect_pairs(dir, {"000000029", "000000044", "000000047", "000000062", "000000066", "000000067",
                                        "000000068", "000000075"},
                                  "5003/", "5270/", ".png", t, o, &size, &found);
  EXPECT_GE(found, 10) << "thermal frames with all 54 corners, of 16";
  for (const auto& v : views)
    for (const auto& p : {v.left, v.right})
      if (p) {
        EXPECT_EQ(p->image.size(), 54u);
      }
  Calibration c = calibrate_stereo(views, size, CalibOptions{});
  EXPECT_LT(c.rms_px, 0.6);
  EXPECT_LT(c.epipolar_mean_px, 0.4);
  std::printf("lwir: board found in %d / 16 thermal frames; stereo rms %.3f px, epipolar %.3f px, fx %.1f / %.1f, "
              "B %.4f m\n",
              found, c.rms_px, c.epipolar_mean_px, c.left.fx, c.right->fx, c.baseline_m());
}

}  // namespace
}  // namespace noctua::calib
