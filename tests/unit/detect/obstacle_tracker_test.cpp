#include "detect/obstacle_tracker.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/option_set.hpp"
#include "expect_error.hpp"

namespace noctua::detect {
namespace {

constexpr double kFocalPx = 500;  // for the image ellipses of the synthetic observations

// A round-ish obstacle of radius `size_m` at camera-frame `c`, its centre
// covariance sigma^2 I, its image ellipse what a 500 px camera would see.
ObstacleObservation observation(const cv::Vec3d& c, double sigma, double size_m, double intensity) {
  ObstacleObservation o;
  o.centre_m = c;
  o.centre_cov = sigma * sigma * cv::Matx33d::eye();
  o.semi_axes_m = {size_m, size_m, size_m};
  o.semi_major_px = kFocalPx * size_m / cv::norm(c);
  o.semi_minor_px = 0.6 * o.semi_major_px;
  o.mean_intensity = intensity;
  return o;
}

const Track* find(const TrackerFrame& f, int id) {
  for (const Track& t : f.tracks)
    if (t.id == id) return &t;
  return nullptr;
}

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

TEST(ObstacleTracker, ConstantVelocityObstacleConverges) {
  TrackerOptions o;
  o.centre_sigma_m = 0;  // the stated covariance is the true noise
  o.accel_sigma_m_s2 = 0.5;
  ObstacleTracker tracker(o, CorridorOptions{});
  const double sigma = 0.3, dt = 0.1;
  const cv::Vec3d p0(2, 0.5, 30), v(-0.5, 0, -5);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, sigma);
  double raw = 0, filtered = 0;
  int n = 0;
  TrackerFrame f;
  for (int k = 0; k < 40; ++k) {
    const cv::Vec3d truth = p0 + k * dt * v;
    const cv::Vec3d z = truth + cv::Vec3d(noise(rng), noise(rng), noise(rng));
    f = tracker.update({observation(z, sigma, 0.5, 100)}, k * dt);
    ASSERT_EQ(f.tracks.size(), 1u) << "frame " << k;
    const Track& t = f.tracks[0];
    EXPECT_EQ(t.id, 1);
    EXPECT_EQ(t.is_hypothesis, k >= 2) << "frame " << k;  // 3 of a 5-frame window at 0.6
    EXPECT_FALSE(f.world_frame);
    if (k >= 20) {
      raw += cv::norm(z - truth);
      filtered += cv::norm(t.position - truth);
      ++n;
    }
  }
  raw /= n, filtered /= n;
  // A raw 3D error averages about 1.6 sigma; the filter's must be below sigma
  // (and well below the raw one: about 0.44 of it here).
  EXPECT_GT(raw, sigma);
  EXPECT_LT(filtered, sigma) << "raw " << raw;
  EXPECT_LT(filtered, 0.6 * raw) << "filtered " << filtered;
  EXPECT_LT(cv::norm(f.tracks[0].velocity - v), 0.6);
  // The reported covariance is consistent with that error (within a factor of a few).
  const double sd = std::sqrt(f.tracks[0].covariance(0, 0) + f.tracks[0].covariance(1, 1) + f.tracks[0].covariance(2, 2));
  EXPECT_GT(sd, 0.3 * filtered);
  EXPECT_LT(sd, 3 * filtered);
}

// Two obstacles of different size and brightness cross at the same depth. In
// the frame after the crossing their measurements are pushed towards each
// other's predictions, so that position alone assigns them swapped.
struct Crossing {
  std::vector<int> id_a, id_b;  // per frame, the track ids of A's and B's observations
};
Crossing cross(const TrackerOptions& o) {
  ObstacleTracker tracker(o, CorridorOptions{});
  Crossing c;
  const double dt = 0.1;
  for (int k = 0; k <= 20; ++k) {
    double xa = -3 + 0.3 * k, xb = -xa;
    if (k == 11) xa -= 0.4, xb += 0.4;  // true +0.3 / -0.3, measured -0.1 / +0.1
    const TrackerFrame f = tracker.update(
        {observation({xa, 0, 15}, 0.15, 0.4, 60), observation({xb, 0, 15}, 0.15, 0.8, 160)}, k * dt);
    c.id_a.push_back(f.observation_track[0]);
    c.id_b.push_back(f.observation_track[1]);
  }
  return c;
}

TEST(ObstacleTracker, CrossingObstaclesKeepTheirIdsByEllipseAndIntensity) {
  TrackerOptions o;
  o.centre_sigma_m = 0;
  const Crossing c = cross(o);
  for (size_t k = 0; k < c.id_a.size(); ++k) {
    EXPECT_EQ(c.id_a[k], 1) << "frame " << k;
    EXPECT_EQ(c.id_b[k], 2) << "frame " << k;
  }
  // The same frames on position alone swap at frame 11: the test above can fail.
  o.ellipse_weight = 0;
  o.intensity_weight = 0;
  const Crossing p = cross(o);
  EXPECT_EQ(p.id_a[10], 1);
  EXPECT_EQ(p.id_a[11], 2);
  EXPECT_EQ(p.id_b[11], 1);
  // Ellipse alone (no intensity) and intensity alone each suffice here.
  o.ellipse_weight = 1;
  EXPECT_EQ(cross(o).id_a[11], 1);
  o.ellipse_weight = 0;
  o.intensity_weight = 1;
  EXPECT_EQ(cross(o).id_a[11], 1);
}

TEST(ObstacleTracker, TiesGoToTheLowerTrackIdThenObservationIndex) {
  ObstacleTracker tracker(TrackerOptions{}, CorridorOptions{});
  const ObstacleObservation a = observation({0, 0, 8}, 0.05, 0.5, 100);
  TrackerFrame f;
  for (int k = 0; k < 4; ++k) {
    f = tracker.update({a, a}, 0.1 * k);
    EXPECT_EQ(f.observation_track, (std::vector<int>{1, 2})) << "frame " << k;
  }
  ASSERT_EQ(f.tracks.size(), 2u);
  EXPECT_TRUE(f.tracks[0].collision && f.tracks[1].collision);
  EXPECT_EQ(f.tracks[0].path_distance_m, f.tracks[1].path_distance_m);
  EXPECT_EQ(f.nearest_collision_id, 1);
}

TEST(ObstacleTracker, LeavingTheVolumeDropsTheTrackAndANewObstacleGetsANewId) {
  TrackerOptions o;
  o.max_azimuth_deg = 30;  // leaves at x = 10 tan 30 = 5.77 m
  ObstacleTracker tracker(o, CorridorOptions{});
  const double dt = 0.1;
  int left_at = -1;
  for (int k = 0; k < 25; ++k) {
    const cv::Vec3d c(0.4 * k, 0, 10);  // 4 m/s to the right
    const TrackerFrame f = tracker.update({observation(c, 0.05, 0.3, 90)}, k * dt);
    if (std::atan2(c[0], c[2]) < 28 * M_PI / 180) {
      ASSERT_EQ(f.tracks.size(), 1u) << "frame " << k;
      EXPECT_EQ(f.tracks[0].id, 1);
    }
    if (contains(f.dropped_left, 1)) {
      left_at = k;
      EXPECT_EQ(f.observation_track[0], 1);  // it updated the track, which then left
      EXPECT_TRUE(f.tracks.empty());
    } else if (left_at >= 0) {
      // Still seen by the segmentation, but outside the volume: no track.
      EXPECT_TRUE(f.tracks.empty()) << "frame " << k;
      EXPECT_EQ(f.observation_track[0], -1);
    }
  }
  EXPECT_TRUE(left_at == 14 || left_at == 15) << left_at;  // x = 5.6 / 6.0 m
  const TrackerFrame f = tracker.update({observation({0, 0, 12}, 0.05, 0.3, 90)}, 2.5);
  ASSERT_EQ(f.tracks.size(), 1u);
  EXPECT_EQ(f.tracks[0].id, 2);
  EXPECT_TRUE(contains(f.born, 2));
  // Outside the range limits nothing is born either.
  const TrackerFrame far = tracker.update({observation({0, 0, 12}, 0.05, 0.3, 90), observation({0, 0, 80}, 0.5, 1, 90)}, 2.6);
  EXPECT_EQ(far.observation_track[1], -1);
  EXPECT_EQ(far.tracks.size(), 1u);
}

TEST(ObstacleTracker, SingleSpuriousObservationNeverBecomesAHypothesis) {
  TrackerOptions o;  // window 5, threshold 0.6, max 3 missed frames
  ObstacleTracker tracker(o, CorridorOptions{});
  int spurious = -1;
  bool spurious_dropped = false;
  for (int k = 0; k < 15; ++k) {
    std::vector<ObstacleObservation> obs = {observation({0.3, 0, 10}, 0.05, 0.5, 120)};
    // In the corridor, nearer than the real obstacle: a false alarm if it were trusted.
    if (k == 5) obs.push_back(observation({0, 0.2, 6}, 0.05, 0.3, 40));
    const TrackerFrame f = tracker.update(obs, 0.1 * k);
    const Track* real = find(f, 1);
    ASSERT_NE(real, nullptr);
    EXPECT_NEAR(real->confidence, std::min(k + 1, 5) / 5.0, 1e-12) << "frame " << k;
    EXPECT_EQ(real->collision, k >= 2) << "frame " << k;
    if (k == 5) spurious = f.observation_track[1];
    if (spurious > 0) {
      const Track* s = find(f, spurious);
      if (s) {
        EXPECT_FALSE(s->is_hypothesis) << "frame " << k;
        EXPECT_FALSE(s->collision);
        EXPECT_NEAR(s->confidence, 0.2, 1e-12);
        EXPECT_EQ(s->misses, k - 5);
      }
      if (contains(f.dropped_missed, spurious)) {
        EXPECT_EQ(k, 5 + o.max_missed_frames + 1);
        spurious_dropped = true;
      }
      if (k >= 5 && k <= 8) {
        ASSERT_NE(s, nullptr) << "frame " << k;
        EXPECT_TRUE(s->in_corridor);
      }
    }
    if (k >= 2) EXPECT_EQ(f.nearest_collision_id, 1) << "frame " << k;
    else EXPECT_EQ(f.nearest_collision_id, -1);
  }
  EXPECT_EQ(spurious, 2);
  EXPECT_TRUE(spurious_dropped);
}

TEST(ObstacleTracker, CorridorLabelsTheObstacleOnThePathWithItsDistance) {
  TrackerOptions o;
  CorridorOptions c;  // 2 m wide, 2 m high, 30 m long, along the camera's +z (no poses)
  ObstacleTracker tracker(o, c);
  TrackerFrame f;
  for (int k = 0; k < 6; ++k)
    f = tracker.update({observation({4, 0, 12}, 0.05, 0.5, 80), observation({0.2, -0.3, 12}, 0.05, 0.5, 200),
                        observation({1.2, 0, 25}, 0.05, 0.5, 140)},
                       0.1 * k);
  ASSERT_EQ(f.tracks.size(), 3u);
  const Track& off = f.tracks[0];
  const Track& on = f.tracks[1];
  const Track& edge = f.tracks[2];  // 1.2 - 0.5 = 0.7 m off the line, within the 1 m half width
  EXPECT_TRUE(off.is_hypothesis && on.is_hypothesis && edge.is_hypothesis);
  EXPECT_FALSE(off.in_corridor);
  EXPECT_FALSE(off.collision);
  EXPECT_TRUE(on.collision);
  EXPECT_TRUE(edge.collision);
  EXPECT_NEAR(on.path_distance_m, 11.5, 0.02);
  EXPECT_NEAR(edge.path_distance_m, 24.5, 0.02);
  EXPECT_NEAR(on.range_m, std::sqrt(0.04 + 0.09 + 144), 0.02);
  EXPECT_EQ(f.nearest_collision_id, on.id);
  EXPECT_NEAR(f.nearest_collision_distance_m, 11.5, 0.02);
  // A narrower corridor leaves the edge one out.
  c.width_m = 1.0;
  ObstacleTracker narrow(o, c);
  for (int k = 0; k < 6; ++k) f = narrow.update({observation({1.2, 0, 25}, 0.05, 0.5, 140)}, 0.1 * k);
  EXPECT_FALSE(f.tracks[0].collision);
  EXPECT_EQ(f.nearest_collision_id, -1);
}

// World (x forward, y left, z up) from a camera looking along world +x at `pos`.
Rigid forward_camera(const cv::Vec3d& pos) {
  Rigid wc;
  wc.R = cv::Matx33d(0, 0, 1,   //
                     -1, 0, 0,  //
                     0, -1, 0);
  wc.t = pos;
  return wc;
}

TEST(ObstacleTracker, StaticObstacleFromAMovingCameraHasZeroWorldVelocity) {
  TrackerOptions o;
  o.centre_sigma_m = 0;
  o.accel_sigma_m_s2 = 0.5;  // a static obstacle and a steady camera
  ObstacleTracker world(o, CorridorOptions{}), camera(o, CorridorOptions{});
  const cv::Vec3d p(30, 0.9, 2);  // world
  const double sigma = 0.1, dt = 0.1;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, sigma);
  TrackerFrame fw, fc;
  Rigid wc;
  for (int k = 0; k < 30; ++k) {
    wc = forward_camera({5 * k * dt, 0, 2});  // 5 m/s along world x
    const cv::Vec3d c = wc.inverse() * p + cv::Vec3d(noise(rng), noise(rng), noise(rng));
    const std::vector<ObstacleObservation> obs = {observation(c, sigma, 0.5, 100)};
    fw = world.update(obs, k * dt, wc);
    fc = camera.update(obs, k * dt);
    ASSERT_EQ(fw.tracks.size(), 1u);
    if (k >= 1) {
      EXPECT_TRUE(fw.corridor.from_velocity);
      EXPECT_NEAR(cv::norm(fw.corridor.along - cv::Vec3d(1, 0, 0)), 0, 1e-9);
    }
  }
  const Track& t = fw.tracks[0];
  EXPECT_TRUE(fw.world_frame);
  EXPECT_LT(cv::norm(t.velocity), 0.3) << t.velocity;
  EXPECT_LT(cv::norm(t.position - p), 0.2) << t.position;
  // In the camera frame the same obstacle approaches at 5 m/s.
  EXPECT_NEAR(fc.tracks[0].velocity[2], -5, 0.3);
  // 0.9 m to the left with a 0.5 m radius: in the 2 m wide corridor, 0.5 m short of 30 - 14.5.
  EXPECT_TRUE(t.collision);
  EXPECT_NEAR(t.path_distance_m, 30 - wc.t[0] - 0.5, 0.15);
}

