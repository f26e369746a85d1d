#include "grid/occupancy.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "grid/dda.hpp"

namespace noctua::grid {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kRowsPerChunk = 8;        // disparity rows per task (fixed: thread-count independent)
constexpr size_t kPointsPerChunk = 4096;
constexpr int kBatch = 64;  // pixel rays set up before they are walked
// Mark blocks per apply task: small, as most touched blocks lie in the few
// layers around the ground, and one task per layer would serialise them.
constexpr size_t kApplyChunk = 512;
constexpr size_t kApplyAhead = 4;  // touched blocks whose log-odds are prefetched ahead

// The thread's marks: a plain maximum (no other thread writes this array) and
// the block's flag, without a branch (whether a voxel is already marked is
// unpredictable).
inline void mark_max(uint8_t* marks, uint8_t* touched, size_t idx, uint8_t code, int shift) {
  marks[idx] = std::max(marks[idx], code);
  touched[idx >> shift] = 1;
}

typedef uint8_t Bytes16 __attribute__((vector_size(16)));

struct ChunkSums {
  FrameStats stats;
};

}  // namespace

std::vector<std::string> OccupancyOptions::violations(const std::string& p) const {
  std::vector<std::string> v;
  const double lo[3] = {x_min, y_min, z_min}, hi[3] = {x_max, y_max, z_max};
  const char* axis[3] = {"x", "y", "z"};
  double voxels = 1;
  for (int a = 0; a < 3; ++a) {
    const std::string key = p + axis[a] + "_max";
    if (!(std::isfinite(lo[a]) && std::isfinite(hi[a]) && hi[a] > lo[a])) {
      v.push_back(violation(key, hi[a], std::string("must be finite and greater than ") + axis[a] + "_min"));
      continue;
    }
    const double n = std::ceil((hi[a] - lo[a]) / resolution_m);
    voxels *= n;
    if (n > 4096) v.push_back(violation(key, hi[a], "box side is more than 4096 voxels of resolution_m"));
  }
  if (voxels > double(1u << 31)) v.push_back(violation(p + "resolution_m", resolution_m, "box is more than 2^31 voxels"));
  if (const double need = occupancy_bytes(*this, 1); v.empty() && need > double(max_memory_mb) * (1 << 20))
    v.push_back(violation(p + "max_memory_mb", max_memory_mb, "the voxel box needs " + bytes_text(need) + " with 1 inserting thread (4 B per voxel + 1 B per voxel and thread)"));
  if (!(free_thresh < occupied_thresh))
    v.push_back(violation(p + "free_thresh", free_thresh, "must be less than occupied_thresh"));
  if (!(free_thresh < 0.5))
    v.push_back(violation(p + "free_thresh", free_thresh, "must be less than 0.5 (p = 0.5 is no evidence of free space)"));
  for (auto& s : model.violations(p)) v.push_back(std::move(s));
  return v;
}

struct OccupancyMap::Ray {
  cv::Vec3d d;           // unit direction, map frame (the origin is origin_)
  double inv[3] = {0, 0, 0};  // 1 / d per axis (inf where d is 0)
  double t0 = 0, t1 = 0;  // traversal interval, m along d
  double r = -1, s = 0;   // measured range and its sigma (r < 0: no hit)
  double free_end = kInf;  // voxels ending before this are free
  double min_clear = 0;
};

double occupancy_bytes(const OccupancyOptions& o, int threads) {
  // As GridGeometry::from_extent counts, in double.
  auto n = [&](double lo, double hi) { return std::ceil((hi - lo) / o.resolution_m * (1 - 1e-9)); };
  const double columns = n(o.x_min, o.x_max) * n(o.y_min, o.y_max), voxels = columns * n(o.z_min, o.z_max);
  return voxels * (4 + double(threads) * (1 + 1.0 / 64)) + columns * 5;
}

