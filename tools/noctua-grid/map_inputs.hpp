#pragma once
// What noctua-grid's subcommands share: required options, reading a frame's
// disparity with its camera model, and the --resume / --overwrite check of a
// map directory.
#include <opencv2/core.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "app/io_overlap.hpp"
#include "core/option_set.hpp"
#include "stereo/range.hpp"

namespace noctua::grid_tool {

// The disparity at `path` (float, NaN invalid) and its camera model from the
// sidecar's `camera` block (values for this image, any pyramid level). A missing
// file or block, or a camera of another size, is a usage Error naming the file.
std::pair<cv::Mat, stereo::StereoGeometry> read_disparity_with_camera(const std::string& stage,
                                                                      const std::string& path);

// The usage problems of a subcommand's required options: "<key> = "": required
// (--<key>)" for each of `keys` left empty, and, when `one_output` names what the
// run makes (e.g. "one map integrates every frame"), a --shard other than 0/1.
std::vector<std::string> missing_required(const OptionSet& o, const std::vector<std::string>& keys,
                                          const std::string& one_output = "");

// What a map run reads (manifest, --poses, the --input directory, each frame's
// disparity and, for the vegetation step, left image) and writes
// (`files` in the map directory `out`), for Tool::check_io.
app::IoPlan map_plan(const OptionSet& o, const std::string& out, const std::vector<std::string>& files);

// The "files" block of map.json: io::file_block of each of `files` in `out` but
// map.json itself, which is written last and so commits the map as one unit.
nlohmann::json map_files_block(const std::string& out, const std::vector<std::string>& files);

// Before a map run: true when --resume finds the map in `out` current (map.json
// records the options hash `hash` and, in its "files" block, the exact bytes of
// every other one of `files`, so a file replaced by a run killed before its
// map.json is never kept); the caller then reports the skip. Otherwise, without
// --overwrite, an existing output is a usage Error naming it; returns false.
bool map_is_current_or_writable(const std::string& stage, bool resume, bool overwrite, const std::string& out,
                                const std::vector<std::string>& files, const std::string& hash);

}  // namespace noctua::grid_tool
