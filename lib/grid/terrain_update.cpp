#include "grid/terrain_update.hpp"

#include <chrono>
#include <exception>

#include "core/error.hpp"
#include "core/parallel.hpp"

namespace noctua::grid {

TerrainFrameStats update_terrain_frame(TerrainMap& map, const cv::Mat& disparity, const stereo::StereoGeometry& camera,
                                       const Rigid& world_from_camera, double ground_z, double t_s,
                                       const VegetationStep& veg, TerrainUpdateTimes* times) {
  const bool vegetation = !veg.left.empty();
  if (vegetation && (!veg.texture || !veg.labels || !veg.counts))
    throw_usage("vegetation", "", "step", "buffers", "texture, labels and counts must be given with a left image");
  using clock = std::chrono::steady_clock;
  TerrainFrameStats st;
  TerrainUpdateTimes tm;
  // A task's exception is kept and rethrown here (the terrain step's first).
  std::exception_ptr err[2];
  parallel_for_each_index(vegetation ? 2 : 1, [&](size_t i) {
    const auto a = clock::now();
    try {
      if (i == 0) {
        st = map.insert_disparity(disparity, camera, world_from_camera, ground_z, t_s);
      } else {
        label_vegetation_pixels(veg.left, veg.full_scale, disparity, camera, veg.options, *veg.texture, *veg.labels);
        accumulate_vegetation(*veg.labels, disparity, camera, world_from_camera, *veg.counts);
      }
    } catch (...) {
      err[i] = std::current_exception();
    }
    (i == 0 ? tm.terrain_ms : tm.vegetation_ms) = std::chrono::duration<double, std::milli>(clock::now() - a).count();
  });
  for (const auto& e : err)
    if (e) std::rethrow_exception(e);
  if (times) *times = tm;
  return st;
}

}  // namespace noctua::grid
