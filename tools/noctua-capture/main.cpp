// noctua-capture: records synchronized stereo sequences from a rig of Aravis
// (GigE Vision / USB3 Vision), V4L2 or replayed cameras. Frames pair by
// timestamp; each rig pair becomes a sequence directory (manifest.json + raw
// PNGs with per-frame sidecars) that every other tool reads as it is.
//   noctua-capture list                       cameras and their features (JSON)
//   noctua-capture record RIG --out DIR       record until --frames/--duration/Ctrl-C
//   noctua-capture record RIG --dry-run       open and configure, print the settings
#include <csignal>
#include <filesystem>
#include <iostream>
#include <thread>
#include <unistd.h>

#include "app/provenance.hpp"
#include "app/tool.hpp"
#include "capture/capture_rig.hpp"
#include "capture/capture_session.hpp"
#include "capture/open_camera.hpp"
#include "io/atomic_file.hpp"
#include "io/json_file.hpp"
#include "io/manifest.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace noctua;

namespace {

constexpr const char* kSummary = "capture.json";

// Set by SIGINT/SIGTERM; the session polls it and stops cleanly.
std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");
extern "C" void on_signal(int) { g_stop = true; }

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void declare(app::Tool& tool) {
  tool.io_option("command", "record | list", "");
  tool.io_option("rig", "Capture rig JSON: cameras, settings, pairs (docs/noctua-capture.md)");
  tool.io_option("out", "Output directory: <pair>/manifest.json, <pair>/raw/{left,right}/<id>.png, capture.json");
  tool.positionals({"command", "rig"}, "COMMAND [RIG]");
  auto opt = [&](OptionSpec s) { tool.options().declare(std::move(s)); };
  opt({"backend", OptionType::kString, "", "", "list: only this backend (aravis, v4l2; empty = all)"});
  opt({"dry_run", OptionType::kBool, false, "", "record: open and configure the cameras, print the settings, record nothing"});
  opt({"png_compression", OptionType::kInt, 1, "", "zlib level of the PNGs (lossless at every level; 1 is fastest)", 1.0, 9.0});
  opt({"manifest_interval", OptionType::kDouble, 1.0, "s",
       "Seconds between manifest rewrites (the per-frame journal is always current)", 0.0, 3600.0});
  declare_options(tool.options(), "", capture::SessionOptions{}, "capture");
  tool.requirement([](const OptionSet& o) {
    std::vector<std::string> v;
    std::string cmd = o.get_string("command");
    if (cmd != "record" && cmd != "list")
      v.push_back("command = \"" + cmd + "\": give record or list (noctua-capture record RIG --out DIR)");
    if (cmd == "record" && o.get_string("rig").empty()) v.push_back("rig = \"\": record needs a rig file (RIG)");
    if (cmd == "record" && !o.get_bool("dry_run") && o.get_string("out").empty())
      v.push_back("out = \"\": record needs an output directory (--out) unless --dry_run");
    std::string b = o.get_string("backend");
    if (!b.empty() && b != "aravis" && b != "v4l2") v.push_back("backend = \"" + b + "\": one of aravis, v4l2");
    return v;
  });
  tool.epilog(
      "\nExamples:\n"
      "  noctua-capture list\n"
      "  noctua-capture record configs/capture-lwir-gige.json --dry_run\n"
      "  noctua-capture record rig.json --out runs/night1 --duration 600\n"
      "  noctua-capture record rig.json --out runs/night1 --resume --frames 1000\n"
      "  noctua-rectify --manifest runs/night1/main/manifest.json --calibration calib.json --out runs/night1/rect\n");
}

// A status line that redraws in place on a terminal and is one log line per update otherwise.
class StatusLine {
 public:
  explicit StatusLine(const std::string& mode)
      : tty_(isatty(STDERR_FILENO)), on_(mode == "always" || (mode == "auto" && tty_)) {}
  void show(const capture::SessionStatus& s) {
    if (!on_) return;
    std::cerr << (tty_ ? "\r\033[K" : "") << capture::format_status(s) << (tty_ ? "" : "\n") << std::flush;
  }
  void finish() {
    if (on_ && tty_) std::cerr << "\n";
  }

