// Calibration JSON and the foreign formats: round trips keep every value, and bad
// files (corrupt YAML, zero or millimetre baselines, wrong sizes, bad focal lengths)
// fail with one message naming the file, the key and the value.
#include <gtest/gtest.h>

#include "calib/calibration_formats.hpp"
#include "calib/calibration_json.hpp"
#include "calib/yaml_text.hpp"
#include "expect_error.hpp"
#include "synthetic_rig.hpp"

namespace noctua::calib {
namespace {
using nlohmann::json;
using noctua::test::error_message;

Calibration rig_with_distortion(DistortionModel m = DistortionModel::kRadTan) {
  Calibration c = synth::truth_rig();
  std::vector<double> d = m == DistortionModel::kFisheye ? std::vector<double>{-0.01, 0.002, 0.0003, -0.0001}
                                                         : std::vector<double>{-0.21, 0.05, 0.001, -0.0005, 0.0};
  if (m == DistortionModel::kRational) d = {-0.21, 0.05, 0.001, -0.0005, 0.01, 0.002, 0.001, 0.0005};
  c.left.model = c.right->model = m;
  c.left.dist = c.right->dist = d;
  c.rect = compute_rectification(c, 0.0, c.left.size);
  return c;
}

void expect_same(const Calibration& a, const Calibration& b, double tol = 1e-9) {
  for (auto [x, y] : {std::pair{&a.left, &b.left}, std::pair{&*a.right, &*b.right}}) {
    EXPECT_EQ(x->size, y->size);
    EXPECT_EQ(x->model, y->model);
    EXPECT_NEAR(x->fx, y->fx, tol);
    EXPECT_NEAR(x->fy, y->fy, tol);
    EXPECT_NEAR(x->cx, y->cx, tol);
    EXPECT_NEAR(x->cy, y->cy, tol);
    ASSERT_EQ(x->dist.size(), y->dist.size());
    for (size_t i = 0; i < x->dist.size(); ++i) EXPECT_NEAR(x->dist[i], y->dist[i], tol);
  }
  EXPECT_LT(cv::norm(a.R - b.R), tol * 10);
  EXPECT_LT(cv::norm(a.T - b.T), tol * 10);
}

TEST(CalibrationJson, RoundTripKeepsEverything) {
  Calibration c = rig_with_distortion();
  c.views.push_back({"a", 54, 0.2, 0.3, 0.1, true, ""});
  c.views.push_back({"b", 54, 2.0, 0.3, 0.9, false, "rms too high"});
  json j = calibration_to_json(c);
  EXPECT_EQ(j["kind"], "noctua-calibration");
  EXPECT_NEAR(j["extrinsics"]["baseline_m"].get<double>(), c.baseline_m(), 1e-12);
  EXPECT_EQ(j["quality"]["views_rejected"], 1);
  // The quaternion is the same rotation as R.
  auto q = j["extrinsics"]["right_from_left"]["rotation_xyzw"];
  cv::Vec3d axis(q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
  cv::Vec3d rv;
  cv::Rodrigues(c.R, rv);
  EXPECT_NEAR(2 * std::asin(cv::norm(axis)), cv::norm(rv), 1e-9);
  Calibration back = calibration_from_json(json::parse(j.dump()), "rig.json");
  expect_same(c, back);
  EXPECT_LT(cv::norm(cv::Mat(c.rect.P2), cv::Mat(back.rect.P2)), 1e-9);
  ASSERT_EQ(back.views.size(), 2u);
  EXPECT_EQ(back.views[1].rejected, "rms too high");
}

std::string load_error(const std::function<void(json&)>& edit) {
  json j = calibration_to_json(synth::truth_rig());
  edit(j);
  return error_message([&] { calibration_from_json(j, "rig.json"); }, ExitCode::kUsage);
}

TEST(CalibrationJson, ValidationNamesFileKeyAndValue) {
  auto m = load_error([](json& j) { j["cameras"]["left"]["fx"] = -5; });
  EXPECT_CONTAINS(m, "rig.json: cameras.left.fx = -5: focal length must be > 0");
  m = load_error([](json& j) { j["extrinsics"]["T"] = {0, 0, 0}; });
  EXPECT_CONTAINS(m, "rig.json: extrinsics.T = [[0.0,0.0,0.0]]: zero baseline");
  m = load_error([](json& j) { j["extrinsics"]["T"] = {-120, 1, 2}; });
  EXPECT_CONTAINS(m, "implausible baseline");
  EXPECT_CONTAINS(m, "millimetres");
  m = load_error([](json& j) { j["cameras"]["right"]["width"] = 300, j["cameras"]["right"]["height"] = 240; });
  EXPECT_CONTAINS(m, "cameras.right.cx = 317: principal point outside the 300x240 image (wrong image size?)");
  m = load_error([](json& j) { j["cameras"]["left"]["width"] = 0; });
  EXPECT_CONTAINS(m, "cameras.left.width = 0");
  m = load_error([](json& j) { j["cameras"]["left"]["distortion"] = {0.1, 0.2}; });
  EXPECT_CONTAINS(m, "cameras.left.distortion = 2 coefficients: model radtan has 5");
  m = load_error([](json& j) { j["extrinsics"]["R"][0][0] = 2; });
  EXPECT_CONTAINS(m, "not a rotation matrix");
  m = load_error([](json& j) { j["cameras"]["left"]["fy"] = "big"; });
  EXPECT_CONTAINS(m, "cameras.left.fy = \"big\": expected a finite number");
  m = load_error([](json& j) { j["cameras"]["left"]["model"] = "fish"; });
  EXPECT_CONTAINS(m, "cameras.left.model = fish: unknown distortion model");
  m = load_error([](json& j) { j["kind"] = "sidecar"; });
  EXPECT_CONTAINS(m, "not a Noctua calibration file");
}

class Formats : public ::testing::TestWithParam<DistortionModel> {};

TEST_P(Formats, OpenCvYamlRoundTrip) {
  Calibration c = rig_with_distortion(GetParam());
  Calibration back = import_opencv_yaml({{"rig.yml", export_opencv_yaml(c)}}, ImportOptions{});
  expect_same(c, back);
}

TEST_P(Formats, RosRoundTrip) {
  Calibration c = rig_with_distortion(GetParam());
  auto [l, r] = export_ros(c);
  EXPECT_NE(l.find("distortion_model: "), std::string::npos);
  TextFile rf{"right.yaml", r};
  Calibration back = import_ros({"left.yaml", l}, &rf);
  expect_same(c, back, 1e-7);
}

INSTANTIATE_TEST_SUITE_P(Models, Formats,
                         ::testing::Values(DistortionModel::kRadTan, DistortionModel::kRational,
                                           DistortionModel::kFisheye));

TEST(Formats, KalibrRoundTripAndWhatItCannotExpress) {
  Calibration c = rig_with_distortion();  // k3 = 0
  std::string text = export_kalibr(c);
  EXPECT_NE(text.find("T_cn_cnm1:\n  - ["), std::string::npos) << "Kalibr's own layout (items at the key's indent)";
  expect_same(c, import_kalibr({"camchain.yaml", text}));
  Calibration f = rig_with_distortion(DistortionModel::kFisheye);
  expect_same(f, import_kalibr({"camchain.yaml", export_kalibr(f)}));
  c.left.dist[4] = 0.1;
  EXPECT_CONTAINS(error_message([&] { export_kalibr(c); }, ExitCode::kUsage), "k3 = 0.10000000000000001");
  EXPECT_CONTAINS(error_message([&] { export_kalibr(rig_with_distortion(DistortionModel::kRational)); }, ExitCode::kUsage),
                  "Kalibr has no rational model");
}

TEST(Formats, OpenCvStereoCalibSampleFilesInMillimetres) {
  // The layout of OpenCV's stereo_calib sample output (intrinsics.yml + extrinsics.yml).
  const std::string intr =
      "%YAML:1.0\n---\nM1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 518., 0., 313., 0., 518., 249., 0., 0., 1. ]\n"
      "D1: !!opencv-matrix\n   rows: 1\n   cols: 8\n   dt: d\n   data: [ -0.05, 0.07, 0., 0., -0.14, 0., 0., -0.14 ]\n"
      "M2: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 518., 0., 327., 0., 518., 261., 0., 0., 1. ]\n"
      "D2: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ -0.08, 0.2, 0., 0., -0.2 ]\n";
  const std::string extr =
      "%YAML:1.0\n---\nR: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"
      "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ -91.2, -2.6, 12.2 ]\n";
  ImportOptions o;
  EXPECT_CONTAINS(error_message([&] { import_opencv_yaml({{"intrinsics.yml", intr}, {"extrinsics.yml", extr}}, o); },
                                ExitCode::kUsage),
                  "imageSize = missing");
  o.size = {640, 512};
  EXPECT_CONTAINS(error_message([&] { import_opencv_yaml({{"intrinsics.yml", intr}, {"extrinsics.yml", extr}}, o); },
                                ExitCode::kUsage),
                  "implausible baseline");
  o.metres_per_unit = 0.001;
  Calibration c = import_opencv_yaml({{"intrinsics.yml", intr}, {"extrinsics.yml", extr}}, o);
  EXPECT_EQ(c.left.model, DistortionModel::kRational) << "k6 != 0";
  EXPECT_EQ(c.right->model, DistortionModel::kRadTan);
  EXPECT_NEAR(c.T[0], -0.0912, 1e-12);
  EXPECT_EQ(c.left.size, cv::Size(640, 512));
}

TEST(Formats, CorruptYamlNamesTheFile) {
  auto m = error_message([] { import_ros({"left.yaml", "image_width: [640\ncamera_matrix: {"}, nullptr); },
                         ExitCode::kUsage);
  EXPECT_CONTAINS(m, "left.yaml: cannot parse YAML");
  m = error_message([] { import_ros({"left.yaml", "image_width: 640\nimage_height: 480\n"}, nullptr); },
                    ExitCode::kUsage);
  EXPECT_CONTAINS(m, "left.yaml: camera_matrix.data = missing");
  m = error_message([] { import_kalibr({"chain.yaml", "cam0:\n  camera_model: omni\n"}); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "chain.yaml: cam0.camera_model = omni");
}

// cv::FileNode throws on a node of the wrong kind, cv::FileStorage on some garbled
// text, and `node >> Mat` allocates the declared rows x cols: each importer turns
// all of them into one usage Error naming the file (found by tests/fuzz).
TEST(Formats, YamlOfTheWrongShapeIsOneUsageError) {
  const std::string seq = "- 1\n- 2\n";
  EXPECT_CONTAINS(error_message([&] { import_ros({"seq.yaml", seq}, nullptr); }, ExitCode::kUsage), "seq.yaml: ");
  EXPECT_CONTAINS(error_message([&] { import_ros({"l.yaml", "camera_matrix: 5\n"}, nullptr); }, ExitCode::kUsage),
                  "l.yaml: ");
  EXPECT_CONTAINS(error_message([&] { import_kalibr({"chain.yaml", "cam0: 5\n"}); }, ExitCode::kUsage), "chain.yaml: ");
  EXPECT_CONTAINS(error_message([&] { import_opencv_yaml({{"seq.yml", seq}}, {}); }, ExitCode::kUsage), "seq.yml: ");
  const std::string huge =
      "imageSize: [640, 480]\nM1: !!opencv-matrix\n   rows: 100000\n   cols: 100000\n   dt: d\n   data: [1.]\n";
  EXPECT_CONTAINS(error_message([&] { import_opencv_yaml({{"huge.yml", huge}}, {}); }, ExitCode::kUsage),
                  "huge.yml: M1 camera matrix = 100000x100000: not a calibration matrix (rows x cols at most 64)");
}

TEST(Formats, MiddleburyCalibTxt) {
  const std::string text =
      "cam0=[3997.684 0 1176.728; 0 3997.684 1011.728; 0 0 1]\ncam1=[3997.684 0 1307.839; 0 3997.684 1011.728; 0 0 1]\n"
      "doffs=131.111\nbaseline=193.001\nwidth=2964\nheight=1988\nndisp=280\nisint=0\nvmin=31\nvmax=257\n";
  Calibration c = import_middlebury({"calib.txt", text});
  EXPECT_NEAR(c.baseline_m(), 0.193001, 1e-12);
  EXPECT_EQ(c.left.size, cv::Size(2964, 1988));
  EXPECT_NEAR(c.right->cx - c.left.cx, 131.111, 1e-9);
  std::string no_baseline = text;
  no_baseline.erase(no_baseline.find("baseline"), std::string("baseline=193.001\n").size());
  auto m = error_message([&] { import_middlebury({"calib.txt", no_baseline}); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "calib.txt: baseline = missing");
  std::string zero = text;
  zero.replace(zero.find("193.001"), 7, "0");
  EXPECT_CONTAINS(error_message([&] { import_middlebury({"calib.txt", zero}); }, ExitCode::kUsage), "zero baseline");
}

TEST(Formats, KittiCamToCam) {
  // Two cameras of calib_cam_to_cam.txt (KITTI raw 2011_09_26), cameras 02 and 03.
  const std::string text =
      "calib_time: 09-Jan-2012 13:57:47\ncorner_dist: 9.950000e-02\n"
      "S_02: 1.392000e+03 5.120000e+02\n"
      "K_02: 9.597910e+02 0.000000e+00 6.960217e+02 0.000000e+00 9.569251e+02 2.241806e+02 0.000000e+00 0.000000e+00 1.000000e+00\n"
      "D_02: -3.691481e-01 1.968681e-01 1.353473e-03 5.677587e-04 -6.770705e-02\n"
      "R_02: 9.999758e-01 -5.267463e-03 -4.552439e-03 5.251945e-03 9.999804e-01 -3.413835e-03 4.570332e-03 3.389843e-03 9.999838e-01\n"
      "T_02: 5.956621e-02 2.900141e-04 2.577209e-03\n"
      "S_03: 1.392000e+03 5.120000e+02\n"
      "K_03: 9.037596e+02 0.000000e+00 6.957519e+02 0.000000e+00 9.019653e+02 2.242509e+02 0.000000e+00 0.000000e+00 1.000000e+00\n"
      "D_03: -3.639558e-01 1.788651e-01 6.029694e-04 -3.922424e-04 -5.382460e-02\n"
      "R_03: 9.995599e-01 1.699522e-02 -2.431313e-02 -1.704422e-02 9.998531e-01 -1.809756e-03 2.427880e-02 2.223358e-03 9.997028e-01\n"
      "T_03: -4.731050e-01 5.551470e-03 -5.250882e-03\n";
  Calibration c = import_kitti({"calib_cam_to_cam.txt", text}, ImportOptions{});
  EXPECT_NEAR(c.baseline_m(), 0.5327, 0.001);  // the colour pair's ~0.54 m baseline
  EXPECT_LT(c.T[0], 0);
  EXPECT_EQ(c.left.size, cv::Size(1392, 512));
  ImportOptions o;
  o.kitti_left = 0;
  EXPECT_CONTAINS(error_message([&] { import_kitti({"calib_cam_to_cam.txt", text}, o); }, ExitCode::kUsage),
                  "calib_cam_to_cam.txt: K_00 = missing");
}

// Every importer reads its image size through checked_image_size: 1e10 or 3.5 is a
// usage error naming file, key and value, not an int cast out of range (UBSan).
TEST(Formats, EveryImporterRefusesImageSizesAnIntCannotHold) {
  const Calibration c = rig_with_distortion();
  const std::string w = std::to_string(c.left.size.width);
  auto replace = [](std::string text, const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? text : text.replace(at, from.size(), to);
  };
  for (const std::string huge : {"1e10", "-5", "3.5", "40000"}) {
    SCOPED_TRACE(huge);
    std::string yml = export_opencv_yaml(c);
    const size_t at = yml.find("imageSize");
    ASSERT_NE(at, std::string::npos);
    yml = yml.substr(0, at) + replace(yml.substr(at), w, huge);
    std::string m = error_message([&] { import_opencv_yaml({{"rig.yml", yml}}, ImportOptions{}); }, ExitCode::kUsage);
    EXPECT_CONTAINS(m, "rig.yml: imageSize = ");

    auto [l, r] = export_ros(c);
    l = replace(l, "image_width: " + w, "image_width: " + huge);
    m = error_message([&] { import_ros({"left.yaml", l}, nullptr); }, ExitCode::kUsage);
    EXPECT_CONTAINS(m, "left.yaml: image_width = ");

    const std::string chain = replace(export_kalibr(c), "resolution: [" + w, "resolution: [" + huge);
    m = error_message([&] { import_kalibr({"camchain.yaml", chain}); }, ExitCode::kUsage);
    EXPECT_CONTAINS(m, "camchain.yaml: cam0.resolution = ");

    const std::string mb = "cam0=[3997.684 0 1176.728; 0 3997.684 1011.728; 0 0 1]\n"
                           "cam1=[3997.684 0 1307.839; 0 3997.684 1011.728; 0 0 1]\n"
                           "doffs=131.111\nbaseline=193.001\nwidth=2964\nheight=" + huge + "\n";
    m = error_message([&] { import_middlebury({"calib.txt", mb}); }, ExitCode::kUsage);
    EXPECT_CONTAINS(m, "calib.txt: height = ");

    std::string kitti;
    for (const char* cam : {"02", "03"})
      kitti += std::string("S_") + cam + ": " + huge + " 5.12e+02\nK_" + cam + ": 959.8 0 696 0 956.9 224 0 0 1\nD_" +
               cam + ": 0 0 0 0 0\nR_" + cam + ": 1 0 0 0 1 0 0 0 1\nT_" + cam + ": " +
               (cam[1] == '2' ? "0.06" : "-0.47") + " 0 0\n";
    m = error_message([&] { import_kitti({"calib_cam_to_cam.txt", kitti}, ImportOptions{}); }, ExitCode::kUsage);
    EXPECT_CONTAINS(m, "calib_cam_to_cam.txt: S_02 = ");
    EXPECT_CONTAINS(m, "whole number in [1, 32768]");
  }
}

TEST(YamlText, IndentsKalibrStyleSequences) {
  EXPECT_EQ(normalise_yaml("a:\n  T:\n  - [1, 2]\n  - [3, 4]\n  b: 1\n"),
            "%YAML:1.0\n---\na:\n  T:\n    - [1, 2]\n    - [3, 4]\n  b: 1\n");
}

}  // namespace
}  // namespace noctua::calib
