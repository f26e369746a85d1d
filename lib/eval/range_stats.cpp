#include "eval/range_stats.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "rig/depth_accuracy.hpp"

namespace noctua::eval {
namespace {

void check_bins(const RangeBins& b) {
  std::vector<std::string> v;
  if (!(std::isfinite(b.min_m) && std::isfinite(b.max_m) && b.min_m < b.max_m))
    v.push_back(
        violation("RangeBins::max_m", b.max_m, "must be finite and > RangeBins::min_m = " + std::to_string(b.min_m)));
  if (b.bins <= 0) v.push_back(violation("RangeBins::bins", b.bins, "must be > 0"));
  throw_violations("eval", v);
}

void check_camera(const RangeCamera& c) {
  std::vector<std::string> v;
  if (!(std::isfinite(c.focal_px) && c.focal_px > 0))
    v.push_back(violation("RangeCamera::focal_px", c.focal_px, "must be > 0"));
  if (!(std::isfinite(c.baseline_m) && c.baseline_m > 0))
    v.push_back(violation("RangeCamera::baseline_m", c.baseline_m, "must be > 0"));
  if (!std::isfinite(c.doffs)) v.push_back(violation("RangeCamera::doffs", c.doffs, "must be finite"));
  throw_violations("eval", v);
}

void check_disparity(const cv::Mat& d, const char* what) {
  if (d.empty() || d.type() != CV_32FC1) throw_usage("eval", "", what, "", "must be a non-empty CV_32FC1 image");
}

// Depth of disparity d, or NaN when d is invalid or has no depth.
double depth(float d, const RangeCamera& c) {
  const double s = double(d) + c.doffs;
  return std::isfinite(s) && s > 0 ? c.focal_px * c.baseline_m / s : std::nan("");
}

}  // namespace

int RangeBins::index(double z) const {
  if (!(z >= min_m && z < max_m)) return -1;
  const int i = static_cast<int>((z - min_m) / (max_m - min_m) * bins);
  return i < bins ? i : bins - 1;  // rounding just below max_m
}

std::vector<double> RangeHistogram::per_frame() const {
  std::vector<double> out(counts.size(), 0.0);
  if (frames > 0)
    for (size_t i = 0; i < counts.size(); ++i) out[i] = double(counts[i]) / frames;
  return out;
}

RangeHistogram make_range_histogram(const RangeBins& bins) {
  check_bins(bins);
  RangeHistogram h;
  h.bins = bins;
  h.counts.assign(bins.bins, 0);
  return h;
}

void add_frame(RangeHistogram& h, const cv::Mat& disparity, const RangeCamera& camera) {
  check_disparity(disparity, "disparity");
  check_camera(camera);
  for (int r = 0; r < disparity.rows; ++r) {
    const float* row = disparity.ptr<float>(r);
    for (int c = 0; c < disparity.cols; ++c) {
      const double z = depth(row[c], camera);
      if (std::isnan(z)) continue;
      const int i = h.bins.index(z);
      if (i < 0) ++h.outside;
      else ++h.counts[i];
    }
  }
  ++h.frames;
}

double RangeAccuracy::disparity_rms_px() const {
  return n_total ? std::sqrt(sum_sq_disp_err / double(n_total)) : std::nan("");
}

double RangeAccuracy::empirical_dz(int i) const {
  return n[i] ? std::sqrt(sum_sq_depth_err[i] / double(n[i])) : std::nan("");
}

double RangeAccuracy::theoretical_dz(int i) const {
  if (!n_total) return std::nan("");
  return rig::depth_error_m(bins.centre(i), focal_px, baseline_m, disparity_rms_px());
}

RangeAccuracy make_range_accuracy(const RangeBins& bins) {
  check_bins(bins);
  RangeAccuracy a;
  a.bins = bins;
  a.n.assign(bins.bins, 0);
  a.sum_sq_depth_err.assign(bins.bins, 0.0);
  return a;
}

void add_frame(RangeAccuracy& a, const cv::Mat& estimate, const cv::Mat& gt, const RangeCamera& camera) {
  check_disparity(estimate, "estimate");
  check_disparity(gt, "gt");
  check_camera(camera);
  if (estimate.size() != gt.size())
    throw_usage("eval", "", "estimate", std::to_string(estimate.cols) + "x" + std::to_string(estimate.rows),
                "differs from the ground truth's size " + std::to_string(gt.cols) + "x" + std::to_string(gt.rows));
  if (a.n_total == 0) a.focal_px = camera.focal_px, a.baseline_m = camera.baseline_m;
  for (int r = 0; r < gt.rows; ++r) {
    const float* e = estimate.ptr<float>(r);
    const float* g = gt.ptr<float>(r);
    for (int c = 0; c < gt.cols; ++c) {
      const double ze = depth(e[c], camera), zg = depth(g[c], camera);
      if (std::isnan(ze) || std::isnan(zg)) continue;
      const double dd = double(e[c]) - double(g[c]);
      a.sum_sq_disp_err += dd * dd;
      ++a.n_total;
      const int i = a.bins.index(zg);
      if (i < 0) continue;
      a.sum_sq_depth_err[i] += (ze - zg) * (ze - zg);
      ++a.n[i];
    }
  }
}

}  // namespace noctua::eval