OccupancyMap::OccupancyMap(const OccupancyOptions& options)
    : opt_(options), codec_(options.model) {
  throw_violations("occupancy", opt_.violations());
  const SensorModel& m = opt_.model;
  for (int k = 0; k <= int(std::ceil(m.hit_sigmas * kHitTableSteps)); ++k) {
    const double q = double(k) / kHitTableSteps;  // distance in sigmas; r = 1, s = 1
    front_codes_.push_back(codec_.encode(m.update(1 - q - 1e-3, 1 - q, 1, 1)));
    behind_codes_.push_back(codec_.encode(m.update(1 + q, 1 + q + 1e-3, 1, 1)));
  }
  geo_ = GridGeometry::from_extent({opt_.x_min, opt_.y_min, opt_.z_min}, {opt_.x_max, opt_.y_max, opt_.z_max},
                                   opt_.resolution_m);
  code_zero_ = codec_.encode(0);
  log_odds_.assign(geo_.size(), std::numeric_limits<float>::quiet_NaN());
}

// Per-thread buffers of one row of rays (pixels or block centres), kept across
// tasks and frames (no allocation per task). Used only inside one task, which
// makes no nested parallel call, so no other task can reach it meanwhile.
struct OccupancyMap::RowScratch {
  std::vector<Ray> rays;
  std::vector<int> u, kind;
  std::vector<double> norm, r, s, start, end;
  static RowScratch& of_thread(size_t n) {
    thread_local RowScratch sc;
    if (sc.rays.size() < n) {
      sc.rays.resize(n), sc.u.resize(n), sc.kind.resize(n);
      for (auto* v : {&sc.norm, &sc.r, &sc.s, &sc.start, &sc.end}) v->resize(n);
    }
    return sc;
  }
};

// A ray after dda_begin, with what its walk needs of the sensor model.
struct OccupancyMap::SetRay {
  DdaState st;
  double free_end = kInf, min_clear = 0, r = -1;
  double steps_per_m = 0;  // hit table steps per metre of range (0: s = 0)
};

bool OccupancyMap::set_up(const Ray& ray, SetRay& out) const {
  if (!dda_begin(geo_, origin_, ray.d, ray.inv, ray.t0, ray.t1, out.st)) return false;
  out.free_end = ray.free_end, out.min_clear = ray.min_clear, out.r = ray.r;
  out.steps_per_m = ray.s > 0 ? kHitTableSteps / ray.s : 0;
  return true;
}

void OccupancyMap::cast(const Ray& ray, size_t slot) {
  SetRay sr;
  if (set_up(ray, sr)) walk(sr, slot);
}

void OccupancyMap::walk(const SetRay& ray, size_t slot) {
  // Locals, not fields: a mark store may alias anything, which would reload them per voxel.
  uint8_t* const marks = marks_[slot].data();
  uint8_t* const touched = touched_[slot].data();
  constexpr int shift = kMarkBlockShift;
  const double free_end = ray.free_end, min_clear = ray.min_clear, r = ray.r;
  if (r < 0) {
    if (ray.st.t >= min_clear) {
      // Every visited voxel ends after the start, so past min_clear (all block
      // rays): the loop without the test.
      dda_walk(geo_, ray.st, [&](size_t idx, double, double) {
        mark_max(marks, touched, idx, 1, shift);
        return true;
      });
      return;
    }
    dda_walk(geo_, ray.st, [&](size_t idx, double, double tx) {
      if (tx > min_clear) mark_max(marks, touched, idx, 1, shift);
      return true;
    });
    return;
  }
  const uint8_t* const front = front_codes_.data();
  const uint8_t* const behind = behind_codes_.data();
  const size_t n_codes = front_codes_.size();
  const uint8_t code0 = code_zero_;
  const double steps_per_m = ray.steps_per_m;
  dda_walk(geo_, ray.st, [&](size_t idx, double te, double tx) {
    if (tx < free_end) {
      // A hit closer than min_clear_m starts its traversal early; the free
      // voxels on the way are not updated.
      if (tx > min_clear) mark_max(marks, touched, idx, 1, shift);
      return true;
    }
    // The hit model: L_hit in the voxel holding r, tabulated codes by distance
    // from r in front of and behind it, L_miss / no update beyond the table.
    uint8_t code;
    if (te <= r && r <= tx) {
      code = 255;
    } else if (tx < r) {
      const size_t k = steps_per_m > 0 ? size_t((r - tx) * steps_per_m + 0.5) : n_codes;
      code = k < n_codes ? front[k] : 1;
    } else {
      const size_t k = steps_per_m > 0 ? size_t((te - r) * steps_per_m + 0.5) : n_codes;
      code = k < n_codes ? behind[k] : code0;
    }
    mark_max(marks, touched, idx, code, shift);
    return true;
  });
}