TEST(ObstacleTracker, BadOptionsGiveOneMessageNamingKeyAndValue) {
  EXPECT_TRUE(TrackerOptions{}.violations().empty());
  TrackerOptions o;
  o.gate_chi2 = -1;
  auto v = o.violations();
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0], "track.gate_chi2 = -1: must be in [0.01, 1e+06]");
  o = TrackerOptions{};
  o.min_range_m = 5;
  o.max_range_m = 5;
  v = o.violations();
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0], "track.max_range_m = 5: must be greater than track.min_range_m (5)");
  o = TrackerOptions{};
  o.hypothesis_confidence = 0.2;
  v = o.violations();
  ASSERT_EQ(v.size(), 1u);
  EXPECT_CONTAINS(v[0], "track.hypothesis_confidence = 0.2: must be greater than 1/track.confidence_window (0.2)");
  o = TrackerOptions{};
  o.confidence_window = 65;  // out of range: only its own message
  v = o.violations();
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0], "track.confidence_window = 65: must be in [1, 64]");
  // The tracker reports both option sets at once.
  o.max_azimuth_deg = 90;
  CorridorOptions c;
  c.height_m = -2;
  const std::string m = test::error_message([&] { ObstacleTracker(o, c); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "track.confidence_window = 65");
  EXPECT_CONTAINS(m, "track.max_azimuth_deg = 90: must be in [0.1, 89]");
  EXPECT_CONTAINS(m, "corridor.height_m = -2");
  // Declared once, under the noctua-detect prefixes.
  OptionSet set;
  declare_options(set, kTrackPrefix, TrackerOptions{}, "track");
  ASSERT_NE(set.find("track.gate_chi2"), nullptr);
  EXPECT_EQ(set.find("track.max_azimuth_deg")->unit, "deg");
  set.apply_assignment("track.max_missed_frames=7", "--set");
  EXPECT_EQ(load_options<TrackerOptions>(set, kTrackPrefix).max_missed_frames, 7);
}

