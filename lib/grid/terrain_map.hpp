#pragma once
// The LS3-style hybrid 2D/3D terrain map: tiles of voxel columns, collapsed each
// frame into the 2D layers of terrain_layers.hpp.
//
// Storage. The map frame (the poses' world frame, z up) is cut into cells of
// `resolution_m`; global cell (i, j) covers x in [i, i+1) res, y in [j, j+1) res.
// Square tiles of `tile_cells` x `tile_cells` cells come from a fixed pool of
// `pool_tiles` (allocated and touched once: no page faults per frame). Each cell
// holds a column of voxels of `voxel_height_m` spanning
// [z0 - band_below_m, z0 + band_above_m), z0 = the ground under the vehicle
// (the rig's z) when the tile was taken from the pool; points outside the band
// are dropped. A tile is recycled when a point needs a new tile and the pool is
// full: the tile farthest from the vehicle that no point of this frame touched.
//
// Per voxel: point count, frames in which it got points, last such frame, and the
// sum and sum of squares of the points' heights above the voxel floor. Per
// column: frames in which it got points, the last, and the sum over those frames
// of the points expected there on a virtual ground plane (below). A column that
// gets a point is dirty; once per frame the dirty columns are collapsed.
//
// Valid voxels (terrain.outlier_rejection on; off: every voxel with a point):
//  - stereo-error support: count >= support_fraction * sum of E over the frames
//    in which the column got points. The expected count of a cell of edge a at
//    range r seen from height h on a flat ground plane is the cell area over one
//    pixel's ground footprint, (r / fx) (r / fy) (r / h): E = a^2 fx fy h / r^3.
//    Spikes (a few mismatched pixels, or a patch matched wrongly in a few
//    frames) fall short of it; real surfaces give about E every frame (ground)
//    or more (surfaces facing the camera). Summing over the column's frames,
//    not the voxel's, is what rejects a wrong patch that recurs for a few frames.
//  - temporal: invalid when the column was observed more than stale_s after the
//    voxel last was and the voxel was seen in fewer than persist_fraction of the
//    column's frames (a moving object passed; the ground under it is seen since).
//  - seen through: invalid when, in a frame after its last points, the camera
//    saw past it. Each frame, every voxel with points within the frame's
//    points' bounding box and range is projected into the disparity image; over
//    a 5 x 5 sample grid spanning its footprint, when at least
//    see_through_valid_fraction of the samples have a disparity and every one of
//    those is farther than the voxel by more than see_through_sigmas sigma_z
//    (the stereo range error at its depth) plus half the voxel's diagonal, the
//    camera looked through it. This removes what older, farther views put where
//    a closer view now sees free space: the "bridge" a block matcher's smear
//    lays over a ditch from far away (its floor stays hidden at any range, so no
//    closer point ever replaces those), and a moving object at once. Thin stems
//    survive: they leave invalid or equally near pixels in their footprint.
// Collapse: elevation = mean height of the points of the top valid voxel and,
// when valid, the voxel under it (a surface rarely lies within one voxel);
// variance = of the heights of the points of every valid voxel; count = their
// points; bottom = mean height of the lowest valid voxel (the negative-obstacle
// step's far-wall test); observation time = the latest frame of a valid voxel.
//
// Per frame, over the dirty cells' bounding box plus margins (terrain_filter,
// terrain_negative): the age-weighted running-sum filter of elevations, the
// layers (slope, roughness, step height, classes), then the negative-obstacle
// rays from the camera. Only the map's own state is read: results do not depend
// on the thread count (the pixel projection is parallel, accumulation is in
// pixel order).
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/option_binding.hpp"
#include "core/rigid.hpp"
#include "grid/terrain_filter.hpp"
#include "grid/terrain_geometry.hpp"
#include "grid/terrain_layers.hpp"
#include "grid/terrain_negative.hpp"
#include "stereo/range.hpp"

namespace noctua::grid {

struct TerrainOptions {
  double resolution_m = 0.1;    // cell edge
  double voxel_height_m = 0.05; // voxel height within a column
  double band_below_m = 1.0;    // column extent below the tile's ground height z0
  double band_above_m = 1.5;    // column extent above z0
  int tile_cells = 32;          // tile edge in cells
  int pool_tiles = 64;          // tiles allocated up front
  double min_range_m = 0.5;     // points closer to the camera are ignored
  double max_range_m = 12;      // points farther from the camera are ignored
  bool outlier_rejection = true;
  double support_fraction = 0.25;  // of the virtual ground plane's expected count
  double stale_s = 1.0;            // temporal rejection: column seen this much later
  double persist_fraction = 0.5;   // ... and the voxel seen in fewer than this share of its frames
  double see_through_sigmas = 3;   // seen-through rejection: farther by this many sigma_z (+ half a voxel)
  double see_through_valid_fraction = 0.6;  // ... over at least this share of the footprint's samples
  double subpixel_sigma_px = 0.25;          // disparity noise behind sigma_z
  TerrainFilterOptions filter;
  double obstacle_height_m = 0.15;  // positive obstacle: this far above the local minimum, or step
  int obstacle_radius_cells = 5;    // half-width of the local-minimum window
  double max_slope_deg = 35;        // positive obstacle: steeper than this
  NegativeObstacleOptions negative;
  int max_memory_mb = 4096;         // budget of the tile pool and the output window (noctua-grid terrain), MiB

