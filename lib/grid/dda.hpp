#pragma once
// 3D DDA voxel traversal (Amanatides & Woo, "A fast voxel traversal algorithm for
// ray tracing", Eurographics 1987): from the voxel holding the start point, step
// each time to the neighbour across the nearest voxel face, so every voxel the
// segment passes through is visited exactly once, in order, with two compares
// and one add per step (no sampling, hence no skipped corners).
//
// Contract: traverse(g, o, d, t0, t1, visit) calls visit(index, t_enter, t_exit)
// for every voxel of `g` whose intersection with the segment o + t d, t in
// [t0, t1], has positive length, in increasing t; [t_enter, t_exit] is that
// intersection (in units of t: metres when d is a unit vector). The segment is
// clipped to the grid; voxels where it only touches an edge or a corner (zero
// length) are not visited. visit returns false to stop early. d must be finite
// and non-zero.
#include <algorithm>
#include <cmath>
#include <limits>

#include "grid/grid_geometry.hpp"

namespace noctua::grid {

// Clips [t0, t1] of o + t d to the grid box (slab test); inv = 1 / d per axis
// (inf where d is 0). False when it misses.
inline bool clip_to_grid(const GridGeometry& g, const cv::Vec3d& o, const cv::Vec3d& d, const double* inv, double& t0,
                         double& t1) {
  const cv::Vec3d lo = g.min_corner, hi = g.max_corner();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < lo[a] || o[a] >= hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o[a]) * inv[a], tb = (hi[a] - o[a]) * inv[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 < t1;
}

template <class Visit>
void traverse(const GridGeometry& g, const cv::Vec3d& o, const cv::Vec3d& d, double t0, double t1, Visit&& visit) {
  // One division per axis per ray: the setup is a large share of short rays.
  const double inv[3] = {1 / d[0], 1 / d[1], 1 / d[2]};
  if (!clip_to_grid(g, o, d, inv, t0, t1)) return;
  const int n[3] = {g.nx, g.ny, g.nz};
  const long stride[3] = {1, long(g.nx), long(g.nx) * long(g.ny)};
  int i[3], step[3];
  double t_max[3], t_delta[3];
  // The voxel holding the start point, clamped because a start point on
  // the box's upper face (clipping) rounds to n.
  const cv::Vec3d p = o + t0 * d;
  const double inv_res = 1 / g.resolution;
  long idx = 0;
  for (int a = 0; a < 3; ++a) {
    // Clamping before truncating is clamp(floor(x), 0, n - 1) without a floor
    // call (not an instruction before SSE4.1, and a share of a short ray's setup).
    i[a] = int(std::clamp((p[a] - g.min_corner[a]) * inv_res, 0.0, double(n[a] - 1)));
    idx += stride[a] * i[a];
    if (d[a] > 0) {
      step[a] = 1;
      t_max[a] = (g.min_corner[a] + (i[a] + 1) * g.resolution - o[a]) * inv[a];
      t_delta[a] = g.resolution * inv[a];
    } else if (d[a] < 0) {
      step[a] = -1;
      t_max[a] = (g.min_corner[a] + i[a] * g.resolution - o[a]) * inv[a];
      t_delta[a] = -g.resolution * inv[a];
    } else {
      step[a] = 0;
      t_max[a] = std::numeric_limits<double>::infinity();
      t_delta[a] = 0;
    }
  }
  // The three face times live in registers (an array indexed by the chosen axis
  // would put them in memory, and each step would wait on a store); the next
  // face is chosen with two compares. Ties go to z, then y (a tie is an edge or
  // corner crossing: the voxel between has no length and is skipped either way).
  const long sx = stride[0] * step[0], sy = stride[1] * step[1], sz = stride[2] * step[2];
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  int ix = i[0], iy = i[1], iz = i[2];
  double t = t0;
  // One step across the face of axis A: te <= t means the ray crosses an edge or
  // corner here (two faces at one t) or rounding put the start just past a face;
  // such voxels have no length and are not visited.
#define NOCTUA_DDA_STEP(TA, IA, NA, SA, DA, STEPA)              \
  {                                                             \
    const double te = std::min(TA, t1);                         \
    if (te > t && !visit(size_t(idx), t, te)) return;           \
    if (TA >= t1) return;                                       \
    t = std::max(t, TA);                                        \
    IA += STEPA;                                                \
    if (unsigned(IA) >= unsigned(NA)) return;                   \
    idx += SA;                                                  \
    TA += DA;                                                   \
  }
  for (;;) {
    if (tx < ty) {
      if (tx < tz) NOCTUA_DDA_STEP(tx, ix, n[0], sx, t_delta[0], step[0])
      else NOCTUA_DDA_STEP(tz, iz, n[2], sz, t_delta[2], step[2])
    } else {
      if (ty < tz) NOCTUA_DDA_STEP(ty, iy, n[1], sy, t_delta[1], step[1])
      else NOCTUA_DDA_STEP(tz, iz, n[2], sz, t_delta[2], step[2])
    }
  }
#undef NOCTUA_DDA_STEP
}

}  // namespace noctua::grid