void OccupancyMap::prepare_marks() {
  const size_t slots = thread_slots(), blocks = (geo_.size() >> kMarkBlockShift) + 1;
  while (marks_.size() < slots) {
    // Padded to whole blocks, so apply merges every block with full-width loops.
    marks_.emplace_back(blocks << kMarkBlockShift, 0);
    touched_.emplace_back(blocks, 0);
  }
}

size_t OccupancyMap::apply() {
  const size_t n_blocks = touched_.front().size();
  constexpr size_t block = size_t(1) << kMarkBlockShift;
  const size_t chunks = (n_blocks + kApplyChunk - 1) / kApplyChunk, slots = marks_.size();
  std::vector<size_t> counts(chunks, 0);
  const float lo = codec_.clamp_lo(), hi = codec_.clamp_hi();
  parallel_for_each_index(chunks, [&](size_t k) {
    float decode[256];  // a local copy: the stores to the marks may alias the codec's table
    for (int c = 0; c < 256; ++c) decode[c] = codec_.decode(uint8_t(c));
    uint8_t code[block];
    size_t c = 0;
    // The touched blocks of this task first, so their log-odds can be fetched
    // ahead (they are scattered over a map much larger than the caches).
    size_t list[kApplyChunk], n_list = 0;
    const size_t b1 = std::min(n_blocks, (k + 1) * kApplyChunk);
    for (size_t b = k * kApplyChunk; b < b1; ++b) {
      uint8_t any = 0;
      for (size_t t = 0; t < slots; ++t) any |= touched_[t][b];
      list[n_list] = b;
      n_list += any != 0;
    }
    for (size_t li = 0; li < n_list; ++li) {
      if (li + kApplyAhead < n_list) {
        const float* next = log_odds_.data() + list[li + kApplyAhead] * block;
        for (size_t j = 0; j < block; j += 16) __builtin_prefetch(next + j, 1);
      }
      const size_t b = list[li];
      const size_t i0 = b * block, n = std::min(block, geo_.size() - std::min(geo_.size(), i0));
      std::fill(code, code + block, uint8_t(0));
      for (size_t t = 0; t < slots; ++t) {
        if (!touched_[t][b]) continue;
        uint8_t* m = marks_[t].data() + i0;
        // 16 bytes at a time (GCC vector extension: pmaxub on x86; the byte loop
        // is not vectorised, its pointers may alias).
        for (size_t j = 0; j < block; j += 16) {
          Bytes16 x, y;
          std::memcpy(&x, code + j, 16);
          std::memcpy(&y, m + j, 16);
          x = x > y ? x : y;
          std::memcpy(code + j, &x, 16);
        }
        std::memset(m, 0, block);
        touched_[t][b] = 0;
      }
      // Without a branch per voxel (whether a voxel of a touched block is marked
      // is unpredictable): code 0 keeps the value, NaN (never observed) included.
      float* L = log_odds_.data() + i0;
      for (size_t j = 0; j < n; ++j) {
        const float prev = std::isnan(L[j]) ? 0.f : L[j];
        const float next = std::clamp(prev + decode[code[j]], lo, hi);
        L[j] = code[j] ? next : L[j];
        c += code[j] != 0;
      }
    }
    counts[k] = c;
  });
  size_t total = 0;
  for (size_t c : counts) total += c;
  return total;
}

