#include "calib/decalibration.hpp"

#include <algorithm>

namespace noctua::calib {

std::string state_name(RigState s) {
  switch (s) {
    case RigState::kOk: return "ok";
    case RigState::kDecalibrated: return "decalibrated";
    case RigState::kRecalibrated: return "recalibrated";
  }
  return "?";
}

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

DecalibrationMonitor::DecalibrationMonitor(const PairGeometry& input, const DecalibrationOptions& options,
                                           const ResidualOptions& residual, const RotationFitOptions& fit)
    : input_(input), options_(options), residual_(residual), fit_(fit), current_(input.cameras) {}

VerticalResidual DecalibrationMonitor::residual_of(const std::vector<RayMatch>& rays, const Calibration& c,
                                                   std::vector<size_t>* kept) const {
  return residual_of_matches(rectified_matches(rays, c.rect), c.rect.size.width, residual_, kept);
}

const FrameReport& DecalibrationMonitor::process(const cv::Mat& left8, const cv::Mat& right8) {
  return process_matches(match_features(left8, right8, residual_));
}

const FrameReport& DecalibrationMonitor::process_matches(const std::vector<FeatureMatch>& matches) {
  FrameReport f;
  f.index = frames_.size();
  std::vector<RayMatch> rays = rays_of_matches(matches, input_);
  f.residual = residual_of(rays, current_);
  f.has_residual = f.residual.matches >= options_.min_matches;
  f.calibration = static_cast<int>(events_.size());
  if (f.has_residual) {
    rays_[f.index] = std::move(rays);
    window_.push_back(f.index);
  }
  // Only frames a later pool can reach are kept: the window and the pool after it.
  const size_t keep = static_cast<size_t>(options_.window + options_.pool_frames);
  while (!rays_.empty() && rays_.begin()->first + keep < f.index) rays_.erase(rays_.begin());
  if (window_.size() > static_cast<size_t>(options_.window)) window_.erase(window_.begin());

  std::vector<double> recent;
  for (size_t i : window_) recent.push_back(i == f.index ? f.residual.median_px : frames_[i].residual.median_px);
  if (recent.size() >= static_cast<size_t>(options_.window + 1) / 2) f.window_median_px = median(recent);

  if (!decalibrated_ && f.window_median_px > options_.threshold_px) {
    decalibrated_ = true;
    pending_ = RecalibrationEvent{};
    pending_.detected_frame = f.index;
    pending_.window_median_px = f.window_median_px;
    pending_.onset_frame = f.index;
    for (size_t i : window_) {
      const double r = i == f.index ? f.residual.median_px : frames_[i].residual.median_px;
      if (r > options_.threshold_px) {
        pending_.onset_frame = i;
        break;
      }
    }
    f.note = "detected";
  }
  f.state = decalibrated_ ? RigState::kDecalibrated : events_.empty() ? RigState::kOk : RigState::kRecalibrated;
  frames_.push_back(f);
  if (decalibrated_ && f.has_residual) try_recalibrate(frames_.back());
  return frames_.back();
}

void DecalibrationMonitor::try_recalibrate(FrameReport& f) {
  std::vector<size_t> pool;
  for (const auto& [i, rays] : rays_)
    if (i >= pending_.onset_frame) pool.push_back(i);
  if (pool.size() < static_cast<size_t>(options_.pool_frames)) return;
  pool.erase(pool.begin(), pool.end() - options_.pool_frames);
  std::vector<RayMatch> pooled;
  for (size_t i : pool) {
    std::vector<size_t> kept;
    residual_of(rays_[i], current_, &kept);
    for (size_t k : kept) pooled.push_back(rays_[i][k]);
  }
  RotationFit fit = fit_right_rotation(pooled, current_, fit_);
  if (!fit.ok) {
    f.note = (f.note.empty() ? "" : f.note + "; ") + "re-fit failed: " + fit.failure;
    return;
  }
  Calibration next = rotate_right_camera(current_, fit.dR);
  const double before = residual_of(pooled, current_).median_px, after = residual_of(pooled, next).median_px;
  if (!(after < options_.threshold_px)) {
    f.note = (f.note.empty() ? "" : f.note + "; ") + "re-fit rejected: pooled median |dy| " + std::to_string(after) +
             " px after it";
    return;
  }
  pending_.recalibrated_frame = f.index;
  pending_.residual_before_px = before;
  pending_.residual_after_px = after;
  pending_.fit = fit;
  pending_.pooled_frames = pool;
  pending_.total_rotation_deg = rotation_angle_deg(next.R * input_.cameras.R.t());
  events_.push_back(pending_);
  current_ = std::move(next);
  decalibrated_ = false;
  window_.clear();
  f.state = RigState::kRecalibrated;
  f.note = (f.note.empty() ? "" : f.note + "; ") + "recalibrated";
  if (!fit.yaw_refit)
    f.note += " (yaw held: its 1-sigma " + std::to_string(fit.free_std_deg[1]) + " deg > online.fit.yaw_sigma_max_deg)";
}

using nlohmann::json;

json frame_report_json(const FrameReport& f) {
  nlohmann::json j{{"index", f.index}, {"state", state_name(f.state)}, {"calibration", f.calibration},
                   {"matches", f.residual.matches}, {"outliers", f.residual.outliers},
                   {"window_median_px", f.window_median_px}};
  if (f.has_residual)
    j.update({{"median_px", f.residual.median_px}, {"p95_px", f.residual.p95_px}, {"mean_dy_px", f.residual.mean_dy_px}});
  else
    j.update({{"median_px", nullptr}, {"p95_px", nullptr}, {"mean_dy_px", nullptr}});
  if (!f.note.empty()) j["note"] = f.note;
  return j;
}

json event_json(const RecalibrationEvent& e) {
  const auto& r = e.fit;
  return {{"detected_frame", e.detected_frame},
          {"onset_frame", e.onset_frame},
          {"recalibrated_frame", e.recalibrated_frame},
          {"window_median_px", e.window_median_px},
          {"residual_before_px", e.residual_before_px},
          {"residual_after_px", e.residual_after_px},
          {"rotation_change_deg", r.angle_deg},
          {"rotation_vector_deg", {r.rvec_deg[0], r.rvec_deg[1], r.rvec_deg[2]}},
          {"rotation_std_deg", {r.std_deg[0], r.yaw_refit ? json(r.std_deg[1]) : json(nullptr), r.std_deg[2]}},
          {"rotation_axes", "right camera x (pitch), y (yaw), z (roll)"},
          {"refit_axes", r.yaw_refit ? json::array({"x", "y", "z"}) : json::array({"x", "z"})},
          {"free_fit_std_deg", {r.free_std_deg[0], r.free_std_deg[1], r.free_std_deg[2]}},
          {"total_rotation_deg", e.total_rotation_deg},
          {"pooled_frames", e.pooled_frames},
          {"matches", r.matches},
          {"inliers", r.inliers},
          {"inlier_rms_px", r.rms_after_px}};
}

}  // namespace noctua::calib
