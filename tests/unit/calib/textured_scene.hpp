#pragma once
// A textured 3D scene with exact geometry for the decalibration tests (unit and
// CLI): blurred-noise rectangles at 6-20 m in front of a wall at 40 m, painted far
// to near (each rectangle is a plane, so its image is the homography
// K [R a s, R b s, R (O - C)] of its texture), seen by an ideal rectified rig
// (both cameras K, R = I, baseline along x) moving forward frame by frame.
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "calib/camera_model.hpp"

namespace noctua::calib::scene {

constexpr int kW = 480, kH = 360;
constexpr double kF = 320, kBaseline = 0.2;

inline cv::Matx33d K() { return {kF, 0, (kW - 1) / 2.0, 0, kF, (kH - 1) / 2.0, 0, 0, 1}; }

// The ideal rig: x_right = x_left + (-B, 0, 0), no distortion, alpha-0 rectification.
inline Calibration ideal_rig() {
  Calibration c;
  c.left = CameraIntrinsics::from(K(), cv::Mat::zeros(1, 5, CV_64F), {kW, kH}, DistortionModel::kRadTan);
  c.right = c.left;
  c.T = cv::Vec3d(-kBaseline, 0, 0);
  c.rect = compute_rectification(c, 0.0, {kW, kH});
  return c;
}

// The exact rectification of ideal_rig()'s images (R1 = R2 = I, P = K).
inline Rectification identity_rectification() {
  Rectification r = ideal_rig().rect;
  r.R1 = r.R2 = cv::Matx33d::eye();
  const cv::Matx33d k = K();
  r.P1 = cv::Matx34d(k(0, 0), 0, k(0, 2), 0, 0, k(1, 1), k(1, 2), 0, 0, 0, 1, 0);
  r.P2 = r.P1;
  r.P2(0, 3) = -kF * kBaseline;
  return r;
}

struct Quad {
  cv::Vec3d origin, a, b;  // world corner and unit axes along the texture's x and y
  double metres_per_px;
  cv::Mat texture;         // CV_8U
};

inline cv::Mat noise_texture(int w, int h, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat coarse(h / 8, w / 8, CV_32F), fine(h, w, CV_32F), out;
  rng.fill(coarse, cv::RNG::UNIFORM, 0, 255);
  rng.fill(fine, cv::RNG::UNIFORM, 0, 255);
  cv::resize(coarse, coarse, {w, h}, 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(fine, fine, cv::Size(0, 0), 1.5);
  cv::Mat mix = 0.6 * coarse + 0.4 * (fine - 127.0) * 3 + 0.0;
  mix.convertTo(out, CV_8U);
  return out;
}

// World = the left camera's frame at frame 0 (x right, y down, z forward).
inline std::vector<Quad> make_scene(uint64_t seed = 7) {
  std::vector<Quad> q;
  q.push_back({{-40, -30, 40}, {1, 0, 0}, {0, 1, 0}, 80.0 / 480, noise_texture(480, 360, seed)});  // the wall
  cv::RNG rng(seed + 1);
  for (int i = 0; i < 24; ++i) {
    const double z = rng.uniform(6.0, 20.0), w = rng.uniform(1.0, 3.5), h = rng.uniform(0.8, 2.5);
    const double x = rng.uniform(-0.55, 0.55) * z, y = rng.uniform(-0.4, 0.4) * z;
    const double yaw = rng.uniform(-0.5, 0.5);
    cv::Vec3d a(std::cos(yaw), 0, std::sin(yaw)), b(0, 1, 0);
    q.push_back({{x - w / 2, y - h / 2, z}, a, b, w / 200, noise_texture(200, static_cast<int>(200 * h / w), seed + 10 + i)});
  }
  return q;
}

// The view of a camera with centre C (world) and rotation cam_from_world.
inline cv::Mat render(const std::vector<Quad>& scene, const cv::Vec3d& C, const cv::Matx33d& cam_from_world) {
  std::vector<std::pair<double, size_t>> order;
  for (size_t i = 0; i < scene.size(); ++i) order.emplace_back(-(cam_from_world * (scene[i].origin - C))[2], i);
  std::sort(order.begin(), order.end());  // far first
  cv::Mat img(kH, kW, CV_32F, cv::Scalar(0));
  for (const auto& [negz, i] : order) {
    const Quad& q = scene[i];
    const cv::Vec3d ca = cam_from_world * q.a * q.metres_per_px, cb = cam_from_world * q.b * q.metres_per_px,
                    co = cam_from_world * (q.origin - C);
    cv::Matx33d H = K() * cv::Matx33d(ca[0], cb[0], co[0], ca[1], cb[1], co[1], ca[2], cb[2], co[2]);
    // Only the quad's bounding box is warped (the renderer's cost is in the pixels it touches).
    std::vector<cv::Point2f> corners;
    const float tw = static_cast<float>(q.texture.cols), th = static_cast<float>(q.texture.rows);
    cv::perspectiveTransform(std::vector<cv::Point2f>{{0, 0}, {tw, 0}, {0, th}, {tw, th}}, corners, cv::Mat(H));
    cv::Rect box = cv::boundingRect(corners) & cv::Rect(0, 0, kW, kH);
    box = cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) & cv::Rect(0, 0, kW, kH);
    if (box.area() == 0) continue;
    const cv::Matx33d shift(1, 0, -box.x, 0, 1, -box.y, 0, 0, 1);
    cv::Mat tex, mask, ones(q.texture.size(), CV_32F, cv::Scalar(1));
    q.texture.convertTo(tex, CV_32F);
    cv::warpPerspective(tex, tex, cv::Mat(shift * H), box.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    cv::warpPerspective(ones, mask, cv::Mat(shift * H), box.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    cv::Mat roi = img(box);
    cv::Mat blended = roi.mul(1 - mask) + tex.mul(mask);
    blended.copyTo(roi);
  }
  return img;
}

inline cv::Mat to_sensor(const cv::Mat& radiance, uint64_t seed) {
  cv::Mat noise(radiance.size(), CV_32F), out;
  cv::RNG(seed).fill(noise, cv::RNG::NORMAL, 0, 1.5);
  cv::Mat(radiance + noise).convertTo(out, CV_8U);
  return out;
}

inline cv::Matx33d rotation_deg(const cv::Vec3d& axis, double deg) {
  cv::Matx33d R;
  cv::Rodrigues(cv::Vec3d(cv::normalize(axis) * (deg * CV_PI / 180)), R);
  return R;
}

// The right camera turned by dR about its own centre (x_right' = dR x_right). With
// intrinsics fixed and a pure rotation, the turned camera's image is exactly the
// homography K dR K^-1 of the right image (cv::warpPerspective maps src(H^-1 q) to q),
// so no re-rendering is needed; only the rim loses the pixels that left the view.
inline cv::Mat turn_right_image(const cv::Mat& right, const cv::Matx33d& dR) {
  cv::Mat out;
  cv::warpPerspective(right, out, cv::Mat(K() * dR * K().inv()), right.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return out;
}

// The radiance of frame k's left and right views of the ideal rig: the rig 0.4 m
// further forward per frame, swaying a little. Cached: several tests turn the same
// frames' right camera in different ways.
inline const std::pair<cv::Mat, cv::Mat>& ideal_radiance(int k) {
  static const std::vector<Quad> world = make_scene();
  static std::map<int, std::pair<cv::Mat, cv::Mat>> cache;
  auto it = cache.find(k);
  if (it != cache.end()) return it->second;
  const cv::Vec3d C(0.15 * std::sin(0.7 * k), 0.05 * std::cos(1.1 * k), 0.4 * k);
  const cv::Matx33d R = cv::Matx33d::eye();
  return cache[k] = {render(world, C, R), render(world, C + cv::Vec3d(kBaseline, 0, 0), R)};
}

// Frame k with the right camera turned by dR (identity: the ideal rig); sensor
// noise is added after the turn, as a real turned camera would see it.
inline std::pair<cv::Mat, cv::Mat> stereo_pair(int k, const cv::Matx33d& dR = cv::Matx33d::eye()) {
  const auto& [left, right] = ideal_radiance(k);
  cv::Mat r = dR == cv::Matx33d::eye() ? right : turn_right_image(right, dR);
  return {to_sensor(left, 100 + 2 * k), to_sensor(r, 101 + 2 * k)};
}

// The raw image of a camera with distortion barrel() (radtan) and matrix K() from its
// ideal pinhole image: each raw pixel samples the ideal image where its undistorted
// position falls.
inline cv::Mat barrel() { return (cv::Mat_<double>(1, 5) << -0.18, 0.04, 0.0005, -0.0003, 0); }

inline cv::Mat distort(const cv::Mat& ideal) {
  static const cv::Mat map = [] {  // raw pixel -> ideal pixel, the same for every image
    std::vector<cv::Point2f> raw, und;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) raw.emplace_back(static_cast<float>(x), static_cast<float>(y));
    cv::undistortPoints(raw, und, K(), barrel(), cv::noArray(), K(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 1e-8));
    return cv::Mat(kH, kW, CV_32FC2, und.data()).clone();
  }();
  cv::Mat out;
  cv::remap(ideal, out, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return out;
}

// ideal_rig() with both lenses distorted by barrel().
inline Calibration distorted_rig() {
  Calibration c = ideal_rig();
  c.left = CameraIntrinsics::from(K(), barrel(), {kW, kH}, DistortionModel::kRadTan);
  c.right = c.left;
  c.rect = compute_rectification(c, 0.0, {kW, kH});
  return c;
}

// stereo_pair() as the raw images of distorted_rig().
inline std::pair<cv::Mat, cv::Mat> raw_pair(int k, const cv::Matx33d& dR = cv::Matx33d::eye()) {
  const auto& [left, right] = ideal_radiance(k);
  cv::Mat r = dR == cv::Matx33d::eye() ? right : turn_right_image(right, dR);
  return {to_sensor(distort(left), 100 + 2 * k), to_sensor(distort(r), 101 + 2 * k)};
}

}  // namespace noctua::calib::scene
