#include "synth/world.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "synth/noise.hpp"
#include "synth/primitives.hpp"

namespace noctua::synth {

namespace {

Pose translation(const Vec3& t) {
  Pose p = Pose::Identity();
  p.translation() = t;
  return p;
}
Pose rotation(const Eigen::Matrix3d& r) {
  Pose p = Pose::Identity();
  p.linear() = r;
  return p;
}

// Local bounds of a primitive (before posing).
void local_bounds(int kind, const Vec3& dims, Vec3& lo, Vec3& hi) {
  if (kind == 0) lo = Vec3(-dims.x(), -dims.y(), 0), hi = Vec3(dims.x(), dims.y(), dims.z());
  else if (kind == 1) lo = Vec3(-dims.x(), -dims.x(), 0), hi = Vec3(dims.x(), dims.x(), dims.y());
  else lo = -dims, hi = dims;
}

}  // namespace

void World::add_part(Instance& inst, Primitive::Kind kind, const Pose& object_from_local, const Vec3& dims,
                     int material) {
  const double inf = std::numeric_limits<double>::infinity();
  Primitive p{kind, inst.world_from_object * object_from_local, {}, dims, material, Vec3::Constant(inf), Vec3::Constant(-inf)};
  p.local_from_world = p.world_from_local.inverse();
  Vec3 lo, hi;
  local_bounds(static_cast<int>(kind), dims, lo, hi);
  for (int c = 0; c < 8; ++c) {
    Vec3 corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
    Vec3 w = p.world_from_local * corner;
    p.lo = p.lo.cwiseMin(w), p.hi = p.hi.cwiseMax(w);
  }
  inst.lo = inst.lo.cwiseMin(p.lo), inst.hi = inst.hi.cwiseMax(p.hi);
  inst.parts.push_back(p);
}

World::World(const Scene& scene, const TerrainModel& terrain, double time, const BoardTextures* boards)
    : scene_(scene), terrain_(terrain) {
  const double inf = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < scene.objects.size(); ++k) {
    const Object& ob = scene.objects[k];
    Instance inst;
    inst.id = object_id(k);
    inst.lo = Vec3::Constant(inf), inst.hi = Vec3::Constant(-inf);
    // Textures are evaluated in object coordinates; the offset keeps two objects of
    // one material from looking identical.
    uint64_t h = hash_combine(scene.seed, k);
    inst.texture_offset = Vec3(unit_from_hash(mix64(h)), unit_from_hash(mix64(h + 1)), unit_from_hash(mix64(h + 2))) * 100.0;
    Pose traj = ob.trajectory ? pose_at(*ob.trajectory, time) : translation(ob.position);
    Vec3 base = traj.translation();
    if (ob.trajectory) base += ob.position;  // a moving object's position offsets its path
    if (ob.on_ground) base.z() += terrain.height(base.x(), base.y());
    // Resting shapes: the local origin is the centre, lifted so that only `embed` is buried.
    double lift = ob.type == "rock" ? ob.size.z() * (1 - 2 * ob.embed) : ob.type == "log" ? ob.radius * (1 - 2 * ob.embed) : 0;
    inst.world_from_object = translation(base + Vec3(0, 0, lift)) * rotation(traj.linear()) *
                             rotation(rotation_rpy(ob.rotation.x(), ob.rotation.y(), ob.rotation.z()));
    using K = Primitive::Kind;
    if (ob.type == "box") {
      add_part(inst, K::kBox, Pose::Identity(), Vec3(ob.size.x() / 2, ob.size.y() / 2, ob.size.z()), ob.material);
    } else if (ob.type == "cylinder") {
      add_part(inst, K::kCylinder, Pose::Identity(), Vec3(ob.radius, ob.height, 0), ob.material);
    } else if (ob.type == "rock") {
      add_part(inst, K::kEllipsoid, Pose::Identity(), ob.size, ob.material);
    } else if (ob.type == "log") {
      // Lying along local x: the cylinder's axis turned from z to x, centred on its length.
      Pose axis = rotation(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix()) *
                  translation(Vec3(0, 0, -ob.height / 2));
      add_part(inst, K::kCylinder, axis, Vec3(ob.radius, ob.height, 0), ob.material);
    } else if (ob.type == "board") {
      // Centred on the object origin; the printed face at local x = +thickness / 2.
      const BoardSpec& b = *ob.board;
      add_part(inst, K::kBox, translation(Vec3(0, 0, -b.height_m() / 2)),
               Vec3(ob.size.x() / 2, b.width_m() / 2, b.height_m()), ob.material);
      if (!boards || k >= boards->size() || !(*boards)[k])
        throw std::logic_error("World: board textures missing for object " + ob.name);
      inst.board = (*boards)[k].get(), inst.board_spec = &b;
    } else if (ob.type == "sign") {
      const Vec3& s = ob.size;  // thickness, width, height
      add_part(inst, K::kBox, translation(Vec3(0, 0, ob.height)), Vec3(s.x() / 2, s.y() / 2, s.z()), ob.material);
      if (ob.radius > 0)
        add_part(inst, K::kCylinder, translation(Vec3(-(s.x() / 2 + ob.radius), 0, 0)),
                 Vec3(ob.radius, ob.height + s.z(), 0), ob.pole_material);
    } else {  // sparse: seeded stems, each standing on the terrain under its own base
      Pose inv = inst.world_from_object.inverse();
      for (int i = 0; i < ob.count; ++i) {
        uint64_t sh = hash_combine(ob.seed, static_cast<uint64_t>(i));
        double r = ob.spread_m * std::sqrt(unit_from_hash(mix64(sh))), a = 2 * M_PI * unit_from_hash(mix64(sh + 1));
        double height = ob.size.x() + (ob.size.y() - ob.size.x()) * unit_from_hash(mix64(sh + 2));
        double tilt = ob.size.z() * unit_from_hash(mix64(sh + 3)), tilt_dir = 2 * M_PI * unit_from_hash(mix64(sh + 4));
        Vec3 foot_w = inst.world_from_object * Vec3(r * std::cos(a), r * std::sin(a), 0);
        // Sunk 2 cm into the ground so that roughness never leaves a gap under a stem.
        foot_w.z() = terrain.height(foot_w.x(), foot_w.y()) - 0.02;
        Vec3 axis(std::sin(tilt) * std::cos(tilt_dir), std::sin(tilt) * std::sin(tilt_dir), std::cos(tilt));
        Eigen::Matrix3d rot = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), inv.linear() * axis).toRotationMatrix();
        add_part(inst, K::kCylinder, translation(inv * foot_w) * rotation(rot), Vec3(ob.radius, height + 0.02, 0),
                 ob.material);
      }
    }
    instances_.push_back(std::move(inst));
  }
}

