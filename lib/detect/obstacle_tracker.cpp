#include "detect/obstacle_tracker.hpp"

#include <algorithm>
#include <bitset>
#include <cmath>
#include <sstream>
#include <tuple>

#include "core/error.hpp"

namespace noctua::detect {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string number(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// Lower-triangular Cholesky factor of a symmetric 3x3 matrix; false when it is
// not positive definite.
bool cholesky(const cv::Matx33d& A, cv::Matx33d& L) {
  L = cv::Matx33d::zeros();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j <= i; ++j) {
      double s = A(i, j);
      for (int k = 0; k < j; ++k) s -= L(i, k) * L(j, k);
      if (i == j) {
        if (!(s > 0)) return false;
        L(i, i) = std::sqrt(s);
      } else {
        L(i, j) = s / L(j, j);
      }
    }
  }
  return true;
}

// A^-1 from its Cholesky factor.
cv::Matx33d inverse_from_cholesky(const cv::Matx33d& L) {
  cv::Matx33d Li = cv::Matx33d::zeros();  // L^-1, lower triangular
  for (int i = 0; i < 3; ++i) {
    Li(i, i) = 1 / L(i, i);
    for (int j = 0; j < i; ++j) {
      double s = 0;
      for (int k = j; k < i; ++k) s += L(i, k) * Li(k, j);
      Li(i, j) = -s / L(i, i);
    }
  }
  return Li.t() * Li;
}

bool finite(const cv::Vec3d& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
bool finite(const cv::Matx33d& m) {
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(m.val[i])) return false;
  return true;
}

double relative_difference(double a, double b) {
  const double m = std::max(a, b);
  return m > 0 ? std::abs(a - b) / m : 0;
}

double eccentricity(double a, double b) { return a > 0 ? 1 - std::min(b, a) / a : 0; }

// The checks of update()'s contract on one observation, in the order a reader
// of the segmentation would want them; "" when it is usable.
std::string observation_problem(const ObstacleObservation& o) {
  if (!finite(o.centre_m)) return "centre_m is not finite";
  if (!finite(o.centre_cov)) return "centre_cov is not finite";
  const double scale = std::max({1e-300, std::abs(o.centre_cov(0, 0)), std::abs(o.centre_cov(1, 1)), std::abs(o.centre_cov(2, 2))});
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < i; ++j)
      if (std::abs(o.centre_cov(i, j) - o.centre_cov(j, i)) > 1e-9 * scale) return "centre_cov is not symmetric";
  if (!finite(o.semi_axes_m) || o.semi_axes_m[0] < 0 || o.semi_axes_m[1] < 0 || o.semi_axes_m[2] < 0)
    return "semi_axes_m must be finite and >= 0";
  if (!finite(o.axes)) return "axes are not finite";
  const cv::Matx33d g = o.axes.t() * o.axes - cv::Matx33d::eye();
  for (int i = 0; i < 9; ++i)
    if (std::abs(g.val[i]) > 1e-3) return "axes are not orthonormal";
  if (!(std::isfinite(o.semi_major_px) && std::isfinite(o.semi_minor_px) && o.semi_major_px >= 0 && o.semi_minor_px >= 0))
    return "image semi-axes must be finite and >= 0";
  if (!std::isfinite(o.angle_rad)) return "angle_rad is not finite";
  if (!std::isfinite(o.mean_intensity)) return "mean_intensity is not finite";
  return "";
}

}  // namespace

std::vector<std::string> TrackerOptions::violations(const std::string& p) const {
  std::vector<std::string> v = range_violations(*this, p);
  if (max_range_m >= 0.01 && max_range_m <= 1e5 && min_range_m >= 0 && !(max_range_m > min_range_m))
    v.push_back(p + "max_range_m = " + number(max_range_m) + ": must be greater than " + p + "min_range_m (" +
                number(min_range_m) + ")");
  // Only checked when both are in range (else the range message already names the bad one).
  if (confidence_window >= 1 && confidence_window <= 64 && hypothesis_confidence >= 0 && hypothesis_confidence <= 1 &&
      !(hypothesis_confidence > 1.0 / confidence_window))
    v.push_back(p + "hypothesis_confidence = " + number(hypothesis_confidence) + ": must be greater than 1/" + p +
                "confidence_window (" + number(1.0 / confidence_window) + "), else one observation is a hypothesis");
  return v;
}

ObstacleTracker::ObstacleTracker(const TrackerOptions& track, const CorridorOptions& corridor)
    : opt_(track), corridor_(corridor) {
  std::vector<std::string> v = opt_.violations();
  const std::vector<std::string> c = corridor_.violations();
  v.insert(v.end(), c.begin(), c.end());
  throw_violations("track", v);
}

bool ObstacleTracker::in_volume(const cv::Vec3d& p) const {
  const double r = cv::norm(p);
  if (!(p[2] > 0) || r < opt_.min_range_m || r > opt_.max_range_m) return false;
  const double deg = 180 / kPi;
  return std::abs(std::atan2(p[0], p[2])) * deg <= opt_.max_azimuth_deg &&
         std::abs(std::atan2(p[1], p[2])) * deg <= opt_.max_elevation_deg;
}