 private:
  bool tty_, on_;
};

int list(app::Tool& tool) {
  json out = json::array();
  for (const auto& c : capture::list_cameras(tool.options().get_string("backend"))) out.push_back(c.to_json());
  std::cout << out.dump(2) << "\n";
  return 0;
}

json pair_rig_block(const capture::CaptureRig& rig, const capture::PairConfig& p) {
  json j = {{"pair", p.name},
            {"capture_rig", rig.source},
            {"left", rig.camera(p.left).to_json()},
            {"right", rig.camera(p.right).to_json()},
            {"tolerance_ms", p.tolerance_ms},
            {"clock", p.clock}};
  if (!p.calibration.empty()) j["calibration"] = p.calibration;
  return j;
}

int record(app::Tool& tool) {
  const OptionSet& o = tool.options();
  const std::string started = app::utc_now_iso8601();
  const std::string rig_path = o.get_string("rig"), out = o.get_string("out");
  capture::CaptureRig rig = capture::parse_capture_rig(io::read_json_file(rig_path), rig_path);
  const std::string summary_path = (fs::path(out) / kSummary).string();
  if (!o.get_bool("dry_run") && !tool.overwrite() && !tool.resume() && io::file_exists(summary_path))
    throw Error(ExitCode::kUsage, tool.name() + ": " + summary_path +
                                      ": a recording exists (pass --resume to append to it, --overwrite to replace it)");

  // Cameras are opened (and configured) before anything is written, so a
  // misconfigured rig fails without touching the output directory.
  std::vector<capture::SessionCamera> cameras;
  for (const auto& c : rig.cameras) {
    tool.log().debug("opening " + c.name + " (" + c.backend + ")");
    cameras.push_back({c, capture::open_camera(c)});
  }
  if (o.get_bool("dry_run")) {
    json settings = json::object();
    for (const auto& c : cameras)
      settings[c.config.name] = {{"source", c.source->describe()}, {"settings", c.source->applied_settings()}};
    std::cout << settings.dump(2) << "\n";
    return 0;
  }

  app::IoPlan plan{{rig_path}, {}, {summary_path}, {out}, {}};
  for (const auto& c : rig.cameras) {
    if (c.sequence.empty()) continue;
    // A replayed recording: its directory (or manifest) and every image it lists.
    plan.inputs.push_back(c.sequence);
    const std::string m = fs::is_directory(c.sequence) ? (fs::path(c.sequence) / "manifest.json").string() : c.sequence;
    try {
      if (io::file_exists(m))
        for (const auto& f : io::read_manifest(m).frames) plan.inputs.push_back(f.left), plan.inputs.push_back(f.right);
    } catch (const Error&) {
      // not a manifest this reader knows: the replay camera reports it when it opens
    }
  }
  tool.check_io(plan);
  json prov = app::provenance(tool, o.output_options_json(), o.options_hash(), {rig_path}, started, 0);
  capture::WriterOptions wo;
  wo.png_compression = o.get_int("png_compression");
  wo.manifest_interval_s = o.get_double("manifest_interval");
  capture::WriterMode mode = tool.overwrite() ? capture::WriterMode::kOverwrite
                             : tool.resume()  ? capture::WriterMode::kResume
                                              : capture::WriterMode::kNew;
  std::vector<capture::SessionPair> pairs;
  for (const auto& p : rig.pairs)
    pairs.push_back({p, std::make_unique<capture::SequenceWriter>((fs::path(out) / p.name).string(), p.name,
                                                                  pair_rig_block(rig, p), prov, wo, mode)});
  json summary = {{"kind", "capture"}, {"rig", rig.to_json()}, {"complete", false}, {"provenance", prov}};
  io::write_json_atomic(summary_path, summary);

  capture::SessionOptions so = load_options<capture::SessionOptions>(o, "");
  so.writers = tool.threads() > 0 ? tool.threads() : std::max(1u, std::thread::hardware_concurrency());
  install_signal_handlers();
  StatusLine status(tool.progress_mode());
  // --log-json: every unpaired frame and dropped pair as it happens, then the summary.
  capture::SessionResult r = capture::run_session(cameras, pairs, rig.software_trigger_hz, so, g_stop,
                                                  [&](const capture::SessionStatus& s) { status.show(s); },
                                                  [&](const json& e) { tool.log().event(e); });
  status.finish();

  summary["complete"] = true;
  summary["result"] = r.summary;
  summary["pairs"] = json::object();
  for (const auto& p : rig.pairs) summary["pairs"][p.name] = (fs::path(p.name) / "manifest.json").string();
  io::write_json_atomic(summary_path, summary);
  std::string written;
  for (const auto& [name, p] : r.summary["pairs"].items())
    written += (written.empty() ? "" : ", ") + name + " " + std::to_string(p["written"].get<uint64_t>());
  uint64_t unpaired = 0;
  for (const auto& [name, p] : r.summary["pairs"].items())
    unpaired += p["pairing"]["unpaired_left"].get<uint64_t>() + p["pairing"]["unpaired_right"].get<uint64_t>() +
                p["pairing"]["overflow"].get<uint64_t>();
  const json& q = r.summary["queue"];
  auto count = [&](const char* key) { return std::to_string(q[key].get<uint64_t>()); };
  tool.log().info("stopped (" + r.stop_reason + "): " + written + " pairs written to " + out + "; " +
                  std::to_string(unpaired) + " frames unpaired, pairs dropped: " + count("dropped_full") +
                  " queue full, " + count("dropped_disk_full") + " disk full, " + count("dropped_write_failed") +
                  " write failed, " + count("discarded_after_write_error") + " discarded after a write error");
  tool.log().event({{"event", "end"}, {"summary", r.summary}});
  if (!r.error.empty())
    throw Error(ExitCode::kRuntime, r.error + " (stopped cleanly: " + written + " pairs written, manifests closed in " +
                                        out + ")");
  return 0;
}

int run(int argc, char** argv) {
  app::Tool tool("noctua-capture", "Record synchronized stereo sequences from Aravis, V4L2 or replayed cameras");
  declare(tool);
  if (auto code = tool.parse(argc, argv)) return *code;
  return tool.options().get_string("command") == "list" ? list(tool) : record(tool);
}

}  // namespace

int main(int argc, char** argv) { return app::guarded_main("noctua-capture", [&] { return run(argc, argv); }); }
