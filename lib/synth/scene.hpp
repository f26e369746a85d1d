#pragma once
// The scene description of noctua-synth: a static world (terrain with features,
// objects, sky, lighting), moving objects, one or more rectified stereo rigs with
// their sensors, the vehicle trajectory, the frame timing and the ground-truth
// grid. parse_scene() validates a JSON document into these structs; every error
// is one line naming the file, the key path and the value. The schema is
// documented key by key in datasets/synth/README.md.
//
// Frames: world x, y horizontal, z up (metres). The rig (vehicle) frame is
// x forward, y left, z up; cameras are x right, y down, z forward.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "calib/target.hpp"

namespace noctua::synth {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

// Procedural texture: seeded fractal value noise mixed with an optional periodic
// pattern. Its value t in [-1, 1] modulates reflectance by (1 + contrast * t).
struct TextureSpec {
  std::string pattern = "noise";  // noise | stripes | checker
  double contrast = 0.3;          // relative amplitude of the reflectance variation, [0, 1]
  double scale_m = 0.4;           // wavelength of the coarsest noise octave, metres
  int octaves = 4;                // noise octaves, each half the wavelength and amplitude
  double period_m = 0.5;          // pattern period along the surface's local x (stripes) and z (checker)
  double pattern_weight = 0.7;    // share of the pattern in the texture; the rest is noise
  uint64_t seed = 1;
};

struct Material {
  std::string name;
  double albedo = 0.3;                   // visible reflectance, [0, 1]
  double nir_reflectance = 0.4;          // NIR reflectance, [0, 1]
  double temperature_c = 10.0;           // LWIR surface temperature, degrees C
  double temperature_variation_c = 0.5;  // LWIR temperature amplitude of the texture, kelvin
  double emissivity = 0.95;              // LWIR emissivity, (0, 1]
  TextureSpec texture;
};

// Ground-truth classes of the elevation grid (values in the class map).
enum class SurfaceClass : uint8_t { kUnknown = 0, kGround = 1, kPositive = 2, kNegative = 3, kSparseVegetation = 4 };
const char* class_name(SurfaceClass c);

// Poses over time: static, constant velocity, or waypoints (linear in position,
// yaw along the path unless given, roll/pitch interpolated).
struct Waypoint {
  double t = 0;                 // seconds
  Vec3 position = Vec3::Zero();
  std::optional<double> yaw;    // radians, counter-clockwise from world x
  double pitch = 0, roll = 0;   // radians; pitch > 0 looks down, roll > 0 leans right
};
struct Trajectory {
  std::string type = "static";  // static | constant_velocity | waypoints
  Vec3 start = Vec3::Zero();    // position at t = 0 (static, constant_velocity)
  double heading = 0;           // yaw, radians
  double speed_mps = 0;         // along the heading
  double climb_mps = 0;         // vertical speed
  double pitch = 0, roll = 0;   // radians (static, constant_velocity)
  std::vector<Waypoint> waypoints;
};

// Terrain height offsets on a rectangle: u along the feature (|u| <= length/2,
// direction yaw), v across (|v| <= width/2). step: +height (a curb is a narrow
// step); ditch: -depth (a wide ditch is a drop-off); ramp: rises linearly from 0 to
// height across v, then drops back vertically at v = +width/2 (a drop-off edge).
struct TerrainFeature {
  enum class Type { kStep, kDitch, kRamp } type = Type::kStep;
  Vec2 center = Vec2::Zero();
  double yaw = 0;       // radians, direction of u
  double length = 1, width = 1;
  double height = 0.1;  // step/ramp rise, or ditch depth (positive), metres
};

struct Terrain {
  bool enabled = true;
  double height_m = 0;                     // ground height at the world origin
  Vec2 gradient = Vec2::Zero();            // slope as dz/dx, dz/dy (metres per metre)
  double roughness_m = 0;                  // amplitude of the seeded height noise
  double roughness_scale_m = 2.0;          // wavelength of its coarsest octave
  int roughness_octaves = 3;
  uint64_t roughness_seed = 1;
  Vec2 x_range{-1e4, 1e4}, y_range{-1e4, 1e4};  // extent; no ground outside it
  int material = 0;                        // index into Scene::materials
  std::vector<TerrainFeature> features;
};

// A calibration board (object type "board"): a thin panel whose front face (local
// +x, like a sign) carries a calibration pattern. The pattern value p is 1 on the
// light parts and 0 on the dark ones; the surface mixes the dark and light
// properties by p. Heated boards (LWIR) get a temperature field with a hot centre.
struct BoardSpec {
  calib::TargetSpec target;       // the same description noctua-calibrate takes (target.*)
  double margin_m = 0;            // light border around the pattern (charuco: always one square)
  double circle_diameter_m = 0;   // circles / acircles: dot diameter
  double dark_albedo = 0.05, light_albedo = 0.85;                  // visible reflectance
  double dark_nir_reflectance = 0.05, light_nir_reflectance = 0.8;  // NIR reflectance
  double dark_emissivity = 0.95, light_emissivity = 0.85;           // LWIR
  bool heated = false;            // LWIR temperature field below instead of the material's
  double centre_c = 40, edge_c = 25;  // temperature at the board centre and far from it
  double radius_m = 0.2;          // Gaussian radius of the hot spot: T = edge + (centre - edge) exp(-r^2 / 2 radius^2)
  Vec2 hot_offset_m = Vec2::Zero();   // hot spot offset from the board centre (u right, v down on the face)
  double width_m() const;         // board extent including the margin
  double height_m() const;
};

struct Object {
  std::string type;      // box | cylinder | rock | log | sign | sparse | board
  std::string name;
  Vec3 position = Vec3::Zero();  // base centre; z is above the terrain when on_ground
  bool on_ground = true;
  Vec3 rotation = Vec3::Zero();  // roll, pitch, yaw (radians), applied after the trajectory's
  // box: full extents (x, y, z); rock: radii; sign: panel thickness, width, height.
  // A sign's face looks along its local +x (yaw_deg turns it), its pole stands behind.
  Vec3 size = Vec3::Ones();
  double radius = 0.3;           // cylinder, log, sign pole (0 = no pole)
  double height = 1.0;           // cylinder height; log length; sign: panel bottom above the base
  double embed = 0;              // rock/log: buried fraction of its height, [0, 0.9]
  // sparse: `count` thin stems (radius `radius`) within `spread_m` of the centre,
  // heights in [size.x, size.y], tilted up to size.z radians; seeded by `seed`.
  int count = 0;
  double spread_m = 0.5;
  uint64_t seed = 1;
  int material = 0;
  int pole_material = 0;         // sign pole
  SurfaceClass cls = SurfaceClass::kPositive;
  std::optional<Trajectory> trajectory;  // moving objects
  std::optional<BoardSpec> board;        // type "board"
};

struct Illuminator {
  Vec3 position = Vec3::Zero();  // rig frame, metres
  double yaw = 0, pitch = 0;     // pointing in the rig frame, radians (pitch > 0 looks down)
  double power_w = 1.0;          // radiant power, watts
  double beam_fov = 0.5;         // full angle at half intensity, radians
};

struct Sensor {
  std::string modality = "visible";  // visible | nir | lwir
  double exposure_s = 0.01;          // nir: integration time
  double gain = 1.0;                 // visible: DN full scale per unit radiance
  double gamma = 1.0;                // visible: output = (gain * L)^(1/gamma)
  double saturation = 1e-3;          // nir: radiant exposure (W s m^-2 sr^-1) at full scale
  double full_well_e = 10000;        // visible, nir: electrons at full scale (shot noise)
  double read_noise_e = 10;          // visible, nir: read noise, electrons
  int bits = 8;                      // nir: 8 (8-bit PNG) or 10/12 (16-bit PNG); visible: 8; lwir: 14
  double counts_per_k = 40;          // lwir responsivity at the reference temperature
  double reference_c = 10;           // lwir: temperature read as reference_counts
  int reference_counts = 8192;
  double blur_sigma_px = 0.6;        // lwir: optical blur (Gaussian sigma)
  double fpn_offset_counts = 20;     // lwir: fixed-pattern offset, per pixel (sigma)
  double fpn_column_counts = 8;      // lwir: fixed-pattern offset, per column (sigma)
  double fpn_gain = 0.01;            // lwir: fixed-pattern relative gain (sigma)
  double temporal_noise_counts = 2;  // lwir: per-frame noise (sigma)
  double integration_s = 0;          // lwir: motion blur time (0 = none)
  int motion_samples = 4;            // lwir: sub-frame renders over integration_s
};

// Raw (unrectified) mode of a rig: each camera has its own pinhole intrinsics and
// OpenCV radial-tangential distortion, and the right camera is displaced from the
// ideal rig (right camera `baseline_m` along the left camera's x, same orientation)
// by a small rotation and translation. In OpenCV's stereo convention
// x_right = R x_left + T with R = Rodrigues(right_rotation_error) and
// T = -R (C + right_translation_error), C = (baseline_m, 0, 0): the right camera's
// centre in the left camera frame is C + right_translation_error.
struct RawCamera {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels, pixel centres at integers
  std::array<double, 5> distortion{};     // k1 k2 p1 p2 k3 (OpenCV order)
};
struct RawMode {
  bool enabled = false;
  RawCamera left, right;
  Vec3 right_rotation_error = Vec3::Zero();     // rotation vector, radians (right_from_ideal_right)
  Vec3 right_translation_error = Vec3::Zero();  // metres, offset of the right camera centre (left camera frame)
};

struct Rig {
  std::string name;
  int width = 640, height = 480;
  double fx = 500, fy = 500, cx = 319.5, cy = 239.5;  // pixels (pixel centres at integers)
  double baseline_m = 0.3;
  double doffs = 0;                 // cx_right - cx_left, pixels
  Vec3 mount = Vec3::Zero();        // left camera centre in the rig frame
  double mount_roll = 0, mount_pitch = 0, mount_yaw = 0;  // radians; pitch > 0 looks down
  Sensor sensor;
  std::vector<Illuminator> illuminators;  // nir
  RawMode raw;                      // raw (unrectified) images and their exact calibration
};

struct Sky {
  double temperature_c = -20;  // LWIR apparent sky temperature (also reflected by surfaces)
  double visible = 0.3;        // visible radiance of the sky
  double nir = 0.0;            // NIR radiance of the sky (night: none)
};
struct Light {
  Vec3 direction{0.3, 0.2, 1.0};  // towards the sun/moon (normalised when parsed)
  double sun = 0.7;               // visible irradiance from that direction
  double ambient = 0.3;           // visible ambient irradiance
  double nir_ambient = 0.0;       // NIR ambient radiance factor (moonlight, sky glow)
};

struct Grid {
  Vec2 origin = Vec2::Zero();      // world x, y of the grid's (0, 0) corner
  Vec2 size_m{20, 20};
  double resolution_m = 0.1;
  int samples_per_cell = 3;        // k x k height samples per cell
  double obstacle_height_m = 0.15; // height step that makes a cell an obstacle
};

struct Scene {
  std::string name;
  uint64_t seed = 1;
  double max_range_m = 300;  // rays beyond it see the sky
  std::vector<Material> materials;
  Terrain terrain;
  std::vector<Object> objects;
  Sky sky;
  Light light;
  std::vector<Rig> rigs;
  Trajectory trajectory;     // world_from_rig over time
  int frames = 1;
  double fps = 10;
  double start_s = 0;
  Grid grid;

  double frame_time(int i) const { return start_s + i / fps; }
};

// Validates `doc` (the scene file's JSON; `file` names it in errors).
Scene parse_scene(const nlohmann::json& doc, const std::string& file);

}  // namespace noctua::synth