void ObstacleTracker::predict(Track& t, double dt) const {
  if (dt == 0) return;
  cv::Matx66d F = cv::Matx66d::eye();
  for (int i = 0; i < 3; ++i) F(i, i + 3) = dt;
  const double q = opt_.accel_sigma_m_s2 * opt_.accel_sigma_m_s2;
  cv::Matx66d Q = cv::Matx66d::zeros();
  for (int i = 0; i < 3; ++i) {
    Q(i, i) = q * dt * dt * dt * dt / 4;
    Q(i, i + 3) = Q(i + 3, i) = q * dt * dt * dt / 2;
    Q(i + 3, i + 3) = q * dt * dt;
  }
  t.position += dt * t.velocity;
  t.covariance = F * t.covariance * F.t() + Q;
}

void ObstacleTracker::correct(Track& t, const Measurement& m) const {
  const cv::Matx66d& P = t.covariance;
  const cv::Matx33d S = P.get_minor<3, 3>(0, 0) + m.R;
  cv::Matx33d L;
  // S = P_pp + R with R positive definite (checked in update()) is too.
  cholesky(S, L);
  const cv::Matx<double, 6, 3> K = P.get_minor<6, 3>(0, 0) * inverse_from_cholesky(L);
  const cv::Vec3d y = m.z - t.position;
  const cv::Vec<double, 6> dx = K * y;
  for (int i = 0; i < 3; ++i) t.position[i] += dx[i], t.velocity[i] += dx[i + 3];
  cv::Matx66d IKH = cv::Matx66d::eye();
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 3; ++j) IKH(i, j) -= K(i, j);
  // Joseph form: stays symmetric positive definite under rounding.
  cv::Matx66d Pn = IKH * P * IKH.t() + K * m.R * K.t();
  t.covariance = 0.5 * (Pn + Pn.t());
}

double ObstacleTracker::cost(const Track& t, const ObstacleObservation& o, double range, double d2) const {
  const ObstacleObservation& p = t.observation;
  const double rp = cv::norm(p.centre_m);
  const double A = o.semi_major_px * range, B = o.semi_minor_px * range;
  const double Ap = p.semi_major_px * rp, Bp = p.semi_minor_px * rp;
  double dang = std::fmod(std::abs(o.angle_rad - p.angle_rad), kPi);
  dang = std::min(dang, kPi - dang) / (kPi / 2);
  const double ellipse = relative_difference(A, Ap) + relative_difference(B, Bp) +
                         0.5 * (eccentricity(A, B) + eccentricity(Ap, Bp)) * dang;
  const double intensity = std::abs(o.mean_intensity - p.mean_intensity) / opt_.intensity_scale;
  return d2 / opt_.gate_chi2 + opt_.ellipse_weight * ellipse + opt_.intensity_weight * intensity;
}

