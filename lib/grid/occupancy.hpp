#pragma once
// 3D occupancy map from stereo: a dense local voxel box (GridGeometry) of clamped
// log-odds, updated per frame by casting one ray per pixel with a 3D DDA through
// the inverse sensor model of sensor_model.hpp.
//
// Why dense: at the speed target (640x512 frame, 20 m range, 0.1 m voxels) a frame
// touches about 30-50 million voxel crossings; a flat array makes each crossing
// one byte compare in cache, where a hash or octree lookup per crossing (OctoMap)
// costs 10-100x more. A 40 x 40 x 6 m box is 9.6 M voxels: 38 MB of log-odds
// plus 9.6 MB of marks per thread that inserts (see below).
//
// Per-frame semantics (as OctoMap's insertPointCloud): every voxel is updated at
// most once per frame, with the largest update any ray of the frame gives it (so
// a voxel hit by one ray and crossed by others is a hit, "occupied beats free").
// Rays mark a per-voxel byte (UpdateCodec) with a maximum, in a marks array of
// their thread's own (plain stores, no atomics or branch per voxel), then one pass
// adds the maximum over the threads' marks. A maximum does not depend on the
// order of the rays or on which thread cast them, so maps are identical for 1
// and N threads.
//
// Rays per pixel of a disparity frame (camera model of the disparity image):
//   - valid disparity d (d + doffs > 0), range r along the ray <= max_range_m:
//     free space from min_clear_m to r, the hit model around r with
//     s = sigma_z * (r / Z), sigma_z = Z^2 subpixel_sigma_px / (fx B);
//   - valid disparity beyond max_range_m: free space from min_clear_m to
//     max_range_m (as OctoMap's maxrange), no hit;
//   - no disparity (NaN, inf, d + doffs <= 0): free space from min_clear_m to
//     clear_range_m when clear_range_m > 0 (e.g. sky), else nothing.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/option_binding.hpp"
#include "core/rigid.hpp"
#include "grid/dda.hpp"
#include "grid/grid_geometry.hpp"
#include "grid/sensor_model.hpp"
#include "stereo/range.hpp"

namespace noctua::grid {

struct OccupancyOptions {
  double resolution_m = 0.1;  // voxel edge
  double x_min = -20, x_max = 20, y_min = -20, y_max = 20, z_min = -2, z_max = 4;  // map box, map frame, m
  double max_range_m = 20;    // rays are cut here (points beyond only clear space)
  double min_clear_m = 0.5;   // no free-space update closer than this to the camera
  double clear_range_m = 0;   // free-space rays of pixels without disparity (0 = none)
  double subpixel_sigma_px = 0.25;  // disparity standard deviation of the matcher
  double ray_spacing_voxels = 1.0;  // free-space bundling: max bundle ray spacing (0 = every ray whole)
  SensorModel model;
  double occupied_thresh = 0.65;  // exports: occupied when p > this (map_server's default)
  double free_thresh = 0.196;     // exports: free when p < this (map_server's default); < 0.5
  int max_memory_mb = 4096;       // budget of the map's buffers (occupancy_bytes), MiB

