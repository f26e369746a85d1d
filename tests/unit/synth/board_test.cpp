// Calibration boards: each pattern renders where its features should be. A board
// posed in front of a small visible rig is rendered noise-free, detected with
// noctua-calibrate's detectors, and every detected feature must lie on the
// projection of the TargetSpec's feature it is reported as (ChArUco ids exactly;
// the other patterns up to the grid's 180-degree symmetry).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "calib/detect.hpp"
#include "synth/board.hpp"
#include "synth/camera.hpp"
#include "synth/frame.hpp"

namespace noctua::synth {
namespace {

using nlohmann::json;

json board_scene(const json& target, const json& rotation_deg, double distance) {
  json rig = {{"name", "cam"}, {"modality", "visible"}, {"width", 320}, {"height", 240}, {"focal_px", 330.0},
              {"baseline_m", 0.2}};
  return {{"version", 1},
          {"terrain", {{"enabled", false}}},
          {"objects", {{{"type", "board"}, {"target", target}, {"position", {distance, -0.05, 0.02}},
                        {"rotation_deg", rotation_deg}}}},
          {"light", {{"direction", {-1, 0, 0}}, {"sun", 0.8}, {"ambient", 0.2}}},
          {"sky", {{"visible", 0.5}}},
          {"rigs", json::array({rig})},
          {"trajectory", {{"type", "static"}}}};
}

// Largest distance (px) between a detected feature and the projection of its board point.
double feature_error(const json& target, const json& rotation_deg, bool allow_reversed, int* found_points,
                     double distance = 1.6) {
  Scene s = parse_scene(board_scene(target, rotation_deg, distance), "board.json");
  TerrainModel terrain(s.terrain);
  PlanckBand planck;
  BoardTextures boards = board_textures(s);
  FrameSettings fs;
  fs.noise = false;
  RigFrame f = render_frame({s, terrain, planck, &boards}, 0, {0}, fs).front();
  const Object& ob = s.objects[0];
  const BoardSpec& b = *ob.board;
  calib::DetectOptions opt;
  calib::Detection det = calib::detect_target(f.left, b.target, opt);
  *found_points = static_cast<int>(det.points.size());
  if (!det.found) return 1e9;
  StereoCamera cam(s.rigs[0], pose_at(s.trajectory, 0));
  Pose world_from_object = Pose::Identity();
  world_from_object.translation() = ob.position;
  world_from_object.linear() = rotation_rpy(ob.rotation.x(), ob.rotation.y(), ob.rotation.z());
  const auto obj = b.target.object_points();
  const Vec2 o = pattern_origin(b);
  auto projected = [&](int id) {
    Vec3 local(ob.size.x() / 2, o.x() + obj[id].x - b.width_m() / 2, b.height_m() / 2 - (o.y() + obj[id].y));
    double u, v;
    EXPECT_TRUE(cam.project(View::kLeft, world_from_object * local, u, v));
    return cv::Point2d(u, v);
  };
  double best = 1e9;
  for (int reversed = 0; reversed <= (allow_reversed ? 1 : 0); ++reversed) {
    double worst = 0;
    for (size_t k = 0; k < det.points.size(); ++k) {
      int id = reversed ? static_cast<int>(obj.size()) - 1 - det.ids[k] : det.ids[k];
      cv::Point2d d = cv::Point2d(det.points[k]) - projected(id);
      worst = std::max(worst, std::hypot(d.x, d.y));
    }
    best = std::min(best, worst);
  }
  return best;
}

TEST(Board, ChessboardCornersWhereTheyShouldBe) {
  int n = 0;
  double e = feature_error({{"type", "chessboard"}, {"cols", 9}, {"rows", 6}, {"square_m", 0.05}}, {8, 12, 195}, true, &n);
  EXPECT_EQ(n, 54);
  EXPECT_LT(e, 0.12);
}

TEST(Board, CharucoIdsAndCornersExact) {
  int n = 0;
  double e = feature_error({{"type", "charuco"}, {"cols", 7}, {"rows", 5}, {"square_m", 0.1}, {"marker_m", 0.075},
                            {"dictionary", "DICT_4X4_50"}},
                           {-5, 10, 170}, false, &n);
  EXPECT_GE(n, 20);  // of 24: ChArUco may skip corners whose neighbouring markers are small
  // Ids are absolute: a mirrored or rotated print would be off by whole squares. The
  // corners are interpolated from 20-px squares, so less exact than the chessboard's.
  EXPECT_LT(e, 0.25);
}

TEST(Board, CircleGridsCentresWhereTheyShouldBe) {
  int n = 0;
  double e = feature_error({{"type", "circles"}, {"cols", 7}, {"rows", 5}, {"square_m", 0.08}}, {0, 8, 190}, true, &n);
  EXPECT_EQ(n, 35);
  EXPECT_LT(e, 0.25);  // blob centres under perspective are off by a fraction of a pixel
  e = feature_error({{"type", "acircles"}, {"cols", 4}, {"rows", 11}, {"square_m", 0.12}}, {0, -6, 185}, true, &n, 2.0);
  EXPECT_EQ(n, 44);
  EXPECT_LT(e, 0.25);
}

TEST(Board, TextureIsAreaAveraged) {
  BoardSpec b;
  b.target.type = "chessboard", b.target.cols = 5, b.target.rows = 4, b.target.square_m = 0.1, b.margin_m = 0.1;
  BoardTexture t(b);
  const Vec2 o = pattern_origin(b);
  // Square centres are pure (top-left square dark), a corner is the mean of four squares at any footprint.
  EXPECT_NEAR(t.value(o.x() - 0.05, o.y() - 0.05, 0.001), 0.0, 1e-6);
  EXPECT_NEAR(t.value(o.x() + 0.05, o.y() - 0.05, 0.001), 1.0, 1e-6);
  for (double fp : {0.001, 0.01, 0.03}) EXPECT_NEAR(t.value(o.x(), o.y(), fp), 0.5, 1e-6) << fp;
  // Far away the board averages to grey.
  EXPECT_NEAR(t.value(o.x() + 0.2, o.y() + 0.15, 0.4), 0.5, 0.1);
}

}  // namespace
}  // namespace noctua::synth