TrackerFrame ObstacleTracker::update(const std::vector<ObstacleObservation>& obs, double t_s,
                                     const std::optional<Rigid>& world_from_camera) {
  if (!std::isfinite(t_s)) throw_usage("track", "", "t", number(t_s), "frame time must be finite");
  if (frames_ > 0 && t_s < last_t_)
    throw_usage("track", "", "t", number(t_s), "frame times must not decrease (last " + number(last_t_) + ")");
  if (frames_ == 0) world_ = world_from_camera.has_value();
  if (world_from_camera.has_value() != world_)
    throw_usage("track", "", "pose", world_from_camera ? "given" : "missing",
                "poses must be given on every frame or on none (the first frame decides)");
  const Rigid fc = world_from_camera.value_or(Rigid{});
  if (!finite(fc.R) || !finite(fc.t)) throw_usage("track", "", "pose", "non-finite", "world_from_camera must be finite");
  const Rigid cf = fc.inverse();
  const double dt = frames_ > 0 ? t_s - last_t_ : 0;

  // Observations into the tracking frame.
  meas_.resize(obs.size());
  const cv::Matx33d floor = opt_.centre_sigma_m * opt_.centre_sigma_m * cv::Matx33d::eye();
  for (size_t j = 0; j < obs.size(); ++j) {
    const ObstacleObservation& o = obs[j];
    std::string problem = observation_problem(o);
    Measurement& m = meas_[j];
    m.z = fc * o.centre_m;
    m.R = fc.R * o.centre_cov * fc.R.t() + floor;
    m.R = 0.5 * (m.R + m.R.t());
    m.axes = fc.R * o.axes;
    m.range = cv::norm(o.centre_m);
    m.in_volume = in_volume(o.centre_m);
    cv::Matx33d L;
    if (problem.empty() && !cholesky(m.R, L))
      problem = "centre_cov plus centre_sigma_m^2 I is not positive definite";
    if (!problem.empty()) throw_runtime("track", "", "observation " + std::to_string(j) + ": " + problem);
  }

  for (Track& t : tracks_) predict(t, dt);

  // Gated pairs and their costs; greedy in (cost, track id, observation index).
  std::vector<Pair>& pairs = pairs_;
  pairs.clear();
  for (size_t i = 0; i < tracks_.size(); ++i) {
    const Track& t = tracks_[i];
    for (size_t j = 0; j < obs.size(); ++j) {
      cv::Matx33d L;
      cholesky(t.covariance.get_minor<3, 3>(0, 0) + meas_[j].R, L);
      const cv::Vec3d y = meas_[j].z - t.position;
      const double d2 = y.dot(inverse_from_cholesky(L) * y);
      if (d2 <= opt_.gate_chi2) pairs.emplace_back(cost(t, obs[j], meas_[j].range, d2), int(i), j, d2);
    }
  }
  // Track indices are in id order, so index order is id order.
  std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) {
    return std::tie(std::get<0>(a), std::get<1>(a), std::get<2>(a)) < std::tie(std::get<0>(b), std::get<1>(b), std::get<2>(b));
  });
  TrackerFrame out;
  out.world_frame = world_;
  out.observation_track.assign(obs.size(), -1);
  std::vector<int> obs_of_track(tracks_.size(), -1);
  std::vector<double> d2_of_track(tracks_.size(), 0);
  for (const auto& [c, i, j, d2] : pairs) {
    if (obs_of_track[size_t(i)] >= 0 || out.observation_track[j] >= 0) continue;
    obs_of_track[size_t(i)] = int(j);
    d2_of_track[size_t(i)] = d2;
    out.observation_track[j] = tracks_[size_t(i)].id;
  }

  const uint64_t window = opt_.confidence_window == 64 ? ~uint64_t(0) : (uint64_t(1) << opt_.confidence_window) - 1;
  std::vector<Track>& kept = kept_;
  kept.clear();
  for (size_t i = 0; i < tracks_.size(); ++i) {
    Track& t = tracks_[i];
    const int j = obs_of_track[i];
    t.associated = j >= 0;
    t.history <<= 1;
    ++t.age;
    if (t.associated) {
      correct(t, meas_[size_t(j)]);
      t.observation = obs[size_t(j)];
      t.axes_frame = meas_[size_t(j)].axes;
      t.history |= 1;
      ++t.hits;
      t.misses = 0;
      t.gate_d2 = d2_of_track[i];
    } else {
      ++t.misses;
      t.gate_d2 = 0;
    }
    if (!in_volume(cf * t.position)) {
      out.dropped_left.push_back(t.id);
    } else if (t.misses > opt_.max_missed_frames) {
      out.dropped_missed.push_back(t.id);
    } else {
      kept.push_back(t);
    }
  }
  for (size_t j = 0; j < obs.size(); ++j) {
    if (out.observation_track[j] >= 0 || !meas_[j].in_volume) continue;
    Track t;
    t.id = next_id_++;
    t.position = meas_[j].z;
    t.covariance = cv::Matx66d::zeros();
    const double sv = opt_.init_speed_sigma_m_s * opt_.init_speed_sigma_m_s;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) t.covariance(r, c) = meas_[j].R(r, c);
      t.covariance(r + 3, r + 3) = sv;
    }
    t.observation = obs[j];
    t.axes_frame = meas_[j].axes;
    t.age = t.hits = 1;
    t.associated = true;
    t.history = 1;
    out.observation_track[j] = t.id;
    out.born.push_back(t.id);
    kept.push_back(t);
  }
  tracks_.swap(kept);

  // The path: the camera centre's velocity between frames (tracking frame).
  cv::Vec3d velocity(0, 0, 0);
  if (world_ && frames_ > 0 && dt > 0) velocity = (fc.t - last_camera_position_) / dt;
  else if (world_ && frames_ > 0) velocity = last_velocity_;
  const cv::Vec3d up = world_ ? cv::Vec3d(0, 0, 1) : cv::Vec3d(0, -1, 0);
  out.corridor = make_corridor(corridor_, fc, velocity, up);

  for (Track& t : tracks_) {
    t.confidence = double(std::bitset<64>(t.history & window).count()) / opt_.confidence_window;
    t.is_hypothesis = t.confidence >= opt_.hypothesis_confidence;
    t.range_m = cv::norm(cf * t.position);
    const CorridorHit hit = corridor_hit(out.corridor, t.position, t.axes_frame, t.observation.semi_axes_m);
    t.in_corridor = hit.intersects;
    t.path_distance_m = hit.distance_m;
    t.collision = t.in_corridor && t.is_hypothesis;
    // Strict "<": the lower id (earlier in the list) wins ties.
    if (t.collision && (out.nearest_collision_id < 0 || t.path_distance_m < out.nearest_collision_distance_m)) {
      out.nearest_collision_id = t.id;
      out.nearest_collision_distance_m = t.path_distance_m;
    }
  }
  out.tracks = tracks_;

  ++frames_;
  last_t_ = t_s;
  last_camera_position_ = fc.t;
  last_velocity_ = velocity;
  return out;
}

}  // namespace noctua::detect
