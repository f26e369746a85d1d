// `noctua-grid query --map DIR --path path.json [--out result.json]`: reads the
// terrain map's window (map.json), step_height.exr, negative_step.exr and
// classes.png, walks the path and prints the result as JSON on stdout (and
// writes it to --out).
#include "query.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "map_inputs.hpp"
#include "app/provenance.hpp"
#include "app/tool.hpp"
#include "grid/path_query.hpp"
#include "io/atomic_file.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace noctua::grid_tool {
namespace {

const char* kQueryStage = "noctua-grid query";

struct Map {
  grid::CellWindow window;
  cv::Mat step_height, negative_step, classes;
  std::vector<std::string> files;
};

double window_number(const json& w, const std::string& file, const char* key) {
  if (!w.contains(key) || !w[key].is_number() || !std::isfinite(w[key].get<double>()))
    throw_usage(kQueryStage, file, std::string("window.") + key, w.contains(key) ? w[key].dump() : "missing",
                "must be a finite number");
  return w[key].get<double>();
}

// The terrain map contract (lib/grid/terrain_layers.hpp): map.json's "window",
// step_height.exr and negative_step.exr (CV_32F, NaN unknown) and classes.png
// (8-bit TerrainClass). All are required: a query without negative_step would
// miss every ditch.
Map read_map(const std::string& dir) {
  Map m;
  const std::string mj = (fs::path(dir) / "map.json").string();
  if (!io::file_exists(mj)) throw_usage(kQueryStage, mj, "map", dir, "not a terrain map directory (no map.json)");
  const json j = io::read_json_file(mj);
  if (!j.contains("window") || !j["window"].is_object())
    throw_usage(kQueryStage, mj, "window", "missing", "a terrain map's map.json has a window block");
  const json& w = j["window"];
  m.window.x0 = window_number(w, mj, "x0");
  m.window.y0 = window_number(w, mj, "y0");
  m.window.resolution = window_number(w, mj, "resolution_m");
  const double cols = window_number(w, mj, "cols"), rows = window_number(w, mj, "rows");
  if (!(m.window.resolution > 0)) throw_usage(kQueryStage, mj, "window.resolution_m", w["resolution_m"].dump(), "must be > 0");
  if (cols < 1 || rows < 1 || cols != std::floor(cols) || rows != std::floor(rows) || cols * rows > 1e9)
    throw_usage(kQueryStage, mj, "window.cols", w["cols"].dump() + " x " + w["rows"].dump(), "must be whole numbers >= 1");
  m.window.cols = int(cols), m.window.rows = int(rows);
  const cv::Size size(m.window.cols, m.window.rows);
  auto layer = [&](const char* name, int type) {
    const std::string f = (fs::path(dir) / name).string();
    if (!io::file_exists(f)) throw_usage(kQueryStage, f, "map", dir, "layer missing");
    cv::Mat img = io::read_image(f);
    if (img.type() != type || img.size() != size)
      throw_usage(kQueryStage, f, "size", std::to_string(img.cols) + "x" + std::to_string(img.rows),
                  std::string("must be ") + (type == CV_32FC1 ? "one float channel" : "one 8-bit channel") + " of " +
                      std::to_string(size.width) + "x" + std::to_string(size.height) + " (map.json window)");
    m.files.push_back(f);
    return img;
  };
  m.step_height = layer("step_height.exr", CV_32FC1);
  m.negative_step = layer("negative_step.exr", CV_32FC1);
  m.classes = layer("classes.png", CV_8UC1);
  m.files.insert(m.files.begin(), mj);
  return m;
}

json cell_json(const grid::CellWindow& w, const grid::PathCell& c) {
  const cv::Point2d x = w.centre(c.row, c.col);
  return {{"row", c.row}, {"col", c.col}, {"x", x.x}, {"y", x.y}, {"segment", c.segment}, {"distance_m", c.distance_m}};
}

json result_json(const grid::CellWindow& w, const grid::Path& path, const grid::PathQueryResult& q) {
  json cells = json::array(), per_class = json::object();
  for (const grid::PathCell& c : q.cells) cells.push_back({c.row, c.col});
  for (size_t k = 0; k < q.class_cells.size(); ++k) per_class[grid::class_name(grid::TerrainClass(k))] = q.class_cells[k];
  const bool has_step = q.max_step_cell >= 0, has_down = q.max_step_down_cell >= 0;
  return {{"points", path.points.size()},
          {"footprint_m", path.footprint_m},
          {"length_m", q.length_m},
          {"max_step_m", std::isfinite(q.max_step) ? json(q.max_step) : json(nullptr)},
          {"max_step_height_m", has_step ? json(q.max_step_height) : json(nullptr)},
          {"max_step_at", has_step ? cell_json(w, q.cells[size_t(q.max_step_cell)]) : json(nullptr)},
          {"max_step_down_m", has_down ? json(q.max_step_down) : json(nullptr)},
          {"max_step_down_at", has_down ? cell_json(w, q.cells[size_t(q.max_step_down_cell)]) : json(nullptr)},
          {"worst_class", grid::class_name(q.worst_class)},
          {"worst_class_code", int(q.worst_class)},
          {"worst_at", cell_json(w, q.cells[size_t(q.worst_cell)])},
          {"class_cells", per_class},
          {"outside_cells", q.outside_cells},
          {"cells", cells}};
}

}  // namespace

int run_query(int argc, char** argv) {
  app::Tool tool(kQueryStage, "Largest step up and down and worst class along a path on a terrain map");
  tool.io_option("map", "Terrain map directory (map.json window, step_height.exr, negative_step.exr, classes.png)");
  tool.io_option("path", "Path JSON: {\"points\": [[x, y], ...], \"footprint_m\": w} (map metres)");
  tool.io_option("out", "Also write the result JSON here (atomically; with provenance)");
  tool.requirement([](const OptionSet& o) { return missing_required(o, {"map", "path"}); });
  tool.epilog(
      "\nExamples:\n"
      "  noctua-grid query --map run/terrain --path legs.json\n"
      "  noctua-grid query --map run/terrain --path legs.json --out run/query.json --overwrite\n");
  if (auto code = tool.parse(argc, argv)) return *code;
  const OptionSet& o = tool.options();
  const auto t0 = std::chrono::steady_clock::now();
  const std::string started = app::utc_now_iso8601(), path_file = o.get_string("path"), out = o.get_string("out");
  app::IoPlan plan{{o.get_string("map"), path_file}, {}, {}, {}, {}};
  if (!out.empty()) plan.outputs.push_back(out);
  tool.check_io(plan);
  if (!out.empty() && io::file_exists(out) && !tool.overwrite())
    throw_usage(kQueryStage, out, "out", out, "exists; use --overwrite");
  const Map map = read_map(o.get_string("map"));
  if (!io::file_exists(path_file)) throw_usage(kQueryStage, path_file, "path", path_file, "not found");
  const grid::Path path = grid::path_from_json(io::read_json_file(path_file), path_file);
  const grid::PathQueryResult q =
      grid::query_path(map.window, map.step_height, map.negative_step, map.classes, path, path_file);
  json result = result_json(map.window, path, q);
  result["map"] = o.get_string("map");
  result["path"] = path_file;
  std::cout << result.dump(2) << "\n";
  if (!out.empty()) {
    std::vector<std::string> inputs = map.files;
    inputs.push_back(path_file);
    result["provenance"] = app::provenance(tool, o.output_options_json(), o.options_hash(), inputs, started,
                                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    io::write_text_atomic(out, result.dump(2) + "\n");
  }
  return 0;
}

}  // namespace noctua::grid_tool
