#pragma once
// OpenCV's radial-tangential lens model (k1 k2 p1 p2 k3) on normalised image
// coordinates, forwards (as cv::projectPoints) and inverted exactly. The inverse is
// what a raw camera's ray through a pixel needs: the ray must be the one that
// cv::projectPoints maps back onto that pixel, so the calibration written beside
// the images describes them exactly. (cv::undistortPoints' fixed-point iteration
// stops after a few steps; Newton's method here converges to 1e-14.)
#include "synth/scene.hpp"

namespace noctua::synth {

// x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2), y_d likewise.
Vec2 distort_normalized(const std::array<double, 5>& k, const Vec2& p);
// The p with distort_normalized(k, p) = q (Newton; starts at q). Throws nothing: a
// lens model that folds over (no inverse) keeps the best iterate.
Vec2 undistort_normalized(const std::array<double, 5>& k, const Vec2& q);

// Pixel -> ray direction (camera frame, z = 1) and camera point -> pixel of a raw camera.
Vec3 raw_ray(const RawCamera& c, double u, double v);
Vec2 raw_project(const RawCamera& c, const Vec3& p_cam);

}  // namespace noctua::synth
