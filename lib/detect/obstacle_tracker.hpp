#pragma once
// VISTA-style multi-obstacle tracking: one Kalman filter per obstacle over the
// per-frame ObstacleObservation list of the segmentation, with a collision
// corridor (collision_corridor.hpp) along the vehicle's path.
//
// Tracking frame. With poses (world_from_camera per frame) the filters run in
// the world (inertial) frame, so a static obstacle has zero velocity whatever
// the vehicle does; without poses they run in the camera frame. The choice is
// made by the first frame and may not change.
//
// Filter. State [p, v] (metres, m/s), constant velocity. Prediction over dt
// adds piecewise-constant white acceleration of sigma `accel_sigma_m_s2` per
// axis: Q = sigma^2 [dt^4/4 I, dt^3/2 I; dt^3/2 I, dt^2 I]. Measurement: the
// observation's 3D centre in the tracking frame, covariance R centre_cov R^T
// plus `centre_sigma_m`^2 I (the region's centroid also moves with the
// segmentation, beyond the stereo error). Joseph-form update. A new track
// starts at the measurement with its covariance and zero velocity of sigma
// `init_speed_sigma_m_s` per axis.
//
// Association, per frame after prediction:
//  - gate: squared Mahalanobis distance of the innovation d2 = y^T S^-1 y,
//    S = P_pp + R_meas, at most `gate_chi2` (chi-square, 3 degrees of freedom);
//  - cost of a gated pair (dimensionless):
//      d2 / gate_chi2
//    + ellipse_weight * ellipse error
//    + intensity_weight * |mean_intensity - track's| / intensity_scale,
//    the ellipse error comparing the image ellipse with the track's last
//    associated one: |A - A'| / max(A, A') + |B - B'| / max(B, B') for the
//    range-normalised semi-axes (semi-axis in px times the centre's range, so
//    that an approaching obstacle keeps its value), plus the orientation
//    difference (mod pi, in [0, 1] over [0, pi/2]) weighted by the
//    eccentricity 1 - B/A (a circle's angle means nothing);
//  - greedy global-nearest-neighbour: gated pairs in increasing cost (ties: lower
//    track id, then lower observation index) are taken while both are free.
//    Deterministic, and for the few obstacles per frame of a segmentation as
//    good as an optimal assignment except in contrived ties.
// Life cycle:
//  - an unassigned observation whose centre lies in the tracking volume starts
//    a track (ids 1, 2, ... never reused); outside it is ignored;
//  - a track whose position (current camera frame) leaves the volume is
//    dropped; so is one missed in more than `max_missed_frames` consecutive frames;
//  - tracking volume (camera frame): range |c| in [min_range_m, max_range_m],
//    |atan2(x, z)| <= max_azimuth_deg, |atan2(y, z)| <= max_elevation_deg, z > 0;
//  - confidence = associated frames among the track's last `confidence_window`
//    frames (its age counting, frames before its birth as misses) divided by
//    `confidence_window`: a new track has 1/window and must earn the rest;
//    is_hypothesis = confidence >= `hypothesis_confidence` (which must exceed
//    1/window, so that one observation alone is never an obstacle hypothesis).
// Collision: each track's ellipsoid (its filtered position, the last
// associated observation's axes and semi-axes) against the corridor; a
// collision obstacle is an obstacle hypothesis that intersects it; the nearest
// is the one with the smallest distance along the path (ties: lower id).
#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "core/option_binding.hpp"
#include "core/rigid.hpp"
#include "detect/collision_corridor.hpp"
#include "detect/obstacle_observation.hpp"

namespace noctua::detect {

inline const char* const kTrackPrefix = "track.";

struct TrackerOptions {
  double accel_sigma_m_s2 = 2.0;      // process noise: white acceleration per axis
  double centre_sigma_m = 0.05;       // added to each observation's centre covariance, per axis
  double init_speed_sigma_m_s = 10;   // velocity uncertainty of a new track, per axis
  double gate_chi2 = 16.27;           // Mahalanobis gate (chi-square 3 dof; 16.27 = 99.9%)
  double ellipse_weight = 1.0;        // cost weight of the ellipse-parameter error
  double intensity_weight = 1.0;      // cost weight of the mean-intensity difference
  double intensity_scale = 32;        // intensity difference of cost 1, input units
  int max_missed_frames = 3;          // dropped after more consecutive misses than this
  int confidence_window = 5;          // frames over which the hit rate is taken
  double hypothesis_confidence = 0.6; // hit rate at which a track is an obstacle hypothesis
  double min_range_m = 0.3;           // tracking volume (camera frame)
  double max_range_m = 60;
  double max_azimuth_deg = 45;        // half-angle, |atan2(x, z)|
  double max_elevation_deg = 40;      // half-angle, |atan2(y, z)|

