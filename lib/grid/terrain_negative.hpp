#pragma once
// Negative obstacles (ditches, holes) from what the camera could not see.
//
// 2D rays leave the camera's ground projection across the cells of a window,
// within the camera's horizontal field of view. Along a ray, a stretch of
// unknown cells between an observed cell A (elevation zA, left at ray distance
// dA) and the next observed cell B (elevation zB, entered at dB) is a gap. The
// terrain in the gap was hidden, so it lies below the line of sight over A's far
// edge: at the far end of the gap at most zs = zc + (zA - zc) dB / dA (zc =
// camera height). B bounds the ground level beyond. The negative step bound is
// zB - zs: about the depth the camera would have seen for a ditch, about 0 for
// the shadow behind a drop-off or an obstacle, where the line of sight reaches
// the ground at B.
// When B is lower than A by more than level_tol_m (a step down), only the part
// of the gap beyond d* = dA (zc - zB) / (zc - zA), where the line of sight has
// dropped to zB, can hold a drop: before it the hidden terrain may be ground at
// B's level in the shadow of A's edge. (Within level_tol_m A and B are one
// level: d* would be very sensitive to their noise at grazing angles.)
// B itself belongs to the obstacle when its lowest points reach at least half
// way from zB down to zs (B holds the far wall, seen down to the line of sight).
// So does A when B is at its level (a ditch, not a step down): the ground ends
// somewhere inside A, as its points stop there (at a cell's resolution and with
// the matcher's range error, the lip's points often spill into the first cell
// beyond the lip).
// A gap is a candidate when its part beyond d* is at least min_gap_m long, its
// step bound at least min_step_m, the ray did not pass over a positive
// obstacle within suppress_m before the gap (the shadow of a rock is not a ditch),
// and the frame's image does not show the gap as a hole: `view` marks each
// unknown cell the camera looked at this frame as blind (the pixels at the
// cell's ground hypothesis have no disparity: the matcher failed there) or past
// (they see something farther: the terrain really is hidden or lower); a gap
// with more blind cells than max_blind_fraction of its blind and past ones is
// the matcher's hole, not a drop, and leaves no evidence at all.
// Candidates of neighbouring rays (azimuths within 1.5 ray spacings) whose
// distance intervals overlap (within one cell) form one obstacle; it is accepted
// when it spans at least min_span_deg of azimuth as seen by the camera.
// Output per cell: the largest step bound of accepted gaps over it; 0 for cells in
// gaps of unsuppressed rays that were not accepted (seen as no ditch); NaN where
// no unsuppressed ray closed a gap (no evidence).
//
// Ray reuse: rays form a binary tree over distance. Level 0 covers [0, R0] with
// N0 rays across the field of view, spaced at most res / 2 apart at R0; level L
// covers [R0 2^(L-1), R0 2^L] with 2^L (N0 - 1) + 1 rays, each continuing the
// state (last observed cell, open gap, last positive obstacle) of its parent,
// so the common near part of neighbouring rays is walked once while the spacing
// stays below res / 2 out to the range limit. Cells are visited by a 2D DDA.
#include <opencv2/core.hpp>

#include <vector>

namespace noctua::grid {

struct NegativeObstacleOptions {
  double min_step_m = 0.02;   // smallest step bound of a negative obstacle (a bound: grazing views prove little depth)
  double min_gap_m = 0.2;     // shortest gap along a ray
  double min_span_deg = 5;    // smallest azimuth span as seen by the camera
  double suppress_m = 1.0;    // no gap starting this close behind a positive obstacle
  double level_tol_m = 0.06;  // A and B this close in height are one ground level
  // Of a gap's cells the image saw, the share without disparity above which it is
  // a hole (1 = off: every gap is evidence). 0.5 removes most false drops on
  // noisy matcher output and costs ditch recall where the image is blind too.
  double max_blind_fraction = 1.0;
};

// What the frame's image shows at an unknown cell (the `view` input).
enum class CellView : uint8_t { unseen = 0, past = 1, blind = 2 };

// Where the camera is, relative to the window: `origin` in metres from the
// window's corner (x along columns, y along rows), height zc (map z), azimuths
// (radians, atan2(dy, dx) in the map frame) of the field of view's edges
// az_min < az_max, and the range limit.
struct NegativeView {
  cv::Point2d origin;
  double camera_z = 0;
  double az_min = 0, az_max = 0;
  double max_range_m = 10;
};

struct NegativeScratch {
  struct Ray {
    bool has_a = false;
    int ar = 0, ac = 0;  // A's cell
    int blind = 0, past = 0;  // the open gap's cells by CellView
    float za = 0, da = 0, gap_start = -1, last_positive = -1e30f;
  };
  struct Gap {
    double az;
    float t_gap, t0, t1, step;  // gap start, part beyond d*, end (B's exit when B is the far wall)
    int level, ar, ac;          // ar, ac: A's cell
    bool candidate, wall;
  };
  std::vector<Ray> rays, next;
  std::vector<Gap> gaps;
  std::vector<int> parent, order;
};

// elevation CV_32FC1 (NaN unknown), bottom CV_32FC1 (each cell's lowest point
// height), classes CV_8UC1 (TerrainClass), cell_view CV_8UC1 (CellView; empty:
// all unseen) of one window of cell edge `resolution_m`. Writes `evidence`
// (CV_32FC1, as above); returns the number of cells with a positive step bound.
size_t negative_obstacles(const cv::Mat& elevation, const cv::Mat& bottom, const cv::Mat& classes,
                          const cv::Mat& cell_view, double resolution_m, const NegativeView& view,
                          const NegativeObstacleOptions& options, cv::Mat& evidence, NegativeScratch& scratch);

}  // namespace noctua::grid