  template <class V>
  void visit(V& v) {
    v("resolution_m", resolution_m, Meta("Cell edge of the terrain map").in("m").range(0.01, 2));
    v("voxel_height_m", voxel_height_m, Meta("Voxel height within a cell's column").in("m").range(0.005, 1));
    v("band_below_m", band_below_m, Meta("Column extent below the ground under the vehicle").in("m").range(0, 50));
    v("band_above_m", band_above_m, Meta("Column extent above the ground under the vehicle").in("m").range(0.01, 50));
    v("tile_cells", tile_cells, Meta("Tile edge in cells").range(4, 512));
    v("pool_tiles", pool_tiles, Meta("Tiles allocated up front (recycled farthest first)").range(1, 100000));
    v("min_range_m", min_range_m, Meta("Points closer to the camera are ignored").in("m").range(0, 1e4));
    v("max_range_m", max_range_m, Meta("Points farther from the camera are ignored").in("m").range(0.1, 1e4));
    v("outlier_rejection", outlier_rejection, Meta("Stereo-error-model and temporal voxel rejection"));
    v("support_fraction", support_fraction,
      Meta("A voxel needs this share of the points a ground plane would give at its range").range(0, 100));
    v("stale_s", stale_s, Meta("Temporal rejection: the column was seen this long after the voxel").in("s").range(0, 1e6));
    v("persist_fraction", persist_fraction,
      Meta("Temporal rejection: ... and the voxel was seen in fewer than this share of the column's frames").range(0, 1));
    v("see_through_sigmas", see_through_sigmas,
      Meta("Seen-through rejection: the camera saw this many range sigmas (plus half a voxel) past the voxel").range(0, 1e3));
    v("see_through_valid_fraction", see_through_valid_fraction,
      Meta("Seen-through rejection: share of the voxel's footprint samples that must have a disparity").range(0.01, 1));
    v("subpixel_sigma_px", subpixel_sigma_px, Meta("Disparity noise (range sigma of the seen-through test)").in("px").range(0, 100));
    v("filter_radius", filter.radius, Meta("Half-width of the elevation filter window in cells (0 = off)").range(0, 32));
    v("age_weighting", filter.age_weighting, Meta("Elevation filter weights by point count and age (off: plain mean)"));
    v("age_half_life_s", filter.age_half_life_s, Meta("Elevation filter: a cell's weight halves with this age").in("s").range(0.001, 1e6));
    v("count_cap", filter.count_cap, Meta("Elevation filter: points at which a cell's count weight saturates").range(1, 1e9));
    v("obstacle_height_m", obstacle_height_m,
      Meta("Positive obstacle: this far above the local minimum or this step to a neighbour").in("m").range(0.001, 100));
    v("obstacle_radius_cells", obstacle_radius_cells, Meta("Half-width of the local-minimum window in cells").range(1, 64));
    v("max_slope_deg", max_slope_deg, Meta("Positive obstacle: slope steeper than this").in("deg").range(0, 90));
    v("negative_min_step_m", negative.min_step_m, Meta("Negative obstacle: smallest bound on the drop").in("m").range(0, 100));
    v("negative_min_gap_m", negative.min_gap_m, Meta("Negative obstacle: shortest unobserved stretch along a ray").in("m").range(0, 100));
    v("negative_min_span_deg", negative.min_span_deg,
      Meta("Negative obstacle: smallest angular width as seen by the camera").in("deg").range(0, 180));
    v("negative_suppress_m", negative.suppress_m,
      Meta("Negative obstacle: no gap starting within this distance behind a positive obstacle on the ray").in("m").range(0, 1e4));
    v("negative_level_tol_m", negative.level_tol_m,
      Meta("Negative obstacle: the cells before and after a gap this close in height are one level (no step-down shadow)").in("m").range(0, 10));
    v("negative_max_blind_fraction", negative.max_blind_fraction,
      Meta("Negative obstacle: a gap whose cells the image shows without disparity for more than this share is a hole, no evidence (1 = off)").range(0, 1));
    v("max_memory_mb", max_memory_mb,
      Meta("Memory budget of the tile pool plus the output window's layers and previews").in("MiB").range(1, 1 << 20));
  }
  // Every violation "<prefix><key> = <value>: <why>" (ranges above, min < max
  // range, band a whole number of voxels up to 4096, terrain_pool_bytes within
  // max_memory_mb).
  std::vector<std::string> violations(const std::string& prefix = "terrain.") const;
};

// Bytes of the tile pool TerrainMap allocates up front: per cell of each tile,
// 24 B per voxel of its column and 64 B for the cell.
double terrain_pool_bytes(const TerrainOptions& options);

struct TerrainFrameStats {
  size_t points = 0;         // valid pixels within the range limits
  size_t out_of_band = 0;    // points above or below their column
  size_t dropped_pool = 0;   // points whose tile could not be had (pool busy this frame)
  size_t dirty_cells = 0;    // columns collapsed
  size_t tiles_in_use = 0, tiles_recycled = 0;
  size_t negative_cells = 0;  // cells of the frame's accepted negative-obstacle gaps
  size_t seen_through = 0;    // voxels the camera saw past (seen-through rejection)
};

class TerrainMap {
 public:
  // Throws a usage Error listing every violation of `options`.
  explicit TerrainMap(const TerrainOptions& options);

