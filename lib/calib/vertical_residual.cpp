#include "calib/vertical_residual.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>

#include "calib/detect.hpp"
#include "calib/thermal_frontend.hpp"

namespace noctua::calib {

cv::Mat prepare_for_features(const cv::Mat& gray, const ResidualOptions& o) {
  if (o.bandpass_box > 0) return bandpass_normalise(gray, o.bandpass_box | 1, 40, false);
  return to_8bit(gray, 0.5, 99.5);
}

Features detect_features(const cv::Mat& image8, const ResidualOptions& o) {
  cv::Ptr<cv::Feature2D> f;
  if (o.features == "akaze")
    f = cv::AKAZE::create();
  else
    f = cv::ORB::create(o.max_features);
  Features out;
  f->detectAndCompute(image8, cv::noArray(), out.keypoints, out.descriptors);
  return out;
}

std::vector<FeatureMatch> match_features(const cv::Mat& left8, const cv::Mat& right8, const ResidualOptions& o) {
  return match_features(detect_features(left8, o), detect_features(right8, o), o);
}

std::vector<FeatureMatch> match_features(const Features& l, const Features& r, const ResidualOptions& o) {
  const auto &kl = l.keypoints, &kr = r.keypoints;
  const cv::Mat &dl = l.descriptors, &dr = r.descriptors;
  std::vector<FeatureMatch> out;
  if (dl.empty() || dr.empty() || kr.size() < 2 || kl.size() < 2) return out;
  cv::BFMatcher m(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> lr, rl;
  m.knnMatch(dl, dr, lr, 2);
  m.knnMatch(dr, dl, rl, 2);
  for (const auto& c : lr) {
    if (c.size() < 2 || c[0].distance > o.ratio * c[1].distance) continue;
    const auto& back = rl[c[0].trainIdx];
    if (back.empty() || back[0].trainIdx != c[0].queryIdx) continue;  // mutual best only
    out.push_back({kl[c[0].queryIdx].pt, kr[c[0].trainIdx].pt});
  }
  return out;
}

VerticalResidual residual_of_matches(const std::vector<FeatureMatch>& matches, int width, const ResidualOptions& o,
                                     std::vector<size_t>* kept) {
  VerticalResidual r;
  std::vector<double> dy;
  double sum = 0;
  const double max_d = o.max_disparity_px > 0 ? o.max_disparity_px : width;
  if (kept) kept->clear();
  for (size_t i = 0; i < matches.size(); ++i) {
    const cv::Point2f pl = matches[i].left, pr = matches[i].right;
    const double d = pl.y - pr.y, disparity = pl.x - pr.x;
    if (!(std::abs(d) <= o.gate_px) || !(disparity >= 0) || disparity > max_d) {
      ++r.outliers;
      continue;
    }
    dy.push_back(std::abs(d));
    sum += d;
    if (kept) kept->push_back(i);
  }
  r.matches = static_cast<int>(dy.size());
  if (dy.empty()) return r;
  std::sort(dy.begin(), dy.end());
  auto q = [&](double p) { return dy[std::min(dy.size() - 1, static_cast<size_t>(p * (dy.size() - 1) + 0.5))]; };
  r.median_px = q(0.5);
  r.p95_px = q(0.95);
  r.mean_dy_px = sum / dy.size();
  return r;
}

VerticalResidual vertical_residual(const cv::Mat& left8, const cv::Mat& right8, const ResidualOptions& o) {
  return residual_of_matches(match_features(left8, right8, o), left8.cols, o);
}

}  // namespace noctua::calib
