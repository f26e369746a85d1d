#include "app/batch.hpp"

#include <opencv2/core.hpp>

#include <chrono>
#include <climits>
#include <filesystem>
#include <set>
#include <mutex>

#include "app/progress.hpp"
#include "core/parallel.hpp"
#include "io/atomic_file.hpp"
#include "io/json_file.hpp"
#include "io/sidecar.hpp"

namespace noctua::app {
using nlohmann::json;

namespace {

std::string options_hash_of(const json& j) {
  const auto p = j.find("provenance");
  return p != j.end() && p->is_object() ? p->value("options_hash", std::string()) : std::string();
}

}  // namespace

bool output_is_current(const std::string& output, const std::string& hash) {
  if (!io::file_exists(output)) return false;
  try {
    if (auto side = io::read_sidecar(output)) return options_hash_of(*side) == hash && io::sidecar_describes(*side, output);
    // No sidecar: only a JSON output that records its own provenance (noctua-detect's
    // <id>.json) can be current; being one atomic file, it is whole or absent.
    const std::string ext = std::filesystem::path(output).extension().string();
    if (ext != ".json") return false;
    const json j = io::read_json_file(output);
    return j.is_object() && options_hash_of(j) == hash;
  } catch (const std::exception&) {
    return false;  // an unreadable sidecar or output means the frame must be redone
  }
}

IoPlan batch_plan(const Tool& tool, const BatchSpec& spec) {
  IoPlan plan = spec.io;
  for (size_t i = 0; i < spec.ids.size(); ++i) {
    if (spec.inputs)
      for (auto& p : spec.inputs(i)) plan.inputs.push_back(std::move(p));
    if (tool.shard().selects(i))
      for (auto& p : spec.outputs(i)) plan.outputs.push_back(std::move(p));
  }
  return plan;
}

BatchResult run_batch(Tool& tool, const BatchSpec& spec) {
  auto t0 = std::chrono::steady_clock::now();
  Shard shard = tool.shard();
  tool.check_io(batch_plan(tool, spec), false);
  std::vector<size_t> todo;
  size_t selected = 0, skipped = 0;
  for (size_t i = 0; i < spec.ids.size(); ++i) {
    if (!shard.selects(i)) continue;
    ++selected;
    auto outs = spec.outputs(i);
    if (tool.resume()) {
      bool complete = true;
      for (const auto& o : outs) complete = complete && output_is_current(o, spec.options_hash);
      if (complete) {
        ++skipped;
        continue;
      }
    } else if (!tool.overwrite()) {
      for (const auto& o : outs)
        if (io::file_exists(o))
          throw Error(ExitCode::kUsage, tool.name() + ": " + o +
                                            ": output exists (pass --overwrite to replace it or "
                                            "--resume to skip finished frames)");
    }
    todo.push_back(i);
  }
  // An output named like a temporary file could be taken for one, and one whose
  // sidecar's name would not fit in a directory entry would be written without it:
  // both refused before anything is written.
  std::set<std::string> dirs;
  for (size_t i : todo)
    for (const auto& o : spec.outputs(i)) {
      const std::string name = std::filesystem::path(o).filename().string();
      auto refuse = [&](const std::string& why) {
        throw Error(ExitCode::kUsage, tool.name() + ": frame " + spec.ids[i] + ": output " + o + ": " + why);
      };
      if (io::is_temp_name(name))
        refuse(std::string("begins with the temporary-file prefix ") + io::kTempPrefix +
               " (reserved for files being written); rename the frame");
      const size_t sidecar_name = name.size() + (std::filesystem::path(o).extension() == ".json" ? 0 : 5);
      if (sidecar_name > NAME_MAX)
        refuse("the name and its sidecar's (\".json\" added) must fit in " + std::to_string(NAME_MAX) +
               " bytes; shorten the frame id");
      dirs.insert(std::filesystem::path(o).parent_path().string());
    }
  tool.lock_output_dirs(spec.io.output_dirs);  // after every check above, before the first write
  // Temporary files of a killed earlier run are garbage: clear them once per directory.
  int stale = 0;
  for (const auto& d : dirs) stale += io::remove_stale_temps(d);
  if (stale) tool.log().info("removed " + std::to_string(stale) + " temporary files of an interrupted run");
  tool.log().event({{"event", "start"}, {"frames", spec.ids.size()}, {"selected", selected},
                    {"to_do", todo.size()}, {"skipped", skipped}});
  if (skipped) tool.log().info("resume: " + std::to_string(skipped) + " finished frames skipped");

  std::vector<json> failures(todo.size());
  std::vector<ExitCode> codes(todo.size(), ExitCode::kRuntime);
  std::mutex mutex;
  Progress progress(tool.progress_mode(), todo.size(), tool.name());
  run_with_threads(tool.threads(), [&] {
    parallel_for_each_index(todo.size(), [&](size_t k) {
      size_t i = todo[k];
      auto f0 = std::chrono::steady_clock::now();
      json ev{{"event", "frame"}, {"id", spec.ids[i]}};
      try {
        ev["result"] = spec.process(i);
        ev["status"] = "ok";
      } catch (const Error& e) {
        failures[k] = {{"id", spec.ids[i]}, {"error", e.what()}};
        codes[k] = e.code();
      } catch (const cv::Exception& e) {
        failures[k] = {{"id", spec.ids[i]}, {"error", std::string("OpenCV: ") + e.err}};
      } catch (const std::exception& e) {
        failures[k] = {{"id", spec.ids[i]}, {"error", e.what()}};
      }
      ev["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - f0).count();
      if (!failures[k].is_null()) {
        ev["status"] = "failed";
        ev["error"] = failures[k]["error"];
        std::lock_guard<std::mutex> lock(mutex);
        if (todo.size() > 1)
          tool.log().error("frame " + spec.ids[i] + ": " + failures[k]["error"].get<std::string>());
      }
      tool.log().event(ev);
      progress.tick();
    });
  });
  progress.finish();
  // One pair behaves like one command: its error is the tool's error (one line).
  if (todo.size() == 1 && !failures[0].is_null()) {
    tool.log().event({{"event", "end"}, {"failed", failures[0]}});
    throw Error(codes[0], failures[0]["error"].get<std::string>());
  }

  BatchResult r;
  json failed = json::array();
  for (auto& f : failures)
    if (!f.is_null()) failed.push_back(f);
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.summary = {{"tool", tool.name()}, {"frames", spec.ids.size()}, {"selected", selected},
               {"done", todo.size() - failed.size()}, {"skipped", skipped}, {"failed", failed},
               {"seconds", secs}};
  r.code = failed.empty() ? ExitCode::kOk : ExitCode::kSomeFramesFailed;
  tool.log().event({{"event", "end"}, {"summary", r.summary}});
  return r;
}

}  // namespace noctua::app