  const TerrainOptions& options() const { return opt_; }

  // Integrates one left-view disparity (CV_32FC1, NaN = none) with the camera
  // model `cam` taken from `world_from_camera` (camera x right, y down, z
  // forward) at time `t_s` (seconds, non-decreasing), the vehicle's ground height
  // under it being `ground_z` (map z). Then updates the layers of the cells it
  // touched. Uses the calling TBB arena's threads.
  TerrainFrameStats insert_disparity(const cv::Mat& disparity, const stereo::StereoGeometry& cam,
                                     const Rigid& world_from_camera, double ground_z, double t_s);

  // The layers over `window` (its resolution must be the map's; cells are read at
  // their centres). Age is relative to the last inserted frame.
  TerrainLayers layers(const CellWindow& window) const;

  // Bounding window of every cell with a known elevation (cols = rows = 0 when none).
  CellWindow known_extent() const;

 private:
  struct Voxel {
    uint32_t n = 0, frames = 0, last_frame = 0;
    uint32_t seen_through = 0;  // last frame in which the camera saw past it (0: never)
    float sz = 0, szz = 0;  // heights above the voxel floor
  };
  struct Cell {
    uint32_t frames = 0, last_frame = 0;
    float expected = 0;  // sum over observed frames of the ground-plane expected count
    float elev = NAN, var = NAN, count = 0, bottom = NAN;  // bottom: mean height of the lowest valid voxel
    int32_t obs_frame = -1;  // latest frame of a valid voxel
    int16_t iz_lo = INT16_MAX, iz_hi = -1;  // the voxels that ever got points lie in [iz_lo, iz_hi]
    float filtered = NAN, slope = NAN, rough = NAN, step = NAN, neg_step = NAN;
    uint8_t cls = 0;
  };
  struct Tile {
    int tx = 0, ty = 0;
    double z0 = 0;
    bool used = false;
    uint32_t touched_frame = 0;
    std::vector<Voxel> vox;  // cell-major: (cell, iz)
    std::vector<Cell> cells;
  };
  static int64_t key(int tx, int ty) { return (int64_t(tx) << 32) ^ int64_t(uint32_t(ty)); }
  // The pool index of tile (tx, ty), taken from the pool (z0 = ground_z) when
  // new; -1 when every tile is in use by this frame.
  int tile_for(int tx, int ty, double ground_z, TerrainFrameStats& st);
  const Cell* cell_at(int ix, int iy) const;
  Cell* cell_at(int ix, int iy);
  void collapse(Tile& tile, int c, const cv::Vec3d& cam_pos);
  // Marks the voxels within `cells` (global cells) that this frame's camera saw
  // past (see above) and appends their columns to dirty_ when not there yet.
  // Returns how many it marked.
  size_t see_through(const cv::Rect& cells, const cv::Mat& disparity, const stereo::StereoGeometry& cam,
                     const Rigid& world_from_camera);
  void update_region(const cv::Rect& dirty, const cv::Vec3d& cam_pos, const Rigid& world_from_camera,
                     const stereo::StereoGeometry& cam, const cv::Mat& disparity, TerrainFrameStats& st);
  double frame_time(int32_t frame) const { return times_[size_t(frame)]; }

  TerrainOptions opt_;
  int nz_ = 0;
  std::vector<Tile> pool_;
  std::unordered_map<int64_t, int> index_;
  std::vector<double> times_;  // time of frame k (frames are numbered from 1; [0] unused)
  uint32_t frame_ = 0;
  double fx_fy_ = 0;  // of the current frame's camera
  cv::Vec2d vehicle_{0, 0};
  std::vector<cv::Vec4f> points_;                 // per pixel: map x, y, z, valid
  std::vector<cv::Vec2i> row_span_;               // per image row: first and last column with a point
  std::vector<std::pair<int, int>> dirty_;        // (tile, cell) collapsed this frame
  std::vector<std::vector<std::pair<int, int>>> seen_;  // per cell row: columns only seen through
  std::vector<size_t> seen_count_;                      // per cell row: voxels marked
  // Dense per-frame window buffers (reused: no page faults per frame).
  cv::Mat view(int buffer, cv::Size size, int type);  // a header over grow-only buffer `buffer`
  std::vector<std::vector<double>> bufs_;
  cv::Mat raw_, count_, age_, filtered_, slope_, rough_, step_, cls_, local_min_, frame_neg_, bottom_, cell_view_, lowest_;
  TerrainFilterScratch filter_scratch_;
  NegativeScratch negative_scratch_;
};

}  // namespace noctua::grid
