#pragma once
// Chessboard detection on heated (LWIR) boards. Raw 16-bit thermal frames of a
// heated board are low in contrast, heated unevenly (hot centre, cool rim), blurred,
// and often partly hidden by the hands holding the board; a global min-max or CLAHE
// mapping leaves the rim squares nearly flat, and OpenCV's detectors fail.
//
// The front end:
//  1. local band-pass normalisation: n = (I - box_mean(I)) / box_std(I - box_mean(I))
//     over a box of a few squares, which removes the heating gradient and equalises
//     contrast across the board; mapped to 8 bits as 128 + gain * n;
//  2. several attempts (box sizes x polarity x scale): findChessboardCornersSB
//     (exhaustive, accurate), then the classic detector; a heated board may show
//     either polarity, and SB likes squares of a certain pixel size;
//  3. optionally, saddle-point refinement of every corner on the smoothed normalised image (a
//     quadratic fit whose saddle is the corner), which suits blurred corners better
//     than cornerSubPix's gradient orthogonality; a corner whose fit does not
//     converge near the detector's position keeps that position;
//  4. point-symmetry refinement on the input image (symmetry_refine.hpp, on by
//     default): the detectors' corners on the normalised image are biased where
//     the normalisation box reaches past the board (outer corners of small views
//     shifted inwards by up to 1.2 px); the symmetry fit on the raw frame is not,
//     and is unaffected by the heating's smooth field.
// A detection is accepted only when the refined grid is consistent (see
// grid_is_consistent).
#include <opencv2/core.hpp>
#include <vector>

#include "calib/detect.hpp"
#include "calib/saddle_refine.hpp"
#include "calib/symmetry_refine.hpp"

namespace noctua::calib {

struct ThermalOptions {
  std::vector<int> boxes = {31, 21, 45};        // normalisation box sizes, px (odd)
  std::vector<double> scales = {1.0, 2.0, 1.5};  // detection image scales
  double gain = 40;                              // 8-bit grey levels per local standard deviation
  std::vector<double> denoise = {0.0};           // Gaussian pre-smoothing sigmas tried, px (0 = none)
  bool saddle_refine = true;                     // step 3 (false: keep the detector's corners)
  SaddleOptions saddle;
  bool symmetry_refine = true;                   // step 4 (from step 3's corners when both are on)
  SymmetryOptions symmetry;
};

// 8-bit band-pass normalised image (step 1) after an optional Gaussian smoothing of
// `sigma` px (microbolometer noise); `invert` flips the polarity.
cv::Mat bandpass_normalise(const cv::Mat& gray, int box, double gain, bool invert, double sigma = 0);

// Steps 1-3 on a CV_8U / CV_16U image. Detection::method names the attempt that
// succeeded, e.g. "thermal box=31 inv scale=2 sb".
Detection detect_thermal_chessboard(const cv::Mat& gray, cv::Size pattern, const DetectOptions& detect,
                                    const ThermalOptions& thermal);

// Each grid row and column is nearly straight and evenly spaced (a projected plane
// under mild distortion): rejects detections that latched onto a wrong corner.
bool grid_is_consistent(const std::vector<cv::Point2f>& corners, cv::Size pattern);

}  // namespace noctua::calib
