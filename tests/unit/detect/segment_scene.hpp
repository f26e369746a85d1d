#pragma once
// Synthetic frames for the segmentation tests and benchmark: fronto-parallel
// boxes (rectangles at a depth) in front of a far textured background plane,
// seen by a 640 x 480 camera (fx = fy = 400 px, B = 0.2 m: d = 80 / Z px).
// Intensity: the background a smoothed random texture around 110, each box its
// own grey level with a fainter texture; disparity: fx B / Z of the nearest
// surface plus Gaussian noise of `noise_px` (fixed seed).
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include "stereo/range.hpp"

namespace noctua::detect_test {

struct Box {
  double x = 0, y = 0, z = 4;  // front-face centre, camera frame, m
  double w = 1, h = 1;         // size, m
  int grey = 190;              // mean intensity
};

struct Frame {
  cv::Mat image;      // CV_8UC1
  cv::Mat disparity;  // CV_32FC1
  stereo::StereoGeometry cam{400, 400, 319.5, 239.5, 0.2, 0};
};

inline cv::Mat texture(int cols, int rows, double amplitude, uint64_t seed) {
  cv::Mat t(rows, cols, CV_32FC1);
  cv::RNG rng(seed);
  rng.fill(t, cv::RNG::NORMAL, 0, amplitude);
  cv::GaussianBlur(t, t, cv::Size(5, 5), 1.5);
  return t;
}

// slope_px_per_row tilts the background: its disparity grows by this much per
// image row below the centre row (a plane, as the ground seen from above).
inline Frame box_frame(const std::vector<Box>& boxes, double background_z = 20, double noise_px = 0.25,
                       int cols = 640, int rows = 480, uint64_t seed = 7, double slope_px_per_row = 0) {
  Frame f;
  f.cam.cx = (cols - 1) / 2.0, f.cam.cy = (rows - 1) / 2.0;
  const double fb = f.cam.fx * f.cam.baseline_m;
  cv::Mat grey = texture(cols, rows, 25, seed) + 110;
  const cv::Mat fine = texture(cols, rows, 8, seed + 1);
  cv::Mat depth(rows, cols, CV_64FC1);
  for (int v = 0; v < rows; ++v) depth.row(v).setTo(fb / (fb / background_z + slope_px_per_row * (v - f.cam.cy)));
  for (const Box& b : boxes) {
    const double u0 = f.cam.cx + (b.x - b.w / 2) * f.cam.fx / b.z, u1 = f.cam.cx + (b.x + b.w / 2) * f.cam.fx / b.z;
    const double v0 = f.cam.cy + (b.y - b.h / 2) * f.cam.fy / b.z, v1 = f.cam.cy + (b.y + b.h / 2) * f.cam.fy / b.z;
    for (int v = 0; v < rows; ++v)
      for (int u = 0; u < cols; ++u)
        if (u >= u0 && u < u1 && v >= v0 && v < v1 && b.z < depth.at<double>(v, u)) {
          depth.at<double>(v, u) = b.z;
          grey.at<float>(v, u) = float(b.grey) + fine.at<float>(v, u);
        }
  }
  grey.convertTo(f.image, CV_8UC1);
  cv::Mat noise(rows, cols, CV_32FC1);
  cv::RNG rng(seed + 2);
  rng.fill(noise, cv::RNG::NORMAL, 0, noise_px);
  f.disparity.create(rows, cols, CV_32FC1);
  for (int v = 0; v < rows; ++v)
    for (int u = 0; u < cols; ++u) f.disparity.at<float>(v, u) = float(fb / depth.at<double>(v, u)) + noise.at<float>(v, u);
  return f;
}

}  // namespace noctua::detect_test