// Free-space ray bundling (docs/noctua-grid.md). Neighbouring pixel rays are
// t / fx apart at range t: at 20 m and fx = 765 px, 2.6 cm, a quarter of a voxel,
// so casting every ray from the camera repeats each voxel crossing about 20 times.
// Instead the image is split into blocks of s x s pixels (s = 64, 32, ..., 2); the
// ray of a block's centre pixel clears space from where its parent block's ray
// stopped to min(R_s, the smallest free-space end of any pixel in the block),
// where R_s = ray_spacing_voxels * resolution * fx / s is the range up to which
// rays s pixels apart are at most that many voxels apart. Each pixel's own ray
// then starts where its 2 x 2 block's ray stopped. Every cast segment lies on a
// real pixel ray before that pixel's own free-space end, so bundling never
// clears a voxel the per-ray model would not, and hits are always per pixel; it
// can only miss a few free voxels between bundle rays (ray_spacing_voxels = 0:
// no bundling, every ray cast whole).
namespace {
constexpr int kLevels = 6;       // block levels: 2, 4, ..., 64 pixels
constexpr int kChunkLevels = 3;  // levels 2, 4 and 8 px, reduced per row chunk
}

FrameStats OccupancyMap::insert_disparity(const cv::Mat& disparity, const stereo::StereoGeometry& cam,
                                          const Rigid& world_from_camera) {
  if (disparity.empty() || disparity.type() != CV_32FC1)
    throw_usage("occupancy", "", "disparity", "", "must be a non-empty one-channel float image");
  throw_violations("occupancy: camera", cam.violations());
  const int rows = disparity.rows, cols = disparity.cols;
  const size_t chunks = size_t((rows + kRowsPerChunk - 1) / kRowsPerChunk);
  const cv::Matx33d& R = world_from_camera.R;
  const cv::Vec3d o = world_from_camera.t;
  origin_.reset(geo_, o);
  prepare_marks();
  const cv::Vec3d c0(R(0, 0), R(1, 0), R(2, 0)), c1(R(0, 1), R(1, 1), R(2, 1)), c2(R(0, 2), R(1, 2), R(2, 2));
  const double fb = cam.fx * cam.baseline_m;
  // Normalised image coordinates per column and row (no division per pixel).
  std::vector<double> xn_of(static_cast<size_t>(cols)), yn_of(static_cast<size_t>(rows));
  for (int u = 0; u < cols; ++u) xn_of[size_t(u)] = (u - cam.cx) / cam.fx;
  for (int v = 0; v < rows; ++v) yn_of[size_t(v)] = (v - cam.cy) / cam.fy;
  const double sigma_k = opt_.subpixel_sigma_px / (cam.fx * cam.baseline_m);  // sigma_z = Z^2 sigma_k
  // Range, range sigma and kind of pixel (u, v): kind 0 hit (r <= max_range_m),
  // 1 far, 2 no disparity but clear_range_m > 0, -1 casts nothing.
  // norm is set only for kinds >= 0 (no square root for the sky).
  auto classify = [&](int u, int v, double& norm, double& r, double& s) {
    const double xn = xn_of[size_t(u)], yn = yn_of[size_t(v)];
    const double dd = double(disparity.ptr<float>(v)[u]) + cam.doffs;
    if (std::isfinite(dd) && dd > 0) {
      norm = std::sqrt(xn * xn + yn * yn + 1);  // range per unit depth
      const double z = fb / dd;
      r = z * norm;
      s = z * z * sigma_k * norm;
      return r <= opt_.max_range_m ? 0 : 1;
    }
    if (opt_.clear_range_m <= 0) return -1;
    norm = std::sqrt(xn * xn + yn * yn + 1);
    return 2;
  };
  // The ray of pixel (u, v) of kind >= 0 from classify's norm, range and sigma.
  auto finish_ray = [&](int u, int v, int kind, double norm, double r, double sr, Ray& ray) {
    ray.min_clear = opt_.min_clear_m;
    ray.d = (c0 * xn_of[size_t(u)] + c1 * yn_of[size_t(v)] + c2) * (1 / norm);
    for (int a = 0; a < 3; ++a) ray.inv[a] = 1 / ray.d[a];
    ray.r = -1, ray.s = 0, ray.free_end = kInf;
    ray.t0 = opt_.min_clear_m;
    if (kind == 0) {
      ray.r = r;
      ray.s = sr;
      const double reach = opt_.model.hit_sigmas * sr;
      ray.free_end = r - reach;
      // Start before the hit region even inside min_clear_m (one voxel early, so a
      // point model's hit region of zero length is still traversed).
      ray.t0 = std::min(opt_.min_clear_m, std::max(0.0, r - reach - geo_.resolution));
      ray.t1 = r + reach;
    } else if (kind == 1) {
      ray.t1 = opt_.max_range_m;
    } else {
      ray.t1 = std::min(opt_.clear_range_m, opt_.max_range_m);
    }
  };
  // Free-space end of pixel (u, v), 0 when it casts nothing.
  auto free_end_of = [&](int u, int v) {
    double norm, r, sr;
    switch (classify(u, v, norm, r, sr)) {
      case 0: return r - opt_.model.hit_sigmas * sr;
      case 1: return opt_.max_range_m;
      case 2: return std::min(opt_.clear_range_m, opt_.max_range_m);
      default: return 0.0;
    }
  };
  // Free-space end per pixel (0 where the pixel casts nothing), then per block.
  const bool bundle = opt_.ray_spacing_voxels > 0;
  std::vector<cv::Mat>& block_min = block_min_;  // [k]: blocks of 2^(k+1) pixels
  std::vector<cv::Mat>& block_end = block_end_;  // where level k's ray stops
  // Row j of level k's ends from its minima and the parent level's ends.
  auto end_row = [&](int k, int j) {
    const double reach = opt_.ray_spacing_voxels * geo_.resolution * cam.fx / double(2 << k);
    for (int i = 0; i < block_end[k].cols; ++i) {
      const double start = k + 1 < kLevels ? block_end[k + 1].at<float>(j / 2, i / 2) : 0.0;
      block_end[k].at<float>(j, i) = float(std::max(start, std::min(reach, double(block_min[k].at<float>(j, i)))));
    }
  };
  if (bundle) {
    cv::Mat& fe = free_end_;
    fe.create(rows, cols, CV_32FC1);  // create and resize reuse the buffers of the last frame
    block_min.resize(kLevels);
    cv::Size sz = fe.size();
    for (cv::Mat& m : block_min) {
      sz = cv::Size((sz.width + 1) / 2, (sz.height + 1) / 2);
      m.create(sz, CV_32FC1);
    }
    // Row j of block_min[k] from the level below (prev).
    auto min_row = [](const cv::Mat& prev, cv::Mat& m, int j) {
      for (int i = 0; i < m.cols; ++i) {
        float best = prev.at<float>(2 * j, 2 * i);
        if (2 * i + 1 < prev.cols) best = std::min(best, prev.at<float>(2 * j, 2 * i + 1));
        if (2 * j + 1 < prev.rows) {
          best = std::min(best, prev.at<float>(2 * j + 1, 2 * i));
          if (2 * i + 1 < prev.cols) best = std::min(best, prev.at<float>(2 * j + 1, 2 * i + 1));
        }
        m.at<float>(j, i) = best;
      }
    };
    // The levels whose blocks do not straddle a chunk's rows are reduced in the
    // chunk's own task; only the small top levels remain serial.
    static_assert(kRowsPerChunk % (2 << (kChunkLevels - 1)) == 0, "chunk rows hold whole blocks");
    parallel_for_each_index(chunks, [&](size_t k) {
      const int v0 = int(k) * kRowsPerChunk, v1 = std::min(rows, v0 + kRowsPerChunk);
      for (int v = v0; v < v1; ++v)
        for (int u = 0; u < cols; ++u) fe.at<float>(v, u) = float(free_end_of(u, v));
      for (int l = 0; l < kChunkLevels; ++l) {
        const int j1 = std::min(block_min[l].rows, (v0 + kRowsPerChunk) >> (l + 1));
        for (int j = v0 >> (l + 1); j < j1; ++j) min_row(l ? block_min[l - 1] : fe, block_min[l], j);
      }
    });
    for (int l = kChunkLevels; l < kLevels; ++l)
      for (int j = 0; j < block_min[l].rows; ++j) min_row(block_min[l - 1], block_min[l], j);
    // Ends, top level first: a block's ray starts where its parent's stopped.
    // Level 0 (the largest) is done by its block-ray tasks.
    block_end.resize(block_min.size());
    for (int k = kLevels - 1; k >= 0; --k) {
      block_end[k].create(block_min[k].size(), CV_32FC1);
      if (k > 0)
        for (int j = 0; j < block_end[k].rows; ++j) end_row(k, j);
    }
  }
  // The block rays of row j of level k (free space only), in stages as the pixel rays.
  auto block_row = [&](int k, int j, size_t slot) {
    const int s = 2 << k, n_cols = block_end[k].cols;
    RowScratch& sc = RowScratch::of_thread(size_t(n_cols));
    Ray* const rays = sc.rays.data();
    int *const ru = sc.u.data(), *const rkind = sc.kind.data();
    double *const rnorm = sc.norm.data(), *const rr = sc.r.data(), *const rs = sc.s.data();
    double *const rstart = sc.start.data(), *const rend = sc.end.data();
    const int v = std::min(j * s + s / 2, rows - 1);
    size_t n = 0;
    for (int i = 0; i < n_cols; ++i) {
      const double start = k + 1 < kLevels ? block_end[k + 1].at<float>(j / 2, i / 2) : 0.0;
      const double end = block_end[k].at<float>(j, i);
      if (end <= std::max(start, opt_.min_clear_m)) continue;
      const int u = std::min(i * s + s / 2, cols - 1);
      const int kind = classify(u, v, rnorm[n], rr[n], rs[n]);
      ru[n] = u, rkind[n] = kind, rstart[n] = start, rend[n] = end;
      n += kind >= 0;
    }
    for (size_t i = 0; i < n; ++i) {
      Ray& ray = rays[i];
      finish_ray(ru[i], v, rkind[i], rnorm[i], rr[i], rs[i], ray);
      ray.t0 = std::max(rstart[i], opt_.min_clear_m);
      ray.t1 = rend[i];
      ray.r = -1, ray.free_end = kInf;
    }
    SetRay batch[kBatch];
    int n_set = 0;
    for (size_t i = 0; i < n; ++i) {
      if (set_up(rays[i], batch[n_set]) && ++n_set == kBatch) {
        for (int b = 0; b < n_set; ++b) walk(batch[b], slot);
        n_set = 0;
      }
    }
    for (int b = 0; b < n_set; ++b) walk(batch[b], slot);
  };
  // The pixel rays of row chunk k, row by row in stages of independent
  // iterations (classify, then directions, then DDA setups, then walks), so the
  // divisions and setups of neighbouring pixels overlap instead of forming one
  // long chain per ray.
  std::vector<ChunkSums> sums(chunks);
  auto pixel_chunk = [&](size_t k, size_t slot) {
    ChunkSums& cs = sums[k];
    RowScratch& sc = RowScratch::of_thread(size_t(cols));
    Ray* const row_rays = sc.rays.data();
    int *const row_u = sc.u.data(), *const row_kind = sc.kind.data();
    double *const row_norm = sc.norm.data(), *const row_r = sc.r.data(), *const row_s = sc.s.data();
    SetRay batch[kBatch];
    int n_set = 0;
    auto flush = [&] {
      for (int i = 0; i < n_set; ++i) walk(batch[i], slot);
      n_set = 0;
    };
    const int v1 = std::min(rows, int(k + 1) * kRowsPerChunk);
    for (int v = int(k) * kRowsPerChunk; v < v1; ++v) {
      size_t n = 0;
      for (int u = 0; u < cols; ++u) {
        const int kind = classify(u, v, row_norm[n], row_r[n], row_s[n]);
        row_u[n] = u, row_kind[n] = kind;
        n += kind >= 0;
      }
      for (size_t i = 0; i < n; ++i) finish_ray(row_u[i], v, row_kind[i], row_norm[i], row_r[i], row_s[i], row_rays[i]);
      for (size_t i = 0; i < n; ++i) {
        Ray& ray = row_rays[i];
        const int u = row_u[i], kind = row_kind[i];
        ++cs.stats.rays;
        if (kind == 0) ++cs.stats.hits;
        else if (kind == 1) ++cs.stats.far;
        else ++cs.stats.cleared_invalid;
        if (ray.t1 <= ray.t0) continue;
        if (bundle) {
          // Continue from the 2 x 2 block's ray; a hit region is always cast whole.
          const double start = block_end[0].at<float>(v / 2, u / 2);
          ray.t0 = std::max(ray.t0, start);
          if (kind == 0) ray.t0 = std::min(ray.t0, std::max(0.0, ray.free_end - geo_.resolution));
          if (ray.t1 <= ray.t0) continue;
        }
        if (set_up(ray, batch[n_set]) && ++n_set == kBatch) flush();
      }
    }
    flush();
  };
  // One parallel loop for all rays: task k < chunks does the level-0 ends and
  // block rays of its rows, which its pixel rays continue, then those pixel
  // rays; the other tasks cast one block row of a level >= 1 each.
  std::vector<std::pair<int, int>> upper;  // (level, block row)
  if (bundle)
    for (int k = 1; k < kLevels; ++k)
      for (int j = 0; j < block_end[k].rows; ++j) upper.emplace_back(k, j);
  parallel_for_each_index(chunks + upper.size(), [&](size_t t) {
    const size_t slot = thread_slot();
    if (t >= chunks) {
      block_row(upper[t - chunks].first, upper[t - chunks].second, slot);
      return;
    }
    if (bundle) {
      const int j0 = int(t) * kRowsPerChunk / 2, j1 = std::min(block_end[0].rows, j0 + kRowsPerChunk / 2);
      for (int j = j0; j < j1; ++j) {
        end_row(0, j);
        block_row(0, j, slot);
      }
    }
    pixel_chunk(t, slot);
  });
  FrameStats total;
  for (const ChunkSums& cs : sums) {
    total.rays += cs.stats.rays, total.hits += cs.stats.hits, total.far += cs.stats.far;
    total.cleared_invalid += cs.stats.cleared_invalid;
  }
  total.updated_voxels = apply();
  return total;
}

