#include "io/manifest.hpp"

#include <glob.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <filesystem>
#include <set>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/input_file.hpp"
#include "io/json_file.hpp"
#include "io/pose_json.hpp"

namespace noctua::io {
namespace fs = std::filesystem;
using nlohmann::json;

void check_frame_id(const std::string& id, const std::string& source) {
  bool bad = id.empty() || id[0] == '/' || id.find("..") != std::string::npos ||
             id.find('\\') != std::string::npos;
  if (bad) throw_usage("", source, "id", id, "frame ids must be non-empty relative names without '..'");
  refuse_temp_id(id, source);
}

void refuse_temp_id(const std::string& id, const std::string& source) {
  for (const auto& part : fs::path(id))
    if (is_temp_name(part.string()))
      throw_usage("", source, "id", id,
                  std::string("frame ids may not begin with the temporary-file prefix ") + kTempPrefix);
}

namespace {

std::string resolve(const fs::path& base, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute()) return p;
  return (base / p).lexically_normal().string();
}

std::vector<std::string> glob_sorted(const std::string& pattern, const std::string& key) {
  glob_t g{};
  int rc = ::glob(pattern.c_str(), 0, nullptr, &g);
  std::vector<std::string> out;
  if (rc == 0)
    for (size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
  globfree(&g);
  if (out.empty()) {
    // A plain path that does not exist is a missing input, not an empty pattern.
    if (pattern.find_first_of("*?[") == std::string::npos) throw_runtime("", pattern, "no such file");
    throw_usage("", "", key, pattern, "matches no file");
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

Sequence read_manifest(const std::string& path) {
  check_utf8_name(path, path, "manifest");  // frame paths are resolved under its directory
  json m = read_json_file(path);
  if (!m.is_object()) throw_usage("", path, "", "", "a manifest must be a JSON object");
  const char* list_key = m.contains("frames") ? "frames" : "pairs";
  if (!m.contains(list_key) || !m[list_key].is_array())
    throw_usage("", path, "frames", "missing", "a manifest needs a \"frames\" (or \"pairs\") array");
  fs::path base = fs::path(path).parent_path();
  Sequence seq;
  seq.source = path;
  seq.rig = m.value("rig", json());
  std::set<std::string> seen;
  const json& list = m[list_key];
  for (size_t i = 0; i < list.size(); ++i) {
    const json& f = list[i];
    std::string where = std::string(list_key) + "[" + std::to_string(i) + "]";
    auto str = [&](const char* key, bool required) -> std::string {
      if (!f.contains(key)) {
        if (required) throw_usage("", path, where + "." + key, "missing", "required");
        return "";
      }
      if (!f[key].is_string()) throw_usage("", path, where + "." + key, f[key].dump(), "expected a string");
      return f[key].get<std::string>();
    };
    if (!f.is_object()) throw_usage("", path, where, f.dump(), "expected an object");
    Frame fr;
    fr.id = str("id", true);
    check_frame_id(fr.id, path);
    if (!seen.insert(fr.id).second) throw_usage("", path, where + ".id", fr.id, "duplicate frame id");
    fr.left = resolve(base, str("left", true));
    fr.right = resolve(base, str("right", true));
    fr.gt = resolve(base, str("gt", false));
    fr.gt_right = resolve(base, str("gt_right", false));
    fr.gt_encoding = f.value("gt_encoding", json());
    if (f.contains("masks")) {
      if (!f["masks"].is_object()) throw_usage("", path, where + ".masks", f["masks"].dump(), "expected an object");
      for (auto& [name, p] : f["masks"].items()) {
        if (!p.is_string()) throw_usage("", path, where + ".masks." + name, p.dump(), "expected a path");
        fr.masks[name] = resolve(base, p.get<std::string>());
      }
    }
    if (f.contains("max_disparity")) {
      // Compared before narrowing: get<int> turns 4294967312 into 16.
      const json& d = f["max_disparity"];
      const bool ok = d.is_number_unsigned() ? d.get<uint64_t>() >= 1 && d.get<uint64_t>() <= INT_MAX
                                             : d.is_number_integer() && d.get<int64_t>() >= 1 && d.get<int64_t>() <= INT_MAX;
      if (!ok)
        throw_usage("", path, where + ".max_disparity", d.dump(), "expected a positive integer (at most 2147483647)");
      fr.max_disparity = static_cast<int>(d.get<int64_t>());
    }
    if (f.contains("t")) {
      if (!f["t"].is_number()) throw_usage("", path, where + ".t", f["t"].dump(), "expected seconds");
      fr.t = f["t"].get<double>();
    }
    fr.pose = f.value("pose", json());
    seq.frames.push_back(std::move(fr));
  }
  if (seq.frames.empty()) throw_usage("", path, list_key, "[]", "the manifest lists no frames");
  return seq;
}

Sequence sequence_from_globs(const std::string& left_glob, const std::string& right_glob) {
  auto lefts = glob_sorted(left_glob, "left");
  auto rights = glob_sorted(right_glob, "right");
  if (lefts.size() != rights.size())
    throw_usage("", "", "right", right_glob,
                "matches " + std::to_string(rights.size()) + " files but left matches " +
                    std::to_string(lefts.size()));
  Sequence seq;
  seq.source = left_glob + " | " + right_glob;
  std::set<std::string> seen;
  for (size_t i = 0; i < lefts.size(); ++i) {
    check_utf8_name(lefts[i], left_glob, "left");
    check_utf8_name(rights[i], right_glob, "right");
    Frame f;
    f.id = fs::path(lefts[i]).stem().string();
    refuse_temp_id(f.id, lefts[i]);
    if (!seen.insert(f.id).second) throw_usage("", lefts[i], "id", f.id, "two left files share this stem");
    f.left = lefts[i];
    f.right = rights[i];
    seq.frames.push_back(std::move(f));
  }
  return seq;
}

Sequence single_pair(const std::string& left, const std::string& right) {
  check_utf8_name(left, left, "left");
  check_utf8_name(right, right, "right");
  Sequence seq;
  seq.source = left;
  Frame f;
  f.id = fs::path(left).stem().string();
  refuse_temp_id(f.id, left);
  f.left = left;
  f.right = right;
  seq.frames.push_back(std::move(f));
  return seq;
}

std::vector<std::optional<Rigid>> camera_poses(const Sequence& seq) {
  std::optional<Rigid> rig_from_cam;
  if (seq.rig.is_object() && seq.rig.contains("rig_from_left_camera"))
    rig_from_cam = pose_from_json(seq.rig["rig_from_left_camera"], seq.source, "rig.rig_from_left_camera");
  std::vector<std::optional<Rigid>> out(seq.frames.size());
  for (size_t i = 0; i < seq.frames.size(); ++i) {
    if (seq.frames[i].pose.is_null()) continue;
    if (!rig_from_cam)
      throw_usage("", seq.source, "rig.rig_from_left_camera", "missing",
                  "poses are world_from_rig; the left camera's mount is needed to move between frames");
    out[i] = pose_from_json(seq.frames[i].pose, seq.source, "frames[" + std::to_string(i) + "].pose") * *rig_from_cam;
  }
  return out;
}

std::vector<std::string> disparity_ids(const std::string& dir, const std::string& suffix) {
  namespace fs = std::filesystem;
  static const std::vector<std::string> kDerived = {".confidence.exr", ".depth.exr", ".sigma.exr", ".removed.exr",
                                                    ".right.exr"};
  if (!fs::is_directory(dir)) throw_usage("", dir, "input", dir, "not a directory");
  auto ends_with = [](const std::string& s, const std::string& e) {
    return s.size() > e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
  };
  std::vector<std::string> ids;
  const fs::path base(dir);
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(base, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const std::string name = it->path().lexically_relative(base).generic_string();
    // A symlink loop or a dangling link is kept: reading it fails that frame
    // alone, not the listing of the whole batch.
    std::error_code status;
    if (!ends_with(name, suffix) || is_temp_name(it->path().filename().string()) ||
        (!it->is_regular_file(status) && !status))
      continue;
    check_utf8_name(name, dir, "input");
    bool derived = false;
    for (const auto& a : kDerived) derived = derived || (a != suffix && ends_with(name, a));
    const std::string id = name.substr(0, name.size() - suffix.size());
    const bool level = suffix == ".exr" && id.size() > 3 && id[id.size() - 3] == '.' && id[id.size() - 2] == 'L';
    if (!derived && !level) ids.push_back(id);
  }
  if (ec) throw_runtime("", dir, "cannot list directory: " + ec.message());
  std::sort(ids.begin(), ids.end());
  if (ids.empty()) throw_usage("", dir, "input", dir, "holds no *" + suffix + " disparity");
  return ids;
}

}  // namespace noctua::io
