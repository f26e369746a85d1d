// Online decalibration: an ideal rectified rig sees a textured 3D scene; from frame
// 3 on the right camera is turned by 0.2 degrees about one of its axes. The monitor
// must flag it (and not an unperturbed sequence), and the re-fitted rotation must
// agree with the true one within 0.02 degrees where dy can see it. (The scene is
// small — 480 x 360, 5 frames — so that AKAZE on every frame stays within the unit
// test time on a loaded machine.)
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <map>

#include "calib/decalibration.hpp"
#include "textured_scene.hpp"

namespace noctua::calib {
namespace {

// Frames 0-1 calibrated, 2-4 turned; with a window of 3 the detection fires at frame
// 3 (2 of 3 frames above the threshold), the re-fit pools frames 2 and 3, and frame 4
// is checked under the new calibration.
constexpr int kFrames = 5, kOnset = 2;

DecalibrationOptions test_options() {
  DecalibrationOptions o;
  o.window = 3;
  o.pool_frames = 2;
  return o;
}

struct SeqRun {
  std::vector<FrameReport> frames;
  std::vector<RecalibrationEvent> events;
  Calibration final_calibration;
  double ms_per_frame = 0;
  std::vector<RayMatch> turned;  // rays of the matches of the turned frames
};

enum class Input { kRaw, kRectified, kRawDistorted };

// The left images never change between tests: their features are found once.
const Features& left_features(Input input, int k, const cv::Mat& left, const ResidualOptions& ro) {
  static std::map<std::pair<bool, int>, Features> cache;
  const std::pair<bool, int> key(input == Input::kRawDistorted, k);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, detect_features(prepare_for_features(left, ro), ro)).first;
  return it->second;
}

SeqRun run_sequence(const cv::Matx33d& dR, const DecalibrationOptions& o, Input input = Input::kRaw) {
  const Calibration rig = input == Input::kRawDistorted ? scene::distorted_rig() : scene::ideal_rig();
  PairGeometry g = input == Input::kRectified ? PairGeometry::rectified_with(rig, scene::identity_rectification())
                                              : PairGeometry::raw(rig);
  ResidualOptions ro;
  DecalibrationMonitor m(g, o, ro, RotationFitOptions{});
  double seconds = 0;
  std::vector<RayMatch> turned;
  for (int k = 0; k < kFrames; ++k) {
    const cv::Matx33d turn = k >= kOnset ? dR : cv::Matx33d::eye();
    auto [l, r] = input == Input::kRawDistorted ? scene::raw_pair(k, turn) : scene::stereo_pair(k, turn);
    const auto t0 = std::chrono::steady_clock::now();
    auto matches = match_features(left_features(input, k, l, ro), detect_features(prepare_for_features(r, ro), ro), ro);
    m.process_matches(matches);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (k >= kOnset) {
      auto rays = rays_of_matches(matches, g);
      turned.insert(turned.end(), rays.begin(), rays.end());
    }
  }
  return {m.frames(), m.events(), m.calibration(), 1000 * seconds / kFrames, turned};
}

void print(const char* name, const SeqRun& r) {
  for (const auto& f : r.frames)
    std::printf("%s frame %zu: %d matches, median %.3f px, window %.3f px, %s %s\n", name, f.index, f.residual.matches,
                f.residual.median_px, f.window_median_px, state_name(f.state).c_str(), f.note.c_str());
  for (const auto& e : r.events)
    std::printf("%s event: detected %zu onset %zu fixed %zu, %.3f -> %.3f px, dR (%.4f %.4f %.4f) deg +- (%.4f %.4f %.4f)\n",
                name, e.detected_frame, e.onset_frame, e.recalibrated_frame, e.residual_before_px, e.residual_after_px,
                e.fit.rvec_deg[0], e.fit.rvec_deg[1], e.fit.rvec_deg[2], e.fit.std_deg[0], e.fit.std_deg[1],
                e.fit.std_deg[2]);
  std::printf("%s: %.1f ms per frame (features, matching, monitor)\n", name, r.ms_per_frame);
}

void print_error(const char* name, double err_deg) {
  std::printf("%s: |angle(R_est R_true^-1)| = %.4f deg\n", name, err_deg);
}

// Error of the final extrinsic rotation against the truth dR R0, degrees.
double rotation_error_deg(const SeqRun& r, const cv::Matx33d& dR) {
  return rotation_angle_deg(r.final_calibration.R * (dR * scene::ideal_rig().R).t());
}

void expect_detected_and_corrected(const SeqRun& r, const cv::Matx33d& dR, double tolerance_deg) {
  ASSERT_EQ(r.events.size(), 1u);
  const auto& e = r.events[0];
  EXPECT_EQ(e.onset_frame, static_cast<size_t>(kOnset));
  EXPECT_GE(e.detected_frame, static_cast<size_t>(kOnset));
  EXPECT_LE(e.detected_frame, static_cast<size_t>(kOnset + 1));  // the window median needs 2 of 3 frames
  EXPECT_EQ(e.recalibrated_frame, e.detected_frame);
  print_error("fit", rotation_error_deg(r, dR));
  EXPECT_LT(rotation_error_deg(r, dR), tolerance_deg);
  EXPECT_NEAR(e.fit.angle_deg, 0.2, tolerance_deg);
  EXPECT_LT(e.residual_after_px, 0.5 * e.residual_before_px);
  for (size_t k = 0; k < r.frames.size(); ++k) {
    const RigState want = k < e.detected_frame ? RigState::kOk : RigState::kRecalibrated;
    EXPECT_EQ(r.frames[k].state, want) << "frame " << k;
  }
  // After the re-fit the residual is back at the level of the ideal rig.
  EXPECT_LT(r.frames.back().residual.median_px, 0.3);
  EXPECT_EQ(r.frames.back().calibration, 1);
}

TEST(decalibration, NoFalseAlarmOnACalibratedRig) {
  SeqRun r = run_sequence(cv::Matx33d::eye(), test_options());
  print("none", r);
  EXPECT_TRUE(r.events.empty());
  for (const auto& f : r.frames) {
    EXPECT_EQ(f.state, RigState::kOk);
    EXPECT_GT(f.residual.matches, 200);
    EXPECT_LT(f.residual.median_px, 0.25);
  }
}

TEST(decalibration, PitchIsDetectedAndCorrected) {
  const cv::Matx33d dR = scene::rotation_deg({1, 0, 0}, 0.2);
  SeqRun r = run_sequence(dR, test_options());
  print("pitch", r);
  expect_detected_and_corrected(r, dR, 0.02);
  // On this scene yaw's 1-sigma (~0.006 degrees) is under the default bound: all
  // three axes are refit.
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_TRUE(r.events[0].fit.yaw_refit);
  EXPECT_LT(r.events[0].fit.free_std_deg[1], RotationFitOptions{}.yaw_sigma_max_deg);
}

TEST(decalibration, RollIsDetectedAndCorrected) {
  // A roll tilts the rows: dy = angle * (x - cx), median 0.29 px on these 480 px wide
  // frames — below the default threshold (0.5 px, for real rigs whose healthy
  // median is 0.15-0.7 px), well above this rig's healthy 0.035 px.
  const cv::Matx33d dR = scene::rotation_deg({0, 0, 1}, 0.2);
  DecalibrationOptions o = test_options();
  o.threshold_px = 0.15;
  SeqRun r = run_sequence(dR, o);
  print("roll", r);
  expect_detected_and_corrected(r, dR, 0.02);
}

TEST(decalibration, RectifiedInputGivesTheSameCorrection) {
  const cv::Matx33d dR = scene::rotation_deg({1, 0, 1}, 0.2);
  SeqRun r = run_sequence(dR, test_options(), Input::kRectified);
  print("pitch+roll rectified", r);
  expect_detected_and_corrected(r, dR, 0.02);
}

// Raw frames of a rig with barrel distortion (k1 = -0.18): the matches are
// undistorted with the calibration, and the rotation is recovered as well.
TEST(decalibration, RawDistortedInputIsUndistorted) {
  const cv::Matx33d dR = scene::rotation_deg({1, 0, 0}, 0.2);
  SeqRun r = run_sequence(dR, test_options(), Input::kRawDistorted);
  print("pitch raw distorted", r);
  ASSERT_EQ(r.events.size(), 1u);
  const double err = rotation_angle_deg(r.final_calibration.R * (dR * scene::distorted_rig().R).t());
  print_error("fit", err);
  EXPECT_LT(err, 0.02);
  EXPECT_EQ(r.frames.back().state, RigState::kRecalibrated);
}

// Yaw changes the disparity and reaches dy only as angle * x * y / f: here a median of
// ~0.09 px, 2.5x the healthy level, below any threshold a real rig could use. The
// re-fit itself, given the turned frames, still recovers it, with a 1-sigma that
// says how much less the matches constrain yaw than pitch.
TEST(decalibration, YawIsBarelyObservable) {
  const cv::Matx33d dR = scene::rotation_deg({0, 1, 0}, 0.2);
  DecalibrationOptions o = test_options();
  o.threshold_px = 0.15;
  SeqRun r = run_sequence(dR, o);
  print("yaw", r);
  EXPECT_TRUE(r.events.empty());
  const auto t0 = std::chrono::steady_clock::now();
  RotationFit fit = fit_right_rotation(r.turned, scene::ideal_rig(), RotationFitOptions{});
  std::printf("fit of %zu matches: %.1f ms\n", r.turned.size(),
              1000 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  ASSERT_TRUE(fit.ok) << fit.failure;
  const double err = rotation_angle_deg(fit.dR * dR.t());
  std::printf("yaw fit: (%.4f %.4f %.4f) deg +- (%.4f %.4f %.4f), error %.4f deg\n", fit.rvec_deg[0], fit.rvec_deg[1],
              fit.rvec_deg[2], fit.std_deg[0], fit.std_deg[1], fit.std_deg[2], err);
  EXPECT_GT(fit.std_deg[1], 5 * fit.std_deg[0]);  // yaw is the weak axis
  EXPECT_LT(err, 0.05);
  EXPECT_TRUE(fit.yaw_refit);

  // The price of holding yaw (a bound below its 1-sigma): a pure yaw turn is left
  // uncorrected, and pitch and roll do not absorb it (its dy ~ x y / f is neither).
  RotationFitOptions hold;
  hold.yaw_sigma_max_deg = 0;
  RotationFit held = fit_right_rotation(r.turned, scene::ideal_rig(), hold);
  ASSERT_TRUE(held.ok) << held.failure;
  std::printf("yaw held: (%.4f %.4f %.4f) deg +- (%.4f %.4f %.4f)\n", held.rvec_deg[0], held.rvec_deg[1],
              held.rvec_deg[2], held.std_deg[0], held.std_deg[1], held.std_deg[2]);
  EXPECT_FALSE(held.yaw_refit);
  EXPECT_EQ(held.std_deg[1], 0.0);
  EXPECT_EQ(held.free_std_deg, fit.std_deg);  // the three-axis fit that decided the hold
  EXPECT_LT(std::abs(held.rvec_deg[1]), 1e-6);
  EXPECT_LT(std::abs(held.rvec_deg[0]), 0.01);
  EXPECT_LT(std::abs(held.rvec_deg[2]), 0.01);
  EXPECT_NEAR(rotation_angle_deg(held.dR * dR.t()), 0.2, 0.01);
}

}  // namespace
}  // namespace noctua::calib