  template <class V>
  void visit(V& v) {
    v("accel_sigma_m_s2", accel_sigma_m_s2, Meta("Process noise: white acceleration per axis").in("m/s^2").range(0, 1000));
    v("centre_sigma_m", centre_sigma_m,
      Meta("Segmentation jitter of the centre, added to the stereo covariance per axis").in("m").range(0, 100));
    v("init_speed_sigma_m_s", init_speed_sigma_m_s, Meta("Velocity uncertainty of a new track per axis").in("m/s").range(0.001, 1000));
    v("gate_chi2", gate_chi2, Meta("Association gate on the squared Mahalanobis distance (chi-square, 3 dof)").range(0.01, 1e6));
    v("ellipse_weight", ellipse_weight, Meta("Association cost weight of the ellipse-parameter error").range(0, 1e6));
    v("intensity_weight", intensity_weight, Meta("Association cost weight of the mean-intensity difference").range(0, 1e6));
    v("intensity_scale", intensity_scale, Meta("Mean-intensity difference of association cost 1").range(1e-6, 1e9));
    v("max_missed_frames", max_missed_frames, Meta("A track missed in more consecutive frames is dropped").range(0, 10000));
    v("confidence_window", confidence_window, Meta("Frames over which a track's hit rate (its confidence) is taken").range(1, 64));
    v("hypothesis_confidence", hypothesis_confidence,
      Meta("Confidence at which a track is an obstacle hypothesis (must exceed 1/confidence_window)").range(0, 1));
    v("min_range_m", min_range_m, Meta("Tracking volume: nearest range from the camera").in("m").range(0, 1e5));
    v("max_range_m", max_range_m, Meta("Tracking volume: farthest range from the camera").in("m").range(0.01, 1e5));
    v("max_azimuth_deg", max_azimuth_deg, Meta("Tracking volume: half-angle across the image (camera x)").in("deg").range(0.1, 89));
    v("max_elevation_deg", max_elevation_deg, Meta("Tracking volume: half-angle up and down (camera y)").in("deg").range(0.1, 89));
  }
  // Every violation "<prefix><key> = <value>: <why>" (ranges above,
  // max_range_m > min_range_m, hypothesis_confidence > 1/confidence_window).
  std::vector<std::string> violations(const std::string& prefix = kTrackPrefix) const;
};

struct Track {
  int id = 0;
  cv::Vec3d position{0, 0, 0}, velocity{0, 0, 0};  // tracking frame
  cv::Matx66d covariance = cv::Matx66d::zeros();    // of [position, velocity]
  ObstacleObservation observation;  // last associated (its own frame's camera coordinates)
  cv::Matx33d axes_frame = cv::Matx33d::eye();  // its ellipsoid axes in the tracking frame
  int age = 0;      // frames since birth, the birth frame being 1
  int hits = 0;     // associated frames
  int misses = 0;   // consecutive frames without an association (0 when associated now)
  double confidence = 0;
  bool is_hypothesis = false;
  bool associated = false;  // got an observation this frame
  double gate_d2 = 0;       // this frame's squared Mahalanobis distance (0 at birth or when missed)
  double range_m = 0;       // |position| in the current camera frame
  bool in_corridor = false; // ellipsoid intersects the corridor
  bool collision = false;   // in_corridor and is_hypothesis
  double path_distance_m = 0;  // along the path to the ellipsoid's near side (see CorridorHit)
  uint64_t history = 0;     // bit k: associated k frames ago
};

struct TrackerFrame {
  bool world_frame = false;  // tracking frame: world (poses given) or camera
  Corridor corridor;
  std::vector<Track> tracks;  // live tracks after this frame, by id
  // Per input observation: the id of the track it updated or started, or -1
  // (unassigned and outside the tracking volume).
  std::vector<int> observation_track;
  std::vector<int> born, dropped_left, dropped_missed;  // ids, this frame
  int nearest_collision_id = -1;             // -1: none
  double nearest_collision_distance_m = 0;   // its path distance (when any)
};

class ObstacleTracker {
 public:
  // Throws a usage Error listing every violation of both option sets.
  ObstacleTracker(const TrackerOptions& track, const CorridorOptions& corridor);

  // One frame at time t_s (seconds, non-decreasing). Without a pose the
  // tracking frame is the camera's; with one, the world's (up = world +z), and
  // the path direction is the camera centre's velocity between the last two
  // frames. Throws a usage Error on a time that goes back or a pose given on
  // some frames only, a runtime Error on an observation with non-finite values
  // or a covariance that is not positive definite (with centre_sigma_m).
  TrackerFrame update(const std::vector<ObstacleObservation>& observations, double t_s,
                      const std::optional<Rigid>& world_from_camera = std::nullopt);

  const TrackerOptions& options() const { return opt_; }

 private:
  struct Measurement {
    cv::Vec3d z;         // centre in the tracking frame
    cv::Matx33d R;       // its covariance
    cv::Matx33d axes;    // ellipsoid axes in the tracking frame
    double range = 0;    // |centre| (camera)
    bool in_volume = false;
  };
  void predict(Track& t, double dt) const;
  void correct(Track& t, const Measurement& m) const;
  bool in_volume(const cv::Vec3d& p_camera) const;
  double cost(const Track& t, const ObstacleObservation& o, double range, double d2) const;

  TrackerOptions opt_;
  CorridorOptions corridor_;
  std::vector<Track> tracks_;
  int next_id_ = 1;
  int frames_ = 0;
  bool world_ = false;
  double last_t_ = 0;
  cv::Vec3d last_camera_position_{0, 0, 0};  // tracking frame, for the path velocity
  cv::Vec3d last_velocity_{0, 0, 0};         // kept over frames with the same time
  // Per-frame buffers, kept so that their storage is reused.
  using Pair = std::tuple<double, int, size_t, double>;  // cost, track index, observation, d2
  std::vector<Measurement> meas_;
  std::vector<Pair> pairs_;
  std::vector<Track> kept_;
};

}  // namespace noctua::detect
