#include "calib/stereo_rays.hpp"

#include <opencv2/calib3d.hpp>

namespace noctua::calib {

PairGeometry PairGeometry::raw(const Calibration& c) {
  PairGeometry g;
  g.cameras = c;
  return g;
}

PairGeometry PairGeometry::rectified_with(const Calibration& c, const Rectification& r) {
  PairGeometry g;
  g.rectified = true;
  g.cameras = c;
  g.rect = r;
  return g;
}

namespace {

std::vector<cv::Vec3d> raw_rays(const std::vector<cv::Point2f>& px, const CameraIntrinsics& cam) {
  std::vector<cv::Point2d> in(px.begin(), px.end()), n;
  if (in.empty()) return {};
  // OpenCV's default 5 undistortion iterations leave ~0.1 px of error at the rim of
  // a strongly distorted lens; the rotation fit wants a few hundredths.
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12);
  if (cam.model == DistortionModel::kFisheye)
    cv::fisheye::undistortPoints(in, n, cam.K(), cam.D(), cv::noArray(), cv::noArray(), crit);
  else
    cv::undistortPoints(in, n, cam.K(), cam.D(), cv::noArray(), cv::noArray(), crit);
  std::vector<cv::Vec3d> out;
  for (const auto& p : n) out.emplace_back(p.x, p.y, 1.0);
  return out;
}

cv::Vec3d rect_ray(const cv::Point2f& p, const cv::Matx33d& R, const cv::Matx34d& P) {
  const double fx = P(0, 0), fy = P(1, 1), cx = P(0, 2), cy = P(1, 2);
  cv::Vec3d v = R.t() * cv::Vec3d((p.x - cx) / fx, (p.y - cy) / fy, 1.0);
  return v / v[2];
}

}  // namespace

std::vector<RayMatch> rays_of_matches(const std::vector<FeatureMatch>& matches, const PairGeometry& g) {
  std::vector<RayMatch> out(matches.size());
  if (g.rectified) {
    for (size_t i = 0; i < matches.size(); ++i)
      out[i] = {rect_ray(matches[i].left, g.rect.R1, g.rect.P1), rect_ray(matches[i].right, g.rect.R2, g.rect.P2)};
    return out;
  }
  std::vector<cv::Point2f> l, r;
  for (const auto& m : matches) l.push_back(m.left), r.push_back(m.right);
  auto rl = raw_rays(l, g.cameras.left), rr = raw_rays(r, *g.cameras.right);
  for (size_t i = 0; i < matches.size(); ++i) out[i] = {rl[i], rr[i]};
  return out;
}

cv::Point2d rectified_pixel(const cv::Vec3d& ray, const Rectification& r, bool right) {
  const cv::Matx34d& P = right ? r.P2 : r.P1;
  const cv::Vec3d v = (right ? r.R2 : r.R1) * ray;
  // P(0,3) only carries the baseline term of the right camera; a pixel of a ray
  // (a point at infinity) is the 3x3 part.
  return {P(0, 0) * v[0] / v[2] + P(0, 2), P(1, 1) * v[1] / v[2] + P(1, 2)};
}

std::vector<FeatureMatch> rectified_matches(const std::vector<RayMatch>& rays, const Rectification& r) {
  std::vector<FeatureMatch> out(rays.size());
  for (size_t i = 0; i < rays.size(); ++i) {
    cv::Point2d l = rectified_pixel(rays[i].left, r, false), rr = rectified_pixel(rays[i].right, r, true);
    out[i] = {cv::Point2f(l), cv::Point2f(rr)};
  }
  return out;
}

}  // namespace noctua::calib
