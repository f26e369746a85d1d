#pragma once
// What noctua-grid's subcommands share: required options, reading a frame's
// disparity with its camera model, and the --resume / --overwrite check of a
// map directory.
#include <opencv2/core.hpp>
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

// Before a map run: true when --resume finds the map in `out` current (every one
// of `files` exists and map.json records the options hash `hash`); the caller
// then reports the skip. Otherwise, without --overwrite, an existing output is a
// usage Error naming it; returns false.
// What a map run reads (manifest, --poses, the --input directory, each frame's
// disparity and, for the vegetation step, left image) and writes
// (`files` in the map directory `out`), for Tool::check_io.
app::IoPlan map_plan(const OptionSet& o, const std::string& out, const std::vector<std::string>& files);

bool map_is_current_or_writable(const std::string& stage, bool resume, bool overwrite, const std::string& out,
                                const std::vector<std::string>& files, const std::string& hash);

}  // namespace noctua::grid_tool
