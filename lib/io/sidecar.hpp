#pragma once
// JSON sidecars: every output file F has F.json beside it with the blocks of
// DESIGN.md — provenance, camera, encoding, stats, timings. Downstream tools read
// the camera model from here instead of asking for it again.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace noctua::io {

inline constexpr int kSidecarSchema = 1;

std::string sidecar_path(const std::string& file);  // file + ".json"

// The sidecar of `file` if it exists; malformed JSON throws a usage Error naming it.
std::optional<nlohmann::json> read_sidecar(const std::string& file);
// A pyramid level read from a file: a whole number in [0, kMaxLevel], checked
// before narrowing; usage Error "<source>: <key> = <value>: must be ...".
int checked_level(const nlohmann::json& v, const std::string& source, const std::string& key);

// The sidecar of `file` as read_sidecar, with its top-level "level" (the pyramid
// level a disparity is stored at) checked to be a whole number in [0, kMaxLevel]
// when present: readers then narrow it safely. nullopt without a sidecar.
std::optional<nlohmann::json> read_level_sidecar(const std::string& file);

// Bounds of CameraModel::from_json.
inline constexpr double kMaxCameraSide = 32768;  // px (as the calibration importers)
inline constexpr double kMaxFocalPx = 1e6;       // px: a 1e6 px focal length is a telescope
inline constexpr double kMinBaselineM = 1e-4;    // 0.1 mm
inline constexpr double kMaxBaselineM = 100;     // m
inline constexpr double kMaxLevel = 8;

// Atomic; adds "schema": kSidecarSchema and the "file" block {"bytes", "sha256"} of
// `file`, which must be written (committed) first: image and sidecar then form one
// unit, and a file replaced after its sidecar (a run killed between the two) no
// longer matches it (sidecar_describes). Throws a runtime Error when `file` cannot be read.
void write_sidecar(const std::string& file, nlohmann::json sidecar);

// The "file" block of `file`'s sidecar: {"bytes": size, "sha256": hex digest}.
// Throws a runtime Error naming `file` when it cannot be read.
nlohmann::json file_block(const std::string& file);
// True when `block` is such a block and `file` has exactly that size and sha256 (the
// size is compared first, so most mismatches cost no hashing); false for anything
// else, a missing or unreadable file included.
bool file_matches_block(const nlohmann::json& block, const std::string& file);
// file_matches_block on the sidecar's "file" block; false when it has none (a
// sidecar of an older version).
bool sidecar_describes(const nlohmann::json& sidecar, const std::string& file);

// Pinhole model of a rectified image at a pyramid level (values are for this image).
struct CameraModel {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double baseline_m = 0;  // metres, > 0
  double doffs = 0;       // cx_right - cx_left, pixels (0 after standard rectification)
  int level = 0;          // pyramid level: values are L0 values / 2^level

  nlohmann::json to_json() const;
  // The one place camera values read from a file are bounded. Every field must be
  // finite and plausible:
  //   width, height  whole, [1, kMaxCameraSide]     fx, fy   (0, kMaxFocalPx] px
  //   cx             [-width, 2 width]              cy       [-height, 2 height]
  //   baseline_m     [kMinBaselineM, kMaxBaselineM] doffs    [-width, width] px
  //   level          whole, [0, kMaxLevel]
  // Throws a usage Error "<source>: camera.<key> = <value>: must be in ...".
  static CameraModel from_json(const nlohmann::json& j, const std::string& source);
  double depth_from_disparity(double d) const { return fx * baseline_m / (d + doffs); }
};

}  // namespace noctua::io
