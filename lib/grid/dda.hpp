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
#include <vector>

#include "grid/grid_geometry.hpp"

namespace noctua::grid {

// What every traversal from one origin o shares, computed once: the slab ends
// lo - o and hi - o, whether o lies within each slab (for d = 0), and the face
// offsets face[a][k] = min_corner[a] + k res - o[a], k in [0, n_a], from which a
// ray's first face time is one multiply.
struct DdaOrigin {
  cv::Vec3d o{0, 0, 0};
  double inv_res = 0;  // 1 / resolution
  double lo_o[3] = {0, 0, 0}, hi_o[3] = {0, 0, 0};
  bool in_slab[3] = {false, false, false};
  std::vector<double> face[3];

  DdaOrigin() = default;
  DdaOrigin(const GridGeometry& g, const cv::Vec3d& origin) { reset(g, origin); }
  // Recomputes for a new origin, reusing the tables' storage.
  void reset(const GridGeometry& g, const cv::Vec3d& origin) {
    o = origin;
    inv_res = 1 / g.resolution;
    const cv::Vec3d lo = g.min_corner, hi = g.max_corner();
    const int n[3] = {g.nx, g.ny, g.nz};
    for (int a = 0; a < 3; ++a) {
      lo_o[a] = lo[a] - o[a];
      hi_o[a] = hi[a] - o[a];
      in_slab[a] = !(o[a] < lo[a] || o[a] >= hi[a]);
      face[a].resize(size_t(n[a]) + 1);
      for (int k = 0; k <= n[a]; ++k) face[a][size_t(k)] = g.min_corner[a] + k * g.resolution - o[a];
    }
  }
};

// Clips [t0, t1] of o + t d to the grid box (slab test); inv = 1 / d per axis
// (inf where d is 0). False when it misses.
inline bool clip_to_grid(const DdaOrigin& org, const cv::Vec3d& d, const double* inv, double& t0, double& t1) {
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (!org.in_slab[a]) return false;
      continue;
    }
    double ta = org.lo_o[a] * inv[a], tb = org.hi_o[a] * inv[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 < t1;
}

// A traversal after its setup: the start voxel, the next face time per axis and
// the per-axis steps. Split from the walk so a caller can set up many rays in one
// pass (their divisions and clips overlap instead of each waiting on the previous
// ray's last, mispredicted, step).
struct DdaState {
  long idx = 0;                 // linear index of the current voxel
  int i[3] = {0, 0, 0};         // its voxel coordinates
  int step[3] = {0, 0, 0};      // -1, 0 or 1 per axis
  long stride[3] = {0, 0, 0};   // index change of one step per axis (signed)
  double t_max[3] = {0, 0, 0};  // t of the next face per axis
  double t_delta[3] = {0, 0, 0};
  double t = 0, t1 = 0;         // current t and the clipped end
};

// Sets up the traversal of [t0, t1] of org.o + t d; inv = 1 / d per axis (inf
// where d is 0). False when the segment misses the grid.
inline bool dda_begin(const GridGeometry& g, const DdaOrigin& org, const cv::Vec3d& d, const double* inv, double t0,
                      double t1, DdaState& st) {
  if (!clip_to_grid(org, d, inv, t0, t1)) return false;
  const int n[3] = {g.nx, g.ny, g.nz};
  const long stride[3] = {1, long(g.nx), long(g.nx) * long(g.ny)};
  // The voxel holding the start point, clamped because a start point on
  // the box's upper face (clipping) rounds to n.
  const cv::Vec3d p = org.o + t0 * d;
  st.idx = 0;
  for (int a = 0; a < 3; ++a) {
    // Clamping before truncating is clamp(floor(x), 0, n - 1) without a floor
    // call (not an instruction before SSE4.1, and a share of a short ray's setup).
    const int i = int(std::clamp((p[a] - g.min_corner[a]) * org.inv_res, 0.0, double(n[a] - 1)));
    st.i[a] = i;
    st.idx += stride[a] * i;
    if (d[a] > 0) {
      st.step[a] = 1;
      st.t_max[a] = org.face[a][size_t(i) + 1] * inv[a];
      st.t_delta[a] = g.resolution * inv[a];
    } else if (d[a] < 0) {
      st.step[a] = -1;
      st.t_max[a] = org.face[a][size_t(i)] * inv[a];
      st.t_delta[a] = -g.resolution * inv[a];
    } else {
      st.step[a] = 0;
      st.t_max[a] = std::numeric_limits<double>::infinity();
      st.t_delta[a] = 0;
    }
    st.stride[a] = stride[a] * st.step[a];
  }
  st.t = t0;
  st.t1 = t1;
  return true;
}

// Walks a traversal set up by dda_begin (see the contract above).
template <class Visit>
void dda_walk(const GridGeometry& g, const DdaState& st, Visit&& visit) {
  // The three face times live in registers (an array indexed by the chosen axis
  // would put them in memory, and each step would wait on a store); the next
  // face is chosen with two compares. Ties go to z, then y (a tie is an edge or
  // corner crossing: the voxel between has no length and is skipped either way).
  // Everything the loop reads is copied to locals: visit may store through a
  // byte pointer, which may alias any object, so fields would be reloaded per step.
  const long sx = st.stride[0], sy = st.stride[1], sz = st.stride[2];
  const int stx = st.step[0], sty = st.step[1], stz = st.step[2], nx = g.nx, ny = g.ny, nz = g.nz;
  const double dx = st.t_delta[0], dy = st.t_delta[1], dz = st.t_delta[2];
  double tx = st.t_max[0], ty = st.t_max[1], tz = st.t_max[2];
  int ix = st.i[0], iy = st.i[1], iz = st.i[2];
  long idx = st.idx;
  double t = st.t;
  const double t1 = st.t1;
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
      if (tx < tz) NOCTUA_DDA_STEP(tx, ix, nx, sx, dx, stx)
      else NOCTUA_DDA_STEP(tz, iz, nz, sz, dz, stz)
    } else {
      if (ty < tz) NOCTUA_DDA_STEP(ty, iy, ny, sy, dy, sty)
      else NOCTUA_DDA_STEP(tz, iz, nz, sz, dz, stz)
    }
  }
#undef NOCTUA_DDA_STEP
}

template <class Visit>
void traverse(const GridGeometry& g, const cv::Vec3d& o, const cv::Vec3d& d, double t0, double t1, Visit&& visit) {
  const double inv[3] = {1 / d[0], 1 / d[1], 1 / d[2]};
  DdaState st;
  if (dda_begin(g, DdaOrigin(g, o), d, inv, t0, t1, st)) dda_walk(g, st, visit);
}

}  // namespace noctua::grid