FrameStats OccupancyMap::insert_points(const std::vector<cv::Point3f>& points, const cv::Vec3d& origin) {
  const size_t chunks = (points.size() + kPointsPerChunk - 1) / kPointsPerChunk;
  origin_.reset(geo_, origin);
  prepare_marks();
  std::vector<ChunkSums> sums(chunks);
  parallel_for_each_index(chunks, [&](size_t k) {
    ChunkSums& cs = sums[k];
    const size_t slot = thread_slot();
    Ray ray;
    ray.min_clear = opt_.min_clear_m;
    const size_t i1 = std::min(points.size(), (k + 1) * kPointsPerChunk);
    for (size_t i = k * kPointsPerChunk; i < i1; ++i) {
      const cv::Vec3d p(points[i].x, points[i].y, points[i].z);
      const cv::Vec3d dv = p - origin;
      const double r = cv::norm(dv);
      if (!std::isfinite(r) || r <= 0) continue;
      ray.d = dv * (1 / r);
      for (int a = 0; a < 3; ++a) ray.inv[a] = 1 / ray.d[a];
      ++cs.stats.rays;
      if (r <= opt_.max_range_m) {
        ray.r = r, ray.free_end = r, ray.t1 = r;
        ray.t0 = std::min(opt_.min_clear_m, std::max(0.0, r - geo_.resolution));
        ++cs.stats.hits;
      } else {
        ray.r = -1, ray.free_end = kInf, ray.t1 = opt_.max_range_m, ray.t0 = opt_.min_clear_m;
        ++cs.stats.far;
      }
      if (ray.t1 <= ray.t0) continue;
      cast(ray, slot);
    }
  });
  FrameStats total;
  for (const ChunkSums& cs : sums) {
    total.rays += cs.stats.rays, total.hits += cs.stats.hits, total.far += cs.stats.far;
  }
  total.updated_voxels = apply();
  return total;
}

}  // namespace noctua::grid
