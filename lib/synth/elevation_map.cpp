#include "synth/elevation_map.hpp"

#include <cmath>
#include <limits>

#include "core/parallel.hpp"
#include "synth/world.hpp"

namespace noctua::synth {

ElevationMap elevation_map(const Scene& scene, const TerrainModel& terrain) {
  Scene statics = scene;
  statics.objects.clear();
  for (const auto& ob : scene.objects)
    if (!ob.trajectory) statics.objects.push_back(ob);
  const BoardTextures boards = board_textures(statics);
  World world(statics, terrain, scene.start_s, &boards);
  const Grid& g = scene.grid;
  const int cols = static_cast<int>(std::ceil(g.size_m.x() / g.resolution_m - 1e-9));
  const int rows = static_cast<int>(std::ceil(g.size_m.y() / g.resolution_m - 1e-9));
  ElevationMap m{cv::Mat(rows, cols, CV_32F), cv::Mat(rows, cols, CV_8U)};
  const int k = g.samples_per_cell;
  const double top = 1e4;  // rays start above anything a scene holds
  const Vec3 down(0, 0, -1);
  parallel_for_each_index(static_cast<size_t>(rows), [&](size_t row) {
    int r = static_cast<int>(row);
    for (int c = 0; c < cols; ++c) {
      double best = -std::numeric_limits<double>::infinity(), tmin = 1e300, tmax = -1e300;
      bool any = false, positive = false, sparse = false, negative = false;
      for (int s = 0; s < k * k; ++s) {
        double x = g.origin.x() + (c + (s % k + 0.5) / k) * g.resolution_m;
        double y = g.origin.y() + (r + (s / k + 0.5) / k) * g.resolution_m;
        if (terrain.enabled() && terrain.inside(x, y)) negative = negative || terrain.in_ditch(x, y, g.obstacle_height_m);
        // A vertical ray meets the terrain at its height: no marching needed.
        auto hit = world.intersect_objects(Vec3(x, y, top), down, 0, 2 * top, false);
        bool on_terrain = terrain.enabled() && terrain.inside(x, y);
        if (on_terrain) best = std::max(best, terrain.height(x, y)), any = true;
        if (!hit) continue;
        any = true;
        best = std::max(best, hit->point.z());
        if (hit->id >= object_id(0)) {
          const Object& ob = statics.objects[static_cast<size_t>(hit->id - object_id(0))];
          double ground = on_terrain ? terrain.height(x, y) : -1e300;
          if (ob.cls == SurfaceClass::kSparseVegetation) sparse = true;
          else if (ob.cls == SurfaceClass::kPositive && hit->point.z() - ground > g.obstacle_height_m) positive = true;
          else if (ob.cls == SurfaceClass::kNegative) negative = true;
        }
      }
      // The terrain's height span over the closed cell: a (k+1) x (k+1) lattice that
      // includes the cell's border, so a step edge lying exactly on a cell boundary
      // still marks the cell on its low side.
      for (int j = 0; j < (k + 1) * (k + 1); ++j) {
        double x = g.origin.x() + (c + double(j % (k + 1)) / k) * g.resolution_m;
        double y = g.origin.y() + (r + double(j / (k + 1)) / k) * g.resolution_m;
        if (!terrain.enabled() || !terrain.inside(x, y)) continue;
        double h = terrain.height(x, y);
        tmin = std::min(tmin, h), tmax = std::max(tmax, h);
      }
      SurfaceClass cls = !any                                ? SurfaceClass::kUnknown
                         : positive                            ? SurfaceClass::kPositive
                         : sparse                              ? SurfaceClass::kSparseVegetation
                         : negative                            ? SurfaceClass::kNegative
                         : tmax - tmin > g.obstacle_height_m   ? SurfaceClass::kPositive
                                                               : SurfaceClass::kGround;
      m.elevation.at<float>(r, c) = any ? static_cast<float>(best) : std::numeric_limits<float>::quiet_NaN();
      m.classes.at<uint8_t>(r, c) = static_cast<uint8_t>(cls);
    }
  });
  return m;
}

}  // namespace noctua::synth