TEST(ObstacleTracker, BadFramesAreErrorsNamingWhatIsWrong) {
  ObstacleTracker t(TrackerOptions{}, CorridorOptions{});
  t.update({observation({0, 0, 10}, 0.1, 0.5, 100)}, 1.0);
  std::string m = test::error_message([&] { t.update({}, 0.5); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "t = 0.5: frame times must not decrease");
  m = test::error_message([&] { t.update({}, 2.0, Rigid{}); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "pose = given: poses must be given on every frame or on none");
  TrackerOptions exact;
  exact.centre_sigma_m = 0;
  ObstacleTracker e(exact, CorridorOptions{});
  ObstacleObservation zero = observation({0, 0, 10}, 0, 0.5, 100);
  m = test::error_message([&] { e.update({observation({1, 0, 10}, 0.1, 0.5, 100), zero}, 0); }, ExitCode::kRuntime);
  EXPECT_CONTAINS(m, "observation 1: centre_cov plus centre_sigma_m^2 I is not positive definite");
  ObstacleObservation nan = observation({0, 0, 10}, 0.1, 0.5, 100);
  nan.centre_m[1] = NAN;
  m = test::error_message([&] { e.update({nan}, 0); }, ExitCode::kRuntime);
  EXPECT_CONTAINS(m, "observation 0: centre_m is not finite");
  // With the default jitter term a zero stereo covariance is usable.
  EXPECT_EQ(t.update({zero}, 2.0).tracks.size(), 1u);
}

}  // namespace
}  // namespace noctua::detect
