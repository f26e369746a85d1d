#include "synth/scene.hpp"

#include <cmath>
#include <map>

#include "core/error.hpp"
#include "core/option_set.hpp"
#include "io/object_reader.hpp"

namespace noctua::synth {
using io::ObjectReader;
using io::between;
using io::non_negative;
using io::positive;
using nlohmann::json;

const char* class_name(SurfaceClass c) {
  switch (c) {
    case SurfaceClass::kUnknown: return "unknown";
    case SurfaceClass::kGround: return "ground";
    case SurfaceClass::kPositive: return "positive_obstacle";
    case SurfaceClass::kNegative: return "negative_obstacle";
    case SurfaceClass::kSparseVegetation: return "sparse_vegetation";
  }
  return "unknown";
}

namespace {

constexpr double kDeg = M_PI / 180.0;

// Stable per-name seed, so that adding a material does not change the others' textures.
uint64_t name_seed(const std::string& s, uint64_t seed) {
  uint64_t h = 1469598103934665603ull ^ seed;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

TextureSpec parse_texture(ObjectReader r, uint64_t def_seed) {
  TextureSpec t;
  t.pattern = r.text("pattern", t.pattern, {"noise", "stripes", "checker"});
  t.contrast = r.number("contrast", t.contrast, between(0, 1));
  t.scale_m = r.number("scale_m", t.scale_m, positive());
  t.octaves = r.integer("octaves", t.octaves, between(1, 8));
  t.period_m = r.number("period_m", t.period_m, positive());
  t.pattern_weight = r.number("pattern_weight", t.pattern == "noise" ? 0.0 : t.pattern_weight, between(0, 1));
  t.seed = static_cast<uint64_t>(r.integer("seed", static_cast<int>(def_seed & 0x7fffffff), non_negative()));
  r.finish();
  return t;
}

Material parse_material(ObjectReader r, const std::string& name, uint64_t scene_seed) {
  Material m;
  m.name = name;
  m.albedo = r.number("albedo", m.albedo, between(0, 1));
  m.nir_reflectance = r.number("nir_reflectance", m.nir_reflectance, between(0, 1));
  m.temperature_c = r.number("temperature_c", m.temperature_c, between(-100, 1000));
  m.temperature_variation_c = r.number("temperature_variation_c", m.temperature_variation_c, between(0, 100));
  m.emissivity = r.number("emissivity", m.emissivity, {0.0, 1.0, true});
  m.texture = parse_texture(r.object("texture"), name_seed(name, scene_seed));
  r.finish();
  return m;
}

class MaterialTable {
 public:
  explicit MaterialTable(uint64_t seed) : seed_(seed) {
    list_.push_back(Material{});
    list_.back().name = "default";
    index_["default"] = 0;
  }
  void define(ObjectReader r, const std::string& name) {
    index_[name] = static_cast<int>(list_.size());
    list_.push_back(parse_material(std::move(r), name, seed_));
  }
  // A material key holds a name or an inline object; absent means "default".
  int resolve(ObjectReader& owner, const std::string& key) {
    const json* v = owner.raw(key);
    if (!v) return 0;
    if (v->is_string()) {
      auto it = index_.find(v->get<std::string>());
      if (it != index_.end()) return it->second;
      std::vector<std::string> names;
      for (auto& [n, i] : index_) names.push_back(n);
      std::string near = nearest_name(v->get<std::string>(), names);
      owner.fail(key, *v, "no such material" + (near.empty() ? std::string() : " (did you mean " + near + "?)"));
    }
    std::string name = owner.key_path(key);
    list_.push_back(parse_material(ObjectReader(*v, owner.file(), name), name, seed_));
    return static_cast<int>(list_.size()) - 1;
  }
  std::vector<Material> take() { return std::move(list_); }

 private:
  uint64_t seed_;
  std::vector<Material> list_;
  std::map<std::string, int> index_;
};

Vec2 ordered_range(ObjectReader& r, const std::string& key, Vec2 def) {
  Vec2 v = r.vec2(key, def);
  if (!(v[0] < v[1])) r.fail(key, json::array({v[0], v[1]}), "expected [min, max] with min < max");
  return v;
}

Trajectory parse_trajectory(ObjectReader r) {
  Trajectory t;
  t.type = r.text("type", "static", {"static", "constant_velocity", "waypoints"});
  if (t.type == "waypoints") {
    auto points = r.objects("waypoints", true);
    if (points.empty()) r.fail("waypoints", json::array(), "needs at least one waypoint");
    for (auto& p : points) {
      Waypoint w;
      w.t = p.required_number("t");
      if (!t.waypoints.empty() && !(w.t > t.waypoints.back().t))
        p.fail("t", w.t, "waypoint times must increase");
      w.position = p.required_vec3("position");
      if (p.has("yaw_deg")) w.yaw = p.number("yaw_deg", 0) * kDeg;
      w.pitch = p.number("pitch_deg", 0, between(-90, 90)) * kDeg;
      w.roll = p.number("roll_deg", 0, between(-90, 90)) * kDeg;
      p.finish();
      t.waypoints.push_back(w);
    }
  } else {
    t.start = r.vec3("start", t.start);
    t.heading = r.number("heading_deg", 0) * kDeg;
    t.pitch = r.number("pitch_deg", 0, between(-90, 90)) * kDeg;
    t.roll = r.number("roll_deg", 0, between(-90, 90)) * kDeg;
    if (t.type == "constant_velocity") {
      t.speed_mps = r.number("speed_mps", 0, between(-1000, 1000));
      t.climb_mps = r.number("climb_mps", 0, between(-1000, 1000));
    }
  }
  r.finish();
  return t;
}

Terrain parse_terrain(ObjectReader r, MaterialTable& mats) {
  Terrain t;
  t.enabled = r.boolean("enabled", true);
  t.height_m = r.number("height_m", 0);
  t.gradient = r.vec2("gradient", t.gradient, between(-2, 2));
  t.roughness_m = r.number("roughness_m", 0, between(0, 10));
  t.roughness_scale_m = r.number("roughness_scale_m", t.roughness_scale_m, positive());
  t.roughness_octaves = r.integer("roughness_octaves", t.roughness_octaves, between(1, 8));
  t.roughness_seed = static_cast<uint64_t>(r.integer("roughness_seed", 1, non_negative()));
  t.x_range = ordered_range(r, "x_range", t.x_range);
  t.y_range = ordered_range(r, "y_range", t.y_range);
  t.material = mats.resolve(r, "material");
  for (auto& f : r.objects("features")) {
    TerrainFeature tf;
    std::string type = f.required_text("type", {"step", "ditch", "ramp"});
    tf.type = type == "step" ? TerrainFeature::Type::kStep
              : type == "ditch" ? TerrainFeature::Type::kDitch
                                : TerrainFeature::Type::kRamp;
    tf.center = f.required_vec2("center");
    tf.yaw = f.number("yaw_deg", 0) * kDeg;
    tf.length = f.required_number("length", positive());
    tf.width = f.required_number("width", positive());
    tf.height = tf.type == TerrainFeature::Type::kDitch ? f.required_number("depth", positive())
                                                        : f.required_number("height", positive());
    f.finish();
    t.features.push_back(tf);
  }
  r.finish();
  return t;
}

// The pattern keys are noctua-calibrate's target.* (calib::TargetSpec), checked by
// its own rules and reported with this file's key path.
BoardSpec parse_board(ObjectReader& r) {
  BoardSpec b;
  ObjectReader t = r.object("target");
  if (!t.has("type")) t.missing("type");
  b.target.type = t.required_text("type", calib::target_types());
  b.target.cols = t.integer("cols", b.target.cols, between(2, 200));
  b.target.rows = t.integer("rows", b.target.rows, between(2, 200));
  b.target.square_m = t.number("square_m", b.target.square_m, between(1e-3, 2));
  if (b.target.type == "charuco") {
    b.target.marker_m = t.number("marker_m", 0, non_negative());
    b.target.dictionary = t.text("dictionary", b.target.dictionary, calib::charuco_dictionaries());
  }
  t.finish();
  for (const auto& v : b.target.violations()) {
    std::string key = v.substr(7, v.find(' ') - 7);  // "target.<key> = ..."
    t.fail(key, v.substr(v.find(" = ") + 3, v.find(": ") - v.find(" = ") - 3), v.substr(v.find(": ") + 2));
  }
  const double s = b.target.square_m;
  if (b.target.type == "charuco" && r.has("margin_m"))
    r.fail("margin_m", *r.raw("margin_m"), "a charuco board always has a one-square margin");
  b.margin_m = b.target.type == "charuco" ? s : r.number("margin_m", s, non_negative());
  if (b.target.type == "circles" || b.target.type == "acircles") {
    // acircles: neighbouring dots are 0.71 square_m apart, so smaller dots by default.
    double def = b.target.type == "circles" ? 0.5 * s : 0.35 * s;
    double limit = b.target.type == "circles" ? s : 0.7 * s;
    b.circle_diameter_m = r.number("circle_diameter_m", def, {0.0, limit, true});
  }
  b.dark_albedo = r.number("dark_albedo", b.dark_albedo, between(0, 1));
  b.light_albedo = r.number("light_albedo", b.light_albedo, between(0, 1));
  b.dark_nir_reflectance = r.number("dark_nir_reflectance", b.dark_nir_reflectance, between(0, 1));
  b.light_nir_reflectance = r.number("light_nir_reflectance", b.light_nir_reflectance, between(0, 1));
  b.dark_emissivity = r.number("dark_emissivity", b.dark_emissivity, {0.0, 1.0, true});
  b.light_emissivity = r.number("light_emissivity", b.light_emissivity, {0.0, 1.0, true});
  if (auto h = r.optional_object("heating")) {
    b.heated = true;
    b.centre_c = h->number("centre_c", b.centre_c, between(-100, 1000));
    b.edge_c = h->number("edge_c", b.edge_c, between(-100, 1000));
    b.radius_m = h->number("radius_m", b.radius_m, positive());
    b.hot_offset_m = h->vec2("offset_m", b.hot_offset_m);
    h->finish();
  }
  return b;
}

// A list of board poses, one per frame (frame i at start_s + i / fps), as a
// waypoint trajectory: frame instants see the poses exactly.
Trajectory poses_trajectory(ObjectReader& r, double start_s, double fps) {
  Trajectory t;
  t.type = "waypoints";
  auto list = r.objects("poses", true);
  if (list.empty()) r.fail("poses", json::array(), "needs at least one pose");
  for (size_t i = 0; i < list.size(); ++i) {
    Waypoint w;
    w.t = start_s + static_cast<double>(i) / fps;
    w.position = list[i].required_vec3("position");
    Vec3 rpy = list[i].vec3("rotation_deg", Vec3::Zero(), between(-360, 360));
    for (int a = 0; a < 2; ++a)
      if (std::abs(rpy[a]) > 90) list[i].fail("rotation_deg", json::array({rpy[0], rpy[1], rpy[2]}), "roll and pitch must be in [-90, 90]");
    w.roll = rpy[0] * kDeg, w.pitch = rpy[1] * kDeg, w.yaw = rpy[2] * kDeg;
    list[i].finish();
    t.waypoints.push_back(w);
  }
  return t;
}

Object parse_object(ObjectReader r, MaterialTable& mats, uint64_t scene_seed, size_t index, double start_s,
                    double fps) {
  Object o;
  o.type = r.required_text("type", {"box", "cylinder", "rock", "log", "sign", "sparse", "board"});
  o.name = r.text("name", o.type + std::to_string(index));
  if (r.has("poses") && (o.type != "board" || r.has("trajectory")))
    r.fail("poses", *r.raw("poses"), o.type != "board" ? "only a board takes poses (others: trajectory)"
                                                       : "give poses or trajectory, not both");
  // A moving object's position is an offset from its path (often zero).
  o.position = r.has("trajectory") || r.has("poses") ? r.vec3("position", Vec3::Zero()) : r.required_vec3("position");
  o.on_ground = r.boolean("on_ground", o.type != "board");
  Vec3 rot = r.vec3("rotation_deg", Vec3::Zero(), between(-360, 360));
  o.rotation = rot * kDeg;
  if (r.has("yaw_deg") && r.has("rotation_deg"))
    r.fail("yaw_deg", *r.raw("yaw_deg"), "give yaw_deg or rotation_deg, not both");
  if (r.has("yaw_deg")) o.rotation.z() = r.number("yaw_deg", 0) * kDeg;
  o.material = mats.resolve(r, "material");
  o.cls = o.type == "sparse" ? SurfaceClass::kSparseVegetation : SurfaceClass::kPositive;
  if (o.type == "box") {
    o.size = r.required_vec3("size", positive());
  } else if (o.type == "cylinder") {
    o.radius = r.required_number("radius", positive());
    o.height = r.required_number("height", positive());
  } else if (o.type == "rock") {
    o.size = r.required_vec3("radii", positive());
    o.embed = r.number("embed", 0.2, between(0, 0.9));
  } else if (o.type == "log") {
    o.radius = r.required_number("radius", positive());
    o.height = r.required_number("length", positive());
    o.embed = r.number("embed", 0.1, between(0, 0.9));
  } else if (o.type == "sign") {
    Vec2 panel = r.required_vec2("panel_m", positive());  // width, height
    o.size = Vec3(r.number("thickness_m", 0.02, positive()), panel[0], panel[1]);
    o.height = r.number("elevation_m", 1.5, non_negative());
    o.radius = r.number("pole_radius", 0.04, non_negative());
    o.pole_material = r.has("pole_material") ? mats.resolve(r, "pole_material") : o.material;
  } else if (o.type == "board") {
    o.board = parse_board(r);
    o.size = Vec3(r.number("thickness_m", 0.01, positive()), 0, 0);
    if (r.has("poses")) o.trajectory = poses_trajectory(r, start_s, fps);
  } else {  // sparse
    if (!r.has("count")) r.missing("count");
    o.count = r.integer("count", 0, between(1, 100000));
    o.radius = r.number("stem_radius", 0.004, positive());
    o.spread_m = r.number("spread_m", 0.5, positive());
    Vec2 h = ordered_range(r, "height_range", {0.2, 0.6});
    if (h[0] <= 0) r.fail("height_range", json::array({h[0], h[1]}), "heights must be > 0");
    o.size = Vec3(h[0], h[1], r.number("max_tilt_deg", 20, between(0, 80)) * kDeg);
    o.seed = static_cast<uint64_t>(r.integer("seed", static_cast<int>((scene_seed + index) & 0x7fffffff), non_negative()));
  }
  std::string cls = r.text("class", class_name(o.cls),
                           {"ground", "positive_obstacle", "negative_obstacle", "sparse_vegetation"});
  for (auto c : {SurfaceClass::kGround, SurfaceClass::kPositive, SurfaceClass::kNegative, SurfaceClass::kSparseVegetation})
    if (cls == class_name(c)) o.cls = c;
  if (auto traj = r.optional_object("trajectory")) o.trajectory = parse_trajectory(std::move(*traj));
  r.finish();
  return o;
}

Sensor parse_sensor(ObjectReader r, const std::string& modality) {
  Sensor s;
  s.modality = modality;
  if (modality == "visible") {
    s.gain = r.number("gain", 1.0, positive());
    s.gamma = r.number("gamma", 1.0, between(0.1, 10));
    s.full_well_e = r.number("full_well_e", s.full_well_e, positive());
    s.read_noise_e = r.number("read_noise_e", s.read_noise_e, non_negative());
  } else if (modality == "nir") {
    s.exposure_s = r.number("exposure_s", s.exposure_s, positive());
    s.saturation = r.number("saturation", s.saturation, positive());
    s.full_well_e = r.number("full_well_e", s.full_well_e, positive());
    s.read_noise_e = r.number("read_noise_e", s.read_noise_e, non_negative());
    s.bits = r.integer("bits", 8, between(8, 12));
    if (s.bits != 8 && s.bits != 10 && s.bits != 12) r.fail("bits", s.bits, "expected 8, 10 or 12");
  } else {
    s.bits = 14;
    s.counts_per_k = r.number("counts_per_k", s.counts_per_k, positive());
    s.reference_c = r.number("reference_c", s.reference_c, between(-100, 1000));
    s.reference_counts = r.integer("reference_counts", s.reference_counts, between(0, 16383));
    s.blur_sigma_px = r.number("blur_sigma_px", s.blur_sigma_px, between(0, 10));
    s.fpn_offset_counts = r.number("fpn_offset_counts", s.fpn_offset_counts, non_negative());
    s.fpn_column_counts = r.number("fpn_column_counts", s.fpn_column_counts, non_negative());
    s.fpn_gain = r.number("fpn_gain", s.fpn_gain, between(0, 0.5));
    s.temporal_noise_counts = r.number("temporal_noise_counts", s.temporal_noise_counts, non_negative());
    s.integration_s = r.number("integration_s", 0, between(0, 1));
    s.motion_samples = r.integer("motion_samples", s.motion_samples, between(2, 32));
  }
  r.finish();
  return s;
}

RawCamera parse_raw_camera(ObjectReader r, const Rig& g) {
  RawCamera c;
  Vec2 f = r.vec2("focal_px", {g.fx, g.fy}, positive());
  Vec2 pp = r.vec2("principal_point", {g.cx, g.cy}, between(-0.5 * g.width, 1.5 * g.width));
  c.fx = f[0], c.fy = f[1], c.cx = pp[0], c.cy = pp[1];
  if (const json* d = r.raw("distortion")) {
    if (!d->is_array() || d->size() != 5)
      r.fail("distortion", *d, "expected [k1, k2, p1, p2, k3] (OpenCV radial-tangential)");
    for (size_t i = 0; i < 5; ++i) {
      if (!(*d)[i].is_number()) r.fail("distortion", *d, "expected numbers");
      c.distortion[i] = (*d)[i].get<double>();
      if (!(std::abs(c.distortion[i]) <= 10)) r.fail("distortion", *d, "coefficients must be in [-10, 10]");
    }
  }
  r.finish();
  return c;
}

RawMode parse_raw(ObjectReader r, const Rig& g) {
  RawMode m;
  m.enabled = true;
  m.left = parse_raw_camera(r.object("left"), g);
  m.right = parse_raw_camera(r.object("right"), g);
  m.right_rotation_error = r.vec3("right_rotation_error_deg", Vec3::Zero(), between(-10, 10)) * kDeg;
  m.right_translation_error = r.vec3("right_translation_error_m", Vec3::Zero(), between(-1, 1));
  if ((Vec3(g.baseline_m, 0, 0) + m.right_translation_error).norm() < 1e-3)
    r.fail("right_translation_error_m", json::array({m.right_translation_error[0], m.right_translation_error[1],
                                                     m.right_translation_error[2]}), "leaves no baseline");
  r.finish();
  return m;
}

Rig parse_rig(ObjectReader r, size_t index) {
  Rig g;
  g.name = r.text("name", "rig" + std::to_string(index));
  if (g.name.empty() || g.name.find_first_of("/\\. ") != std::string::npos)
    r.fail("name", g.name, "a rig name names a directory: letters, digits, '-' and '_' only");
  g.width = r.integer("width", 0, between(1, 16384));
  g.height = r.integer("height", 0, between(1, 16384));
  if (!r.has("width")) r.missing("width");
  if (!r.has("height")) r.missing("height");
  bool px = r.has("focal_px"), mm = r.has("lens_mm") || r.has("pixel_pitch_um");
  if (px == mm) r.fail("focal_px", r.raw("focal_px") ? *r.raw("focal_px") : json("missing"),
                       "give focal_px, or lens_mm with pixel_pitch_um (exactly one of the two)");
  if (px) {
    g.fx = r.required_number("focal_px", positive());
  } else {
    double lens = r.required_number("lens_mm", positive()), pitch = r.required_number("pixel_pitch_um", positive());
    g.fx = lens * 1000.0 / pitch;
  }
  g.fy = g.fx;
  // Pixel centres sit at integer coordinates, so the optical centre of an even-sized
  // sensor is at (w - 1) / 2.
  Vec2 pp = r.vec2("principal_point", {(g.width - 1) / 2.0, (g.height - 1) / 2.0});
  g.cx = pp[0], g.cy = pp[1];
  g.baseline_m = r.required_number("baseline_m", positive());
  g.doffs = r.number("doffs", 0, between(-1000, 1000));
  g.mount = r.vec3("mount_m", g.mount);
  Vec3 ori = r.vec3("mount_rpy_deg", Vec3::Zero(), between(-180, 180)) * kDeg;
  g.mount_roll = ori[0], g.mount_pitch = ori[1], g.mount_yaw = ori[2];
  if (auto raw = r.optional_object("raw")) {
    if (g.doffs != 0) r.fail("doffs", g.doffs, "a raw rig gives each camera its own principal point (raw.right.principal_point)");
    g.raw = parse_raw(std::move(*raw), g);
  }
  std::string modality = r.required_text("modality", {"visible", "nir", "lwir"});
  g.sensor = parse_sensor(r.object("sensor"), modality);
  if (modality != "nir" && r.has("illuminators"))
    r.fail("illuminators", *r.raw("illuminators"), "only a nir rig has illuminators");
  for (auto& l : r.objects("illuminators")) {
    Illuminator led;
    led.position = l.vec3("position_m", led.position);
    led.yaw = l.number("yaw_deg", 0, between(-180, 180)) * kDeg;
    led.pitch = l.number("pitch_deg", 0, between(-90, 90)) * kDeg;
    led.power_w = l.required_number("power_w", positive());
    led.beam_fov = l.required_number("beam_fov_deg", {0.0, 179.0, true}) * kDeg;
    l.finish();
    g.illuminators.push_back(led);
  }
  r.finish();
  return g;
}

}  // namespace

Scene parse_scene(const json& doc, const std::string& file) {
  ObjectReader r(doc, file, "");
  Scene s;
  r.integer("version", 1, between(1, 1));
  s.name = r.text("name", "scene");
  s.seed = static_cast<uint64_t>(r.integer("seed", 1, non_negative()));
  s.max_range_m = r.number("max_range_m", s.max_range_m, positive());
  MaterialTable mats(s.seed);
  if (auto m = r.optional_object("materials")) {
    const json* raw = r.raw("materials");
    for (auto it = raw->begin(); it != raw->end(); ++it) mats.define(m->object(it.key()), it.key());
    m->finish();
  }
  {  // before the objects: a board's poses are per frame
    ObjectReader seq = r.object("sequence");
    s.frames = seq.integer("frames", 1, between(1, 1000000));
    s.fps = seq.number("fps", s.fps, positive());
    s.start_s = seq.number("start_s", 0);
    seq.finish();
  }
  s.terrain = parse_terrain(r.object("terrain"), mats);
  auto objects = r.objects("objects");
  for (size_t i = 0; i < objects.size(); ++i)
    s.objects.push_back(parse_object(std::move(objects[i]), mats, s.seed, i, s.start_s, s.fps));
  {
    ObjectReader sky = r.object("sky");
    s.sky.temperature_c = sky.number("temperature_c", s.sky.temperature_c, between(-270, 1000));
    s.sky.visible = sky.number("visible", s.sky.visible, non_negative());
    s.sky.nir = sky.number("nir", s.sky.nir, non_negative());
    sky.finish();
    ObjectReader light = r.object("light");
    s.light.direction = light.vec3("direction", s.light.direction);
    if (s.light.direction.norm() < 1e-9) light.fail("direction", json::array({0, 0, 0}), "must not be zero");
    s.light.direction.normalize();
    s.light.sun = light.number("sun", s.light.sun, non_negative());
    s.light.ambient = light.number("ambient", s.light.ambient, non_negative());
    s.light.nir_ambient = light.number("nir_ambient", s.light.nir_ambient, non_negative());
    light.finish();
  }
  auto rigs = r.objects("rigs", true);
  if (rigs.empty()) r.fail("rigs", json::array(), "needs at least one rig");
  for (size_t i = 0; i < rigs.size(); ++i) {
    s.rigs.push_back(parse_rig(std::move(rigs[i]), i));
    for (size_t k = 0; k < i; ++k)
      if (s.rigs[k].name == s.rigs[i].name) rigs[i].fail("name", s.rigs[i].name, "duplicate rig name");
  }
  s.trajectory = parse_trajectory(r.object("trajectory"));
  {
    ObjectReader g = r.object("grid");
    s.grid.origin = g.vec2("origin", s.grid.origin);
    s.grid.size_m = g.vec2("size_m", s.grid.size_m, positive());
    s.grid.resolution_m = g.number("resolution_m", s.grid.resolution_m, positive());
    s.grid.samples_per_cell = g.integer("samples_per_cell", s.grid.samples_per_cell, between(1, 8));
    s.grid.obstacle_height_m = g.number("obstacle_height_m", s.grid.obstacle_height_m, positive());
    double cells = std::ceil(s.grid.size_m[0] / s.grid.resolution_m) * std::ceil(s.grid.size_m[1] / s.grid.resolution_m);
    if (cells > 64e6) g.fail("resolution_m", s.grid.resolution_m, "gives more than 64 million cells");
    g.finish();
  }
  r.finish();
  s.materials = mats.take();
  return s;
}

}  // namespace noctua::synth
