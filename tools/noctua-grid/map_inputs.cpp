#include "map_inputs.hpp"

#include <filesystem>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"
#include "io/manifest.hpp"
#include "io/sidecar.hpp"

namespace fs = std::filesystem;

namespace noctua::grid_tool {

std::pair<cv::Mat, stereo::StereoGeometry> read_disparity_with_camera(const std::string& stage,
                                                                      const std::string& path) {
  if (!io::file_exists(path)) throw_usage(stage, path, "input", path, "not found");
  cv::Mat d = io::read_disparity(path);
  const auto side = io::read_sidecar(path);
  if (!side || !side->contains("camera") || (*side)["camera"].is_null())
    throw_usage(stage, io::sidecar_path(path), "camera", "missing", "the map needs the disparity's camera model");
  const auto c = io::CameraModel::from_json((*side)["camera"], io::sidecar_path(path));
  if (c.width != d.cols || c.height != d.rows)
    throw_usage(stage, io::sidecar_path(path), "camera.width", std::to_string(c.width),
                "camera is " + std::to_string(c.width) + "x" + std::to_string(c.height) + " but the disparity is " +
                    std::to_string(d.cols) + "x" + std::to_string(d.rows));
  return {d, stereo::StereoGeometry{c.fx, c.fy, c.cx, c.cy, c.baseline_m, c.doffs}};
}

std::vector<std::string> missing_required(const OptionSet& o, const std::vector<std::string>& keys,
                                          const std::string& one_output) {
  std::vector<std::string> v;
  for (const auto& k : keys)
    if (o.get_string(k).empty()) v.push_back(k + " = \"\": required (--" + k + ")");
  if (!one_output.empty() && o.get_string("shard") != "0/1")
    v.push_back("shard = " + o.get_string("shard") + ": " + one_output);
  return v;
}

app::IoPlan map_plan(const OptionSet& o, const std::string& out, const std::vector<std::string>& files) {
  app::IoPlan plan;
  for (const char* key : {"manifest", "poses", "input"})
    if (o.find(key) && !o.get_string(key).empty()) plan.inputs.push_back(o.get_string(key));
  try {  // each frame's disparity, and its left image when the vegetation step reads it
    const bool left = o.find("vegetation.enable") && o.get_bool("vegetation.enable");
    for (const auto& f : io::read_manifest(o.get_string("manifest")).frames) {
      plan.inputs.push_back((fs::path(o.get_string("input")) / (f.id + o.get_string("input_suffix"))).string());
      if (left) plan.inputs.push_back(f.left);
    }
  } catch (const Error&) {
    // the run reports a bad manifest where it reads it
  }
  for (const auto& f : files) plan.outputs.push_back((fs::path(out) / f).string());
  plan.output_dirs = {out};
  return plan;
}

nlohmann::json map_files_block(const std::string& out, const std::vector<std::string>& files) {
  nlohmann::json block = nlohmann::json::object();
  for (const auto& f : files)
    if (f != "map.json") block[f] = io::file_block((fs::path(out) / f).string());
  return block;
}

bool map_is_current_or_writable(const std::string& stage, bool resume, bool overwrite, const std::string& out,
                                const std::vector<std::string>& files, const std::string& hash) {
  auto in_out = [&](const std::string& f) { return (fs::path(out) / f).string(); };
  if (resume && io::file_exists(in_out("map.json"))) {
    try {
      const nlohmann::json m = io::read_json_file(in_out("map.json"));
      bool current = m.contains("provenance") && m["provenance"].value("options_hash", std::string()) == hash &&
                     m.contains("files") && m["files"].is_object();
      for (const auto& f : files)
        current = current && (f == "map.json" || (m["files"].contains(f) && io::file_matches_block(m["files"][f], in_out(f))));
      if (current) return true;
    } catch (const std::exception&) {
      // an unreadable map.json is an incomplete map: made again below
    }
  }
  if (!overwrite)
    for (const auto& f : files)
      if (io::file_exists(in_out(f))) throw_usage(stage, in_out(f), "out", out, "exists; use --overwrite (or --resume)");
  return false;
}

}  // namespace noctua::grid_tool
