#pragma once
// The scene instantiated at one instant: every object posed (moving ones along
// their trajectories, grounded ones on the terrain) and broken into analytic
// primitives, with world-space bounding boxes for early rejection. Ray queries
// return the nearest surface with what shading needs.
#include <optional>
#include <vector>

#include "synth/board.hpp"
#include "synth/scene.hpp"
#include "synth/terrain.hpp"
#include "synth/trajectory.hpp"

namespace noctua::synth {

// Surface ids in object-id images: 0 sky, 1 terrain, 2 + k for scene object k.
inline constexpr int kSkyId = 0;
inline constexpr int kTerrainId = 1;
inline int object_id(size_t object_index) { return static_cast<int>(object_index) + 2; }

struct Hit {
  double t = 0;
  Vec3 point, normal;  // world; the normal faces the ray
  int id = kSkyId;
  int material = 0;
  Vec3 texture_point;  // the point in the surface's texture frame
  // On a calibration board's printed face: its texture and spec, and the face
  // coordinates (u right, v down, metres from the top-left corner; board.hpp).
  const BoardTexture* board = nullptr;
  const BoardSpec* board_spec = nullptr;
  Vec2 board_uv = Vec2::Zero();
};

class World {
 public:
  // `boards` (board_textures(scene)) is needed when the scene has boards.
  World(const Scene& scene, const TerrainModel& terrain, double time, const BoardTextures* boards = nullptr);

  // Nearest surface along origin + t * dir (dir unit) with t in (t_min, t_max).
  std::optional<Hit> intersect(const Vec3& origin, const Vec3& dir, double t_min, double t_max) const;
  // Whether any surface lies along the ray with t in (t_min, t_max).
  bool blocked(const Vec3& origin, const Vec3& dir, double t_min, double t_max) const;

  // Objects only (no terrain); `any` returns the first hit found instead of the nearest.
  std::optional<Hit> intersect_objects(const Vec3& o, const Vec3& d, double t_min, double t_max, bool any) const;

  const Scene& scene() const { return scene_; }
  const TerrainModel& terrain() const { return terrain_; }

 private:
  struct Primitive {
    enum class Kind { kBox, kCylinder, kEllipsoid } kind;
    Pose world_from_local, local_from_world;
    Vec3 dims;  // box: half x, half y, full z; cylinder: radius, height; ellipsoid: radii
    int material;
    Vec3 lo, hi;  // world bounding box
  };
  struct Instance {
    int id;
    Pose world_from_object;
    Vec3 texture_offset;
    Vec3 lo, hi;  // world bounding box of its primitives
    std::vector<Primitive> parts;
    const BoardTexture* board = nullptr;  // boards: the printed face is part 0's local +x face
    const BoardSpec* board_spec = nullptr;
  };
  void add_part(Instance& inst, Primitive::Kind kind, const Pose& object_from_local, const Vec3& dims, int material);

  const Scene& scene_;
  const TerrainModel& terrain_;
  std::vector<Instance> instances_;
};

}  // namespace noctua::synth