std::optional<Hit> World::intersect_objects(const Vec3& o, const Vec3& d, double t_min, double t_max, bool any) const {
  std::optional<Hit> best;
  const Instance* best_inst = nullptr;
  const Primitive* best_part = nullptr;
  Vec3 best_normal_local;
  Vec3 inv_d = d.cwiseInverse();
  double limit = t_max;
  for (const auto& inst : instances_) {
    double a = t_min, b = limit;
    if (!ray_aabb(o, inv_d, inst.lo, inst.hi, a, b)) continue;
    for (const auto& p : inst.parts) {
      double pa = t_min, pb = limit;
      if (inst.parts.size() > 1 && !ray_aabb(o, inv_d, p.lo, p.hi, pa, pb)) continue;
      Vec3 lo = p.local_from_world * o, ld = p.local_from_world.linear() * d;
      std::optional<LocalHit> h;
      switch (p.kind) {
        case Primitive::Kind::kBox: h = intersect_box(lo, ld, p.dims, t_min, limit); break;
        case Primitive::Kind::kCylinder: h = intersect_cylinder(lo, ld, p.dims.x(), p.dims.y(), t_min, limit); break;
        case Primitive::Kind::kEllipsoid: h = intersect_ellipsoid(lo, ld, p.dims, t_min, limit); break;
      }
      if (!h) continue;
      limit = h->t;
      best = Hit{};
      best->t = h->t;
      best_inst = &inst, best_part = &p, best_normal_local = h->normal;
      if (any) return best;
    }
  }
  if (!best) return best;
  best->point = o + best->t * d;
  best->normal = (best_part->world_from_local.linear() * best_normal_local).normalized();
  if (best->normal.dot(d) > 0) best->normal = -best->normal;  // seen from inside (thin shells)
  best->id = best_inst->id;
  best->material = best_part->material;
  best->texture_point = best_inst->world_from_object.inverse() * best->point + best_inst->texture_offset;
  if (best_inst->board && best_normal_local.x() > 0.5) {
    // Viewed from the front (looking along local -x, z up) the face's right is local +y.
    Vec3 l = best_part->local_from_world * best->point;
    best->board = best_inst->board, best->board_spec = best_inst->board_spec;
    best->board_uv = Vec2(l.y() + best_inst->board_spec->width_m() / 2, best_inst->board_spec->height_m() - l.z());
  }
  return best;
}

std::optional<Hit> World::intersect(const Vec3& o, const Vec3& d, double t_min, double t_max) const {
  std::optional<Hit> best = intersect_objects(o, d, t_min, t_max, false);
  double limit = best ? best->t : t_max;
  if (auto th = terrain_.intersect(o, d, t_min, limit)) {
    Hit h;
    h.t = th->t;
    h.point = o + th->t * d;
    h.normal = th->normal;
    h.id = kTerrainId;
    h.material = scene_.terrain.material;
    // Terrain texture frame: local x and z span the ground, so patterns lie on it.
    h.texture_point = Vec3(h.point.x(), h.point.z(), h.point.y());
    best = h;
  }
  return best;
}

bool World::blocked(const Vec3& o, const Vec3& d, double t_min, double t_max) const {
  return intersect_objects(o, d, t_min, t_max, true).has_value() || terrain_.intersect(o, d, t_min, t_max).has_value();
}

}  // namespace noctua::synth