  template <class V>
  void visit(V& v) {
    v("resolution_m", resolution_m, Meta("Voxel edge length").in("m").range(0.005, 10));
    v("x_min", x_min, Meta("Map box lower x (map frame)").in("m"));
    v("x_max", x_max, Meta("Map box upper x").in("m"));
    v("y_min", y_min, Meta("Map box lower y").in("m"));
    v("y_max", y_max, Meta("Map box upper y").in("m"));
    v("z_min", z_min, Meta("Map box lower z").in("m"));
    v("z_max", z_max, Meta("Map box upper z").in("m"));
    v("max_range_m", max_range_m, Meta("Rays end here; farther points only clear space").in("m").range(0.01, 1e4));
    v("min_clear_m", min_clear_m, Meta("No free-space update closer to the camera than this").in("m").range(0, 1e4));
    v("clear_range_m", clear_range_m,
      Meta("Pixels without disparity clear space up to this range (0 = they update nothing)").in("m").range(0, 1e4));
    v("subpixel_sigma_px", subpixel_sigma_px,
      Meta("Disparity standard deviation; sets the hit spread sigma_z = Z^2 sigma_d / (f B)").in("px").range(0, 10));
    v("ray_spacing_voxels", ray_spacing_voxels,
      Meta("Free-space ray bundling: largest spacing of bundle rays, in voxels (0 = cast every ray whole)")
          .range(0, 4));
    v("prob_hit", model.prob_hit, Meta("Occupancy probability of a voxel holding a measurement").range(0, 1));
    v("prob_miss", model.prob_miss, Meta("Occupancy probability of a voxel a ray passes through").range(0, 1));
    v("clamp_min", model.clamp_min, Meta("Lower bound of a voxel's probability").range(0, 1));
    v("clamp_max", model.clamp_max, Meta("Upper bound of a voxel's probability").range(0, 1));
    v("hit_sigmas", model.hit_sigmas, Meta("Half-width of the hit region in range standard deviations").range(0, 10));
    v("occupied_thresh", occupied_thresh, Meta("Exports: occupied when p > this").range(0, 1));
    v("free_thresh", free_thresh,
      Meta("Exports: free when p < this; below 0.5 (a voxel at the prior is no evidence of free space)").range(0, 0.5));
    v("max_memory_mb", max_memory_mb,
      Meta("Memory budget of the voxel box: 4 B per voxel plus 1 B per voxel and inserting thread").in("MiB")
          .range(1, 1 << 24));
  }
  // Every violation "occupancy.<key> = <value>: <why>" (box sides positive and at
  // most 4096 voxels, at most 2^31 voxels, free_thresh < occupied_thresh and <
  // 0.5, model, and occupancy_bytes(*this, 1) within max_memory_mb).
  std::vector<std::string> violations(const std::string& prefix = "occupancy.") const;
};

// Bytes an OccupancyMap of `o`'s box holds when `threads` threads insert (each
// has its own marks): per voxel 4 (log-odds) + threads x (1 + 1/64) (marks and
// block flags), per column 5 (the projection and the costmap). Computed in
// double from the box, so absurd boxes give a number, not an overflow.
double occupancy_bytes(const OccupancyOptions& o, int threads);

struct FrameStats {
  size_t rays = 0, hits = 0, far = 0, cleared_invalid = 0;  // per kind of pixel above
  size_t updated_voxels = 0;
};

class OccupancyMap {
 public:
  // Throws a usage Error listing every violation of `options`.
  explicit OccupancyMap(const OccupancyOptions& options);

  const OccupancyOptions& options() const { return opt_; }
  const GridGeometry& geometry() const { return geo_; }
  // Clamped log-odds per voxel (GridGeometry index); NaN = never observed.
  const std::vector<float>& log_odds() const { return log_odds_; }

  // Integrates one left-view disparity frame (CV_32FC1, NaN = none) whose camera
  // model is `cam` (values for this image) taken from `world_from_camera`
  // (camera x right, y down, z forward). Throws a usage Error on a bad image type
  // or camera model. Uses the calling TBB arena's threads.
  FrameStats insert_disparity(const cv::Mat& disparity, const stereo::StereoGeometry& cam,
                              const Rigid& world_from_camera);

  // Integrates a point cloud (map frame) seen from `origin` with the point model
  // (s = 0): OctoMap's insertPointCloud semantics plus min_clear_m.
  FrameStats insert_points(const std::vector<cv::Point3f>& points, const cv::Vec3d& origin);

 private:
  struct Ray;
  struct SetRay;
  struct RowScratch;
  // cast = set_up + walk; split so a row of pixel rays is set up in one pass, then walked.
  // slot: the calling thread's (thread_slot()), whose marks the ray updates.
  void cast(const Ray& ray, size_t slot);
  bool set_up(const Ray& ray, SetRay& out) const;
  void walk(const SetRay& ray, size_t slot);
  // One marks array (and its block flags) per thread of the calling arena.
  void prepare_marks();
  // Adds the marked updates (maximum over the threads' marks) and clears the marks;
  // returns the number of voxels updated.
  size_t apply();

  OccupancyOptions opt_;
  GridGeometry geo_;
  UpdateCodec codec_;
  // Update codes of the hit model by distance from the measurement in range
  // sigmas, tabulated at 1/kHitTableSteps sigma (no exp per voxel), in front and behind.
  static constexpr int kHitTableSteps = 32;
  std::vector<uint8_t> front_codes_, behind_codes_;
  uint8_t code_zero_ = 0;  // the code of a zero update (behind the hit region)
  DdaOrigin origin_;       // of the frame being inserted
  std::vector<float> log_odds_;
  // Ray bundling's per-pixel free-space ends and per-level block minima and ends
  // (see insert_disparity), kept across frames.
  cv::Mat free_end_;
  std::vector<cv::Mat> block_min_, block_end_;
  // Per thread slot: per-frame update codes (0 between frames), and a flag per
  // kMarkBlock voxels set when a ray marks one of them (apply visits only those).
  // Kept across frames: fresh pages cost more than the frame.
  static constexpr int kMarkBlockShift = 6;
  std::vector<std::vector<uint8_t>> marks_, touched_;
};

}  // namespace noctua::grid
