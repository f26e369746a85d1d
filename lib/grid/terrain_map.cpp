#include "grid/terrain_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "grid/grid_geometry.hpp"
#include "grid/terrain_cell_view.hpp"

namespace noctua::grid {

namespace {

constexpr int kRowsPerChunk = 8;  // disparity rows per task (fixed: thread-count independent)

int floor_div(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

}  // namespace

std::vector<std::string> TerrainOptions::violations(const std::string& p) const {
  std::vector<std::string> v = range_violations(*this, p);
  if (!(max_range_m > min_range_m)) v.push_back(violation(p + "max_range_m", max_range_m, "must be greater than min_range_m"));
  const double nz = (band_below_m + band_above_m) / voxel_height_m;
  if (std::abs(nz - std::round(nz)) > 1e-6 * nz || nz > 4096)
    v.push_back(violation(p + "voxel_height_m", voxel_height_m,
                          "band_below_m + band_above_m must be a whole number (at most 4096) of voxels"));
  if (const double bytes = terrain_pool_bytes(*this); bytes > double(max_memory_mb) * (1 << 20))
    v.push_back(violation(p + "max_memory_mb", max_memory_mb,
                          "the tile pool (pool_tiles = " + std::to_string(pool_tiles) + ") needs " + bytes_text(bytes)));
  return v;
}

double terrain_pool_bytes(const TerrainOptions& o) {
  const double nz = std::round((o.band_below_m + o.band_above_m) / o.voxel_height_m);
  return double(o.pool_tiles) * o.tile_cells * o.tile_cells * (nz * 24 + 64);  // sizeof(Voxel) = 24
}

TerrainMap::TerrainMap(const TerrainOptions& o) : opt_(o) {
  static_assert(sizeof(Voxel) == 24 && sizeof(Cell) <= 64, "terrain_pool_bytes counts 24 B per voxel, 64 per cell");
  throw_violations("terrain", opt_.violations());
  nz_ = int(std::lround((opt_.band_below_m + opt_.band_above_m) / opt_.voxel_height_m));
  const size_t cells = size_t(opt_.tile_cells) * size_t(opt_.tile_cells);
  // Allocated and written once here: the frames then touch no fresh pages.
  pool_.resize(size_t(opt_.pool_tiles));
  for (Tile& t : pool_) t.vox.assign(cells * size_t(nz_), Voxel{}), t.cells.assign(cells, Cell{});
  index_.reserve(pool_.size() * 2);
  times_.push_back(0);
}

int TerrainMap::tile_for(int tx, int ty, double ground_z, TerrainFrameStats& st) {
  const auto it = index_.find(key(tx, ty));
  if (it != index_.end()) return it->second;
  int pick = -1;
  double far = -1;
  for (int i = 0; i < int(pool_.size()); ++i) {
    const Tile& t = pool_[size_t(i)];
    if (!t.used) {
      pick = i;
      break;
    }
    if (t.touched_frame == frame_) continue;  // in use by this frame's points
    const double T = opt_.tile_cells * opt_.resolution_m;
    const double d = std::hypot((t.tx + 0.5) * T - vehicle_[0], (t.ty + 0.5) * T - vehicle_[1]);
    if (d > far) far = d, pick = i;  // first of equals: pool order, deterministic
  }
  if (pick < 0) return -1;
  Tile& t = pool_[size_t(pick)];
  if (t.used) {
    index_.erase(key(t.tx, t.ty));
    std::fill(t.vox.begin(), t.vox.end(), Voxel{});
    std::fill(t.cells.begin(), t.cells.end(), Cell{});
    ++st.tiles_recycled;
  }
  t.used = true, t.tx = tx, t.ty = ty, t.z0 = ground_z;
  index_[key(tx, ty)] = pick;
  return pick;
}

const TerrainMap::Cell* TerrainMap::cell_at(int ix, int iy) const {
  const int T = opt_.tile_cells, tx = floor_div(ix, T), ty = floor_div(iy, T);
  const auto it = index_.find(key(tx, ty));
  if (it == index_.end()) return nullptr;
  return &pool_[size_t(it->second)].cells[size_t((iy - ty * T) * T + (ix - tx * T))];
}

cv::Mat TerrainMap::view(int i, cv::Size sz, int type) {
  if (bufs_.size() <= size_t(i)) bufs_.resize(size_t(i) + 1);
  std::vector<double>& b = bufs_[size_t(i)];
  const size_t need = (size_t(sz.area()) * CV_ELEM_SIZE(type) + sizeof(double) - 1) / sizeof(double);
  if (b.size() < need) b.resize(need + need / 2);  // grow only, with room: the pages are reused across frames
  return cv::Mat(sz, type, b.data());
}

TerrainMap::Cell* TerrainMap::cell_at(int ix, int iy) {
  return const_cast<Cell*>(static_cast<const TerrainMap*>(this)->cell_at(ix, iy));
}

TerrainFrameStats TerrainMap::insert_disparity(const cv::Mat& disp, const stereo::StereoGeometry& cam,
                                               const Rigid& wc, double ground_z, double t_s) {
  if (disp.empty() || disp.type() != CV_32FC1)
    throw_usage("terrain", "", "disparity", "", "must be a non-empty one-channel float image");
  throw_violations("terrain: camera", cam.violations());
  if (!(t_s >= times_.back()) && frame_ > 0) {
    std::ostringstream s;
    s << t_s;
    throw_usage("terrain", "", "t", s.str(), "frame times must not decrease");
  }
  TerrainFrameStats st;
  ++frame_;
  fx_fy_ = cam.fx * cam.fy;
  times_.push_back(t_s);
  vehicle_ = {wc.t[0], wc.t[1]};
  const int w = disp.cols, h = disp.rows;
  points_.resize(size_t(w) * size_t(h));
  row_span_.assign(size_t(h), cv::Vec2i(w, -1));
  // Pixels to map points, in parallel over fixed row chunks (each writes its own pixels).
  const double r_min2 = opt_.min_range_m * opt_.min_range_m, r_max2 = opt_.max_range_m * opt_.max_range_m;
  const cv::Matx33f R(wc.R);
  const cv::Vec3f T(wc.t);
  parallel_for_each_index(size_t((h + kRowsPerChunk - 1) / kRowsPerChunk), [&](size_t k) {
    for (int v = int(k) * kRowsPerChunk; v < std::min(h, int(k + 1) * kRowsPerChunk); ++v) {
      const float* d = disp.ptr<float>(v);
      cv::Vec4f* out = points_.data() + size_t(v) * size_t(w);
      const double yn = (v - cam.cy) / cam.fy;
      for (int u = 0; u < w; ++u) {
        const double dd = double(d[u]) + cam.doffs;
        out[u][3] = 0;
        if (!(dd > 0) || !std::isfinite(dd)) continue;
        const double Z = cam.fx * cam.baseline_m / dd, xn = (u - cam.cx) / cam.fx;
        const cv::Vec3f pc(float(xn * Z), float(yn * Z), float(Z));
        const double r2 = double(pc.dot(pc));
        if (r2 < r_min2 || r2 > r_max2) continue;
        const cv::Vec3f p = R * pc + T;
        out[u] = {p[0], p[1], p[2], 1};
        row_span_[size_t(v)][0] = std::min(row_span_[size_t(v)][0], u), row_span_[size_t(v)][1] = u;
      }
    }
  });
  // Accumulation in pixel order (so sums do not depend on the thread count).
  const int TC = opt_.tile_cells;
  const double res = opt_.resolution_m, vz = opt_.voxel_height_m;
  dirty_.clear();
  // Start outside any tile reachable from int cells (the first point looks its tile up).
  int last_tx = INT32_MIN / (2 * TC), last_ty = INT32_MIN / (2 * TC), last_tile = -1;
  for (const cv::Vec4f& p : points_) {
    if (p[3] == 0) continue;
    ++st.points;
    const int ix = int(std::floor(p[0] / res)), iy = int(std::floor(p[1] / res));
    // Neighbouring pixels mostly stay in the last point's tile: test that
    // before dividing (two integer divisions per point were a tenth of the loop).
    if (unsigned(ix) - unsigned(last_tx * TC) >= unsigned(TC) || unsigned(iy) - unsigned(last_ty * TC) >= unsigned(TC)) {
      const int tx = floor_div(ix, TC), ty = floor_div(iy, TC);
      last_tile = tile_for(tx, ty, ground_z, st);
      last_tx = tx, last_ty = ty;
      if (last_tile >= 0) pool_[size_t(last_tile)].touched_frame = frame_;
    }
    if (last_tile < 0) {
      ++st.dropped_pool;
      continue;
    }
    Tile& t = pool_[size_t(last_tile)];
    const double zrel = p[2] - (t.z0 - opt_.band_below_m);
    const int iz = int(std::floor(zrel / vz));
    if (iz < 0 || iz >= nz_) {
      ++st.out_of_band;
      continue;
    }
    const int c = (iy - last_ty * TC) * TC + (ix - last_tx * TC);
    Cell& cell = t.cells[size_t(c)];
    if (cell.last_frame != frame_) {
      cell.last_frame = frame_, ++cell.frames;
      dirty_.push_back({last_tile, c});
    }
    cell.iz_lo = std::min(cell.iz_lo, int16_t(iz)), cell.iz_hi = std::max(cell.iz_hi, int16_t(iz));
    Voxel& vx = t.vox[size_t(c) * size_t(nz_) + size_t(iz)];
    if (vx.last_frame != frame_) vx.last_frame = frame_, ++vx.frames;
    const float dz = float(zrel - iz * vz);
    ++vx.n, vx.sz += dz, vx.szz += dz * dz;
  }
  // The bounding box of the columns with points, in global cells.
  int x0 = INT32_MAX, y0 = INT32_MAX, x1 = INT32_MIN, y1 = INT32_MIN;
  for (const auto& [ti, c] : dirty_) {
    const Tile& t = pool_[size_t(ti)];
    const int ix = t.tx * TC + c % TC, iy = t.ty * TC + c / TC;
    x0 = std::min(x0, ix), x1 = std::max(x1, ix), y0 = std::min(y0, iy), y1 = std::max(y1, iy);
  }
  const cv::Rect dirty(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  // Past what it saw nearest, the camera could not see: the box holds every
  // voxel it could have seen through.
  if (!dirty_.empty() && opt_.outlier_rejection) st.seen_through = see_through(dirty, disp, cam, wc);
  st.dirty_cells = dirty_.size();
  // Columns are independent: collapse them in parallel (fixed chunks).
  const cv::Vec3d cam_pos = wc.t;
  constexpr size_t kColumnsPerChunk = 1024;
  parallel_for_each_index((dirty_.size() + kColumnsPerChunk - 1) / kColumnsPerChunk, [&](size_t k) {
    for (size_t i = k * kColumnsPerChunk; i < std::min(dirty_.size(), (k + 1) * kColumnsPerChunk); ++i)
      collapse(pool_[size_t(dirty_[i].first)], dirty_[i].second, cam_pos);
  });
  if (!dirty_.empty()) update_region(dirty, cam_pos, wc, cam, disp, st);
  for (const Tile& t : pool_) st.tiles_in_use += t.used;
  return st;
}

void TerrainMap::collapse(Tile& t, int c, const cv::Vec3d& cam) {
  const int TC = opt_.tile_cells;
  const double res = opt_.resolution_m, vz = opt_.voxel_height_m;
  Cell& cell = t.cells[size_t(c)];
  if (cell.last_frame == frame_) {  // not when only seen through
    // Expected points of this frame on a virtual ground plane at the cell (z0).
    const double gx = (t.tx * TC + c % TC + 0.5) * res, gy = (t.ty * TC + c / TC + 0.5) * res;
    const double hgt = std::max(cam[2] - t.z0, 0.1);  // camera height over the tile's ground
    const double r = std::max(std::sqrt((gx - cam[0]) * (gx - cam[0]) + (gy - cam[1]) * (gy - cam[1]) + hgt * hgt), 0.1);
    cell.expected += float(res * res * fx_fy_ * hgt / (r * r * r));
  }
  const double now = times_[frame_];
  const Voxel* col = t.vox.data() + size_t(c) * size_t(nz_);
  auto valid = [&](const Voxel& v) {
    if (v.n == 0) return false;
    if (!opt_.outlier_rejection) return true;
    if (double(v.n) < opt_.support_fraction * double(cell.expected)) return false;
    if (v.seen_through > v.last_frame) return false;
    return !(now - frame_time(int32_t(v.last_frame)) > opt_.stale_s && v.frames < opt_.persist_fraction * cell.frames);
  };
  const double floor_z = t.z0 - opt_.band_below_m;
  double n = 0, s = 0, ss = 0;
  int top = -1, low = -1;
  uint32_t latest = 0;
  for (int iz = std::max(0, int(cell.iz_lo)); iz <= cell.iz_hi; ++iz) {
    const Voxel& v = col[iz];
    if (!valid(v)) continue;
    const double zb = floor_z + iz * vz;
    n += v.n, s += v.n * zb + v.sz, ss += v.n * zb * zb + 2 * zb * v.sz + v.szz;
    top = iz, latest = std::max(latest, v.last_frame);
    if (low < 0) low = iz;
  }
  if (top < 0) {
    cell.elev = cell.var = cell.bottom = NAN, cell.count = 0, cell.obs_frame = -1;
    return;
  }
  double tn = col[top].n, ts = col[top].n * (floor_z + top * vz) + col[top].sz;
  if (top > 0 && valid(col[top - 1])) tn += col[top - 1].n, ts += col[top - 1].n * (floor_z + (top - 1) * vz) + col[top - 1].sz;
  cell.elev = float(ts / tn);
  cell.bottom = float(floor_z + low * vz + col[low].sz / col[low].n);
  cell.var = float(std::max(0.0, ss / n - (s / n) * (s / n)));
  cell.count = float(n);
  cell.obs_frame = int32_t(latest);
}

size_t TerrainMap::see_through(const cv::Rect& cells, const cv::Mat& disp, const stereo::StereoGeometry& cam,
                               const Rigid& wc) {
  constexpr int kSamples = 5;  // per footprint axis
  const int TC = opt_.tile_cells;
  const double res = opt_.resolution_m, vz = opt_.voxel_height_m, fb = cam.fx * cam.baseline_m;
  const double half_diagonal = 0.5 * std::sqrt(2 * res * res + vz * vz);
  const double k_sigma = opt_.see_through_sigmas * opt_.subpixel_sigma_px / fb;  // sigma_z = Z^2 sigma_d / (f B)
  const double r_min2 = opt_.min_range_m * opt_.min_range_m, r_max2 = opt_.max_range_m * opt_.max_range_m;
  const cv::Matx33d Rt = wc.R.t();
  seen_.resize(size_t(cells.height)), seen_count_.assign(size_t(cells.height), 0);
  // Rows of cells in parallel: each writes only its own columns' voxels.
  parallel_for_each_index(size_t(cells.height), [&](size_t k) {
    seen_[k].clear();
    const int iy = cells.y + int(k), ty = floor_div(iy, TC);
    for (int ix = cells.x; ix < cells.x + cells.width; ++ix) {
      const int tx = floor_div(ix, TC);
      const auto it = index_.find(key(tx, ty));
      if (it == index_.end()) continue;
      Tile& tile = pool_[size_t(it->second)];
      const int c = (iy - ty * TC) * TC + (ix - tx * TC);
      Voxel* col = tile.vox.data() + size_t(c) * size_t(nz_);
      const double floor_z = tile.z0 - opt_.band_below_m;
      const Cell& cell = tile.cells[size_t(c)];
      bool marked = false;
      for (int iz = cell.iz_lo; iz <= cell.iz_hi; ++iz) {
        Voxel& v = col[iz];
        if (v.n == 0 || v.last_frame == frame_) continue;  // points of this frame win
        const cv::Vec3d pc = Rt * (cv::Vec3d((ix + 0.5) * res, (iy + 0.5) * res, floor_z + iz * vz + v.sz / v.n) - wc.t);
        const double Z = pc[2], r2 = pc.dot(pc);
        if (Z <= 0 || r2 < r_min2 || r2 > r_max2) continue;
        const double u = cam.fx * pc[0] / Z + cam.cx, w = cam.fy * pc[1] / Z + cam.cy;
        const double half = 0.5 * res * cam.fx / Z, margin = k_sigma * Z * Z + half_diagonal;
        int inside = 0, valid = 0;
        bool nearer = false;
        for (int a = 0; a < kSamples && !nearer; ++a)
          for (int b = 0; b < kSamples && !nearer; ++b) {
            const int su = int(std::lround(u + half * (2.0 * b / (kSamples - 1) - 1)));
            const int sv = int(std::lround(w + half * (2.0 * a / (kSamples - 1) - 1)));
            if (su < 0 || sv < 0 || su >= disp.cols || sv >= disp.rows) continue;
            ++inside;
            const double dd = double(disp.at<float>(sv, su)) + cam.doffs;
            if (!(dd > 0) || !std::isfinite(dd)) continue;
            ++valid;
            nearer = fb / dd <= Z + margin;
          }
        if (!nearer && inside == kSamples * kSamples && valid >= opt_.see_through_valid_fraction * inside)
          v.seen_through = frame_, marked = true, ++seen_count_[k];
      }
      if (marked && cell.last_frame != frame_) seen_[k].push_back({it->second, c});
    }
  });
  size_t marked = 0;
  for (size_t k = 0; k < size_t(cells.height); ++k)  // row order: deterministic
    dirty_.insert(dirty_.end(), seen_[k].begin(), seen_[k].end()), marked += seen_count_[k];
  return marked;
}

void TerrainMap::update_region(const cv::Rect& dirty, const cv::Vec3d& cam_pos, const Rigid& wc,
                               const stereo::StereoGeometry& cam, const cv::Mat& disp, TerrainFrameStats& st) {
  // Margins: filtered values are exact k cells inside the window, the layers
  // another max(1, R) inside that; write back that inner region (dirty + k + R').
  const int k = opt_.filter.radius, rr = std::max(1, opt_.obstacle_radius_cells);
  const int inner_margin = k + rr, margin = 2 * (k + rr);
  const cv::Rect win(dirty.x - margin, dirty.y - margin, dirty.width + 2 * margin, dirty.height + 2 * margin);
  const cv::Rect inner(margin - inner_margin, margin - inner_margin, dirty.width + 2 * inner_margin,
                       dirty.height + 2 * inner_margin);  // in window coordinates
  const cv::Size sz = win.size();
  raw_ = view(0, sz, CV_32FC1), count_ = view(1, sz, CV_32FC1), age_ = view(2, sz, CV_32FC1);
  filtered_ = view(3, sz, CV_32FC1), slope_ = view(4, sz, CV_32FC1), rough_ = view(5, sz, CV_32FC1);
  step_ = view(6, sz, CV_32FC1), cls_ = view(7, sz, CV_8UC1), local_min_ = view(8, sz, CV_32FC1);
  frame_neg_ = view(9, inner.size(), CV_32FC1), bottom_ = view(14, sz, CV_32FC1);
  filter_scratch_.w = view(10, sz, CV_64FC1), filter_scratch_.we = view(11, sz, CV_64FC1);
  filter_scratch_.row_w = view(12, sz, CV_64FC1), filter_scratch_.row_we = view(13, sz, CV_64FC1);
  const double now = times_[frame_];
  for (int r = 0; r < sz.height; ++r) {
    float* e = raw_.ptr<float>(r);
    float* n = count_.ptr<float>(r);
    float* a = age_.ptr<float>(r);
    float* b = bottom_.ptr<float>(r);
    for (int c = 0; c < sz.width; ++c) {
      const Cell* cell = cell_at(win.x + c, win.y + r);
      if (!cell || cell->obs_frame < 0) {
        e[c] = NAN, n[c] = 0, a[c] = 0, b[c] = NAN;
        continue;
      }
      e[c] = cell->elev, n[c] = cell->count, a[c] = float(now - frame_time(cell->obs_frame)), b[c] = cell->bottom;
    }
  }
  age_weighted_filter(raw_, count_, age_, opt_.filter, filtered_, filter_scratch_);
  const TerrainGeometryOptions go{opt_.resolution_m, opt_.obstacle_height_m, opt_.obstacle_radius_cells,
                                  opt_.max_slope_deg};
  terrain_geometry(filtered_, go, slope_, rough_, step_, cls_, local_min_);
  // Negative obstacles over the inner region, from the camera's ground projection.
  const cv::Vec3d fwd = wc.R * cv::Vec3d(0, 0, 1);
  const double az0 = std::atan2(fwd[1], fwd[0]);
  // The rays span the azimuths of this frame's points: per image row, its first
  // and last pixel with a point (a pitched camera's columns are not vertical
  // planes, so the extent varies with the row). Columns without points (left of
  // the matcher's search range) never could see, and are no evidence of a drop.
  double lo = INFINITY, hi = -INFINITY;
  for (size_t v = 0; v < row_span_.size(); ++v)
    for (int u : {row_span_[v][0], row_span_[v][1]}) {
      if (row_span_[v][1] < 0) break;
      const cv::Vec3d d = wc.R * cv::Vec3d((u - cam.cx) / cam.fx, (double(v) - cam.cy) / cam.fy, 1);
      const double a = std::remainder(std::atan2(d[1], d[0]) - az0, 2 * CV_PI);
      lo = std::min(lo, a), hi = std::max(hi, a);
    }
  const double res = opt_.resolution_m;
  NegativeView view;
  view.origin = {cam_pos[0] - (win.x + inner.x) * res, cam_pos[1] - (win.y + inner.y) * res};
  view.camera_z = cam_pos[2];
  view.az_min = az0 + lo, view.az_max = az0 + hi;
  view.max_range_m = opt_.max_range_m;
  cell_view_ = cv::Mat();  // only when the hole test is on (it reads the image)
  if (opt_.negative.max_blind_fraction < 1) {
    CellViewOptions co;
    co.resolution_m = res, co.corner = {(win.x + inner.x) * res, (win.y + inner.y) * res};
    co.max_range_m = opt_.max_range_m, co.subpixel_sigma_px = opt_.subpixel_sigma_px;
    cell_view_ = TerrainMap::view(15, inner.size(), CV_8UC1), lowest_ = TerrainMap::view(16, inner.size(), CV_32FC1);
    terrain_cell_view(filtered_(inner), disp, cam, wc, co, cell_view_, lowest_);
  }
  negative_obstacles(filtered_(inner), bottom_(inner), cls_(inner), cell_view_, res, view, opt_.negative, frame_neg_,
                     negative_scratch_);
  // Write back the inner region.
  for (int r = 0; r < inner.height; ++r)
    for (int c = 0; c < inner.width; ++c) {
      Cell* cell = cell_at(win.x + inner.x + c, win.y + inner.y + r);
      if (!cell) continue;
      const int wr = inner.y + r, wcol = inner.x + c;
      cell->filtered = filtered_.at<float>(wr, wcol);
      cell->slope = slope_.at<float>(wr, wcol), cell->rough = rough_.at<float>(wr, wcol);
      cell->step = step_.at<float>(wr, wcol);
      const float ev = frame_neg_.at<float>(r, c);
      // New evidence replaces the old; an observed cell keeps none of its own
      // (only the lip and far-wall cells of this frame's obstacles have some).
      if (!std::isnan(ev) || std::isfinite(cell->filtered)) cell->neg_step = ev;
      uint8_t cls = cls_.at<uint8_t>(wr, wcol);
      if (cls != uint8_t(TerrainClass::positive_obstacle) && cell->neg_step >= opt_.negative.min_step_m)
        cls = uint8_t(TerrainClass::negative_obstacle);
      cell->cls = cls;
      st.negative_cells += ev > 0;
    }
}

TerrainLayers TerrainMap::layers(const CellWindow& w) const {
  if (!(std::abs(w.resolution - opt_.resolution_m) <= 1e-9 * opt_.resolution_m))
    throw_usage("terrain", "", "window.resolution_m", std::to_string(w.resolution), "must be the map's resolution_m");
  TerrainLayers L;
  L.window = w;
  const cv::Size sz(w.cols, w.rows);
  for (cv::Mat* m : {&L.elevation, &L.variance, &L.slope, &L.roughness, &L.step_height, &L.negative_step, &L.count,
                     &L.age})
    m->create(sz, CV_32FC1), m->setTo(cv::Scalar(NAN));
  L.classes = cv::Mat::zeros(sz, CV_8UC1);
  const double now = times_[frame_];
  for (int r = 0; r < w.rows; ++r)
    for (int c = 0; c < w.cols; ++c) {
      const cv::Point2d p = w.centre(r, c);
      const Cell* cell = cell_at(int(std::floor(p.x / opt_.resolution_m)), int(std::floor(p.y / opt_.resolution_m)));
      if (!cell) continue;
      L.classes.at<uint8_t>(r, c) = cell->cls;
      L.negative_step.at<float>(r, c) = cell->neg_step;
      if (!std::isfinite(cell->filtered)) continue;
      L.elevation.at<float>(r, c) = cell->filtered;
      L.variance.at<float>(r, c) = cell->var;
      L.slope.at<float>(r, c) = cell->slope;
      L.roughness.at<float>(r, c) = cell->rough;
      L.step_height.at<float>(r, c) = cell->step;
      L.count.at<float>(r, c) = cell->count;
      L.age.at<float>(r, c) = float(now - frame_time(cell->obs_frame));
    }
  return L;
}

CellWindow TerrainMap::known_extent() const {
  int x0 = INT32_MAX, y0 = INT32_MAX, x1 = INT32_MIN, y1 = INT32_MIN;
  const int TC = opt_.tile_cells;
  for (const Tile& t : pool_) {
    if (!t.used) continue;
    for (int c = 0; c < TC * TC; ++c)
      if (std::isfinite(t.cells[size_t(c)].filtered) || t.cells[size_t(c)].cls != 0) {
        const int ix = t.tx * TC + c % TC, iy = t.ty * TC + c / TC;
        x0 = std::min(x0, ix), x1 = std::max(x1, ix), y0 = std::min(y0, iy), y1 = std::max(y1, iy);
      }
  }
  CellWindow w;
  w.resolution = opt_.resolution_m;
  if (x1 < x0) return w;
  w.x0 = x0 * w.resolution, w.y0 = y0 * w.resolution, w.cols = x1 - x0 + 1, w.rows = y1 - y0 + 1;
  return w;
}

}  // namespace noctua::grid
