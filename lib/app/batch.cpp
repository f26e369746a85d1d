#include "app/batch.hpp"

#include <opencv2/core.hpp>

#include <chrono>
#include <filesystem>
#include <set>
#include <mutex>

#include "app/progress.hpp"
#include "core/parallel.hpp"
#include "io/atomic_file.hpp"
#include "io/sidecar.hpp"

namespace noctua::app {
using nlohmann::json;

bool output_is_current(const std::string& output, const std::string& hash) {
  if (!io::file_exists(output)) return false;
  try {
    auto side = io::read_sidecar(output);
    return side && side->contains("provenance") &&
           (*side)["provenance"].value("options_hash", std::string()) == hash;
  } catch (const Error&) {
    return false;  // an unreadable sidecar means the frame must be redone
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
      bool complete = output_is_current(outs.front(), spec.options_hash);
      for (const auto& o : outs) complete = complete && io::file_exists(o);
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
  tool.lock_output_dirs(spec.io.output_dirs);  // after the checks above, before the first write
  // Temporary files of a killed earlier run are garbage: clear them once per directory.
  std::set<std::string> dirs;
  for (size_t i : todo)
    for (const auto& o : spec.outputs(i)) dirs.insert(std::filesystem::path(o).parent_path().string());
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
