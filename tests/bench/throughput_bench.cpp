// Throughput of the whole LWIR preset at 640 x 512 (issue 10: at least 30 frames
// per second on 2 cores), end to end per frame, with the library calls the tools
// make (no subprocesses, no files between the stages):
//
//   rectify    calib::rectify_image of the 16-bit left and right images with the
//              maps of the sequence's calibration (noctua-rectify's remap; its
//              optional feature-based verification is left out)
//   disparity  stereo::compute_disparity_levels with configs/lwir-jpl.json
//              (L1, band-pass, DoB, gamma, sad5 11x7, LR check, subpixel)
//   filter     filter::run_chain with configs/lwir-jpl-filter.json (streamer)
//   grid       the per-frame map update of noctua-grid: grid:0 terrain =
//              update_terrain_frame with default options (terrain insertion plus
//              the sparse-vegetation step on the L1 left image), grid:1
//              occupancy = OccupancyMap::insert_disparity with the "occupancy"
//              block of configs/pipelines/lwir-occupancy.json (the defaults when
//              that file is absent; the output says which), grid:2 both, as
//              scripts/pipeline.sh runs configs/pipelines/lwir.json (the issue's
//              case: the target is checked on it)
//
// Images: 8 frames of noctua-synth's lwir-road (14-bit LWIR in 16-bit PNG, with
// poses), rendered once into $TMPDIR/noctua-bench-throughput by the noctua-synth
// executable of this build (--resume: later runs reuse them) and read into memory
// before timing; NOCTUA_BENCH_LWIR=DIR reads an existing render (DIR/lwir/) instead.
// The synthetic rig is already rectified, so the maps are the identity plus the
// alpha-0 crop, which costs a remap as much as a distorted rig's maps do.
//
// Each iteration runs the 8 frames twice into their own maps, back to back:
//   serial     one frame at a time through the four stages, each stage with the
//              2-thread arena inside (what the tools do, one after the other)
//   pipelined  frames overlap across stages (tbb::parallel_pipeline: rectify +
//              disparity + filter in parallel over frames, the map update serial
//              in frame order), so both cores stay busy in the serial parts
// "serial_ms" and "pipelined_ms" are medians of the per-frame wall time, and
// "fps" = 1000 / pipelined_ms is what the target is checked on;
// "pipelined_cpu_ms" is the process's CPU time per frame in those runs. The serial run's
// per-stage medians are "<stage>_ms". After the runs, both maps and the last
// frame's filtered disparity must be byte-identical (else the case fails).
// BM_StageCpu is each stage's CPU time on one thread (the thread's CPU clock), which a
// loaded machine disturbs much less than wall time.
#include <benchmark/benchmark.h>

#include <oneapi/tbb/parallel_pipeline.h>
#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "bench_table.hpp"
#include "calib/calibration_json.hpp"
#include "calib/rectify_maps.hpp"
#include "core/parallel.hpp"
#include "filter/filter.hpp"
#include "grid/occupancy.hpp"
#include "grid/terrain_map.hpp"
#include "grid/terrain_update.hpp"
#include "grid/vegetation_counts.hpp"
#include "grid/vegetation_pixels.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"
#include "io/manifest.hpp"
#include "io/pose_json.hpp"
#include "io/sidecar.hpp"
#include "stereo/disparity_stage.hpp"
#include "stereo/pyramid.hpp"
#include "stereo/range.hpp"

namespace fs = std::filesystem;
using namespace noctua;

namespace {

const bench::TableColumns kColumns{"serial_ms", "pipelined_ms", "serial_over_pipelined"};
constexpr double kTargetFps = 30;
constexpr int kFrames = 8;
constexpr int kThreads = 2;
const char* kStages[] = {"rectify", "disparity", "filter", "grid"};
std::map<std::string, double> g_fps;                         // case -> pipelined fps
std::map<std::string, std::map<std::string, double>> g_cpu;  // grid variant -> stage -> CPU ms

// The raw sequence in memory, the rectification maps and the level-1 camera.
struct Sequence {
  std::vector<cv::Mat> left, right;  // CV_16UC1, 640 x 512
  std::vector<Rigid> world_from_camera;
  std::vector<double> ground_z, t;
  calib::RectifyMaps maps;
  stereo::StereoGeometry cam_l1;  // of the level-1 disparity (noctua-disparity's sidecar camera)
  double full_scale = 65535;      // white level of the images (their sidecar's encoding.bits)
};

std::string render_dir() {
  if (const char* d = std::getenv("NOCTUA_BENCH_LWIR")) return d;
  const fs::path dir = fs::temp_directory_path() / "noctua-bench-throughput";
  const std::string cmd = std::string("'") + NOCTUA_SYNTH_EXE + "' '" + NOCTUA_SOURCE_DIR +
                          "/datasets/synth/lwir-road.json' --out '" + dir.string() + "' --frames " +
                          std::to_string(kFrames) + " --resume --progress never --log-level warn > /dev/null";
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("rendering the frames failed: " + cmd);
  return dir.string();
}

const Sequence& sequence() {
  static const Sequence s = [] {
    const std::string dir = render_dir() + "/lwir";
    const io::Sequence m = io::read_manifest(dir + "/manifest.json");
    if (m.frames.size() < size_t(kFrames)) throw std::runtime_error(dir + ": fewer than 8 frames");
    Sequence q;
    const Rigid rig_from_cam = io::pose_from_json(m.rig["rig_from_left_camera"], m.source, "rig_from_left_camera");
    for (int i = 0; i < kFrames; ++i) {
      const io::Frame& f = m.frames[size_t(i)];
      q.left.push_back(io::read_image(f.left)), q.right.push_back(io::read_image(f.right));
      const Rigid world_from_rig = io::pose_from_json(f.pose, m.source, "pose");
      // As noctua-grid terrain: the camera pose, and the ground under the rig origin.
      q.world_from_camera.push_back(world_from_rig * rig_from_cam), q.ground_z.push_back(world_from_rig.t[2]);
      q.t.push_back(f.t.value_or(0.1 * i));
    }
    const std::string cal_path = dir + "/calibration.json";
    q.maps = calib::make_rectify_maps(calib::calibration_from_json(io::read_json_file(cal_path), cal_path), 0.0, {});
    const calib::RectifiedCamera c = calib::rectified_camera(q.maps.rect, cal_path);
    const double s = stereo::level_scale(1);
    q.cam_l1 = {c.fx / s, c.fy / s, stereo::level_coordinate(c.cx_left, 1), stereo::level_coordinate(c.cy, 1),
                c.baseline_m, c.doffs / s};
    if (auto side = io::read_sidecar(m.frames[0].left); side && side->contains("encoding"))
      q.full_scale = std::ldexp(1.0, (*side)["encoding"].value("bits", 16)) - 1;
    return q;
  }();
  return s;
}

nlohmann::json config(const std::string& name) {
  return io::read_json_file(std::string(NOCTUA_SOURCE_DIR) + "/configs/" + name);
}

// The preset's disparity and filter stages, configured from its JSON files through
// the options the tools declare for them.
struct Preset {
  OptionSet disp_opts, filt_opts;
  const stereo::MatcherInfo* info = nullptr;
  std::unique_ptr<stereo::Matcher> matcher;
  stereo::DisparityRange range;
  stereo::InputConversion conv;
  stereo::PrefilterOptions prefilter;
  stereo::StageOptions stage;
  std::vector<std::string> names;
  std::vector<std::unique_ptr<filter::Filter>> owned;
  std::vector<const filter::Filter*> chain;
  unsigned needs = 0;

  Preset() {
    OptionSet& o = disp_opts;
    o.declare({"matcher", OptionType::kString, "opencv-sgbm", "", "matcher"});
    o.declare({"min_disparity", OptionType::kInt, 0, "px", "min"});
    o.declare({"max_disparity", OptionType::kInt, 64, "px", "max"});
    o.declare({"levels", OptionType::kString, "0", "", "levels"});
    declare_options(o, "input.", stereo::InputConversion{}, "input conversion");
    declare_options(o, stereo::kPrefilterPrefix, stereo::PrefilterOptions{}, "pre-filters");
    for (const auto& m : stereo::matcher_registry()) m.declare(o);
    o.apply_json(config("lwir-jpl.json"), "configs/lwir-jpl.json");
    info = stereo::find_matcher(o.get_string("matcher"));
    matcher = info->create(o);
    range = {o.get_int("min_disparity"), o.get_int("max_disparity")};
    conv = load_options<stereo::InputConversion>(o, "input.");
    prefilter = load_options<stereo::PrefilterOptions>(o, stereo::kPrefilterPrefix);
    stage.levels = stereo::parse_levels(o.get_string("levels"), "levels");
    if (stage.levels != std::vector<int>{1}) throw std::runtime_error("lwir-jpl.json: expected levels 1");
    stage.confidence = false;  // as noctua-disparity without --confidence (the pipeline's call)

    filt_opts.declare({"chain", OptionType::kString, "fattening,blob", "", "chain"});
    for (const auto& f : filter::filter_registry()) f.declare(filt_opts);
    filt_opts.apply_json(config("lwir-jpl-filter.json"), "configs/lwir-jpl-filter.json");
    names = filter::parse_chain(filt_opts.get_string("chain"), "chain");
    for (const auto& n : names) {
      const filter::FilterInfo* fi = filter::find_filter(n);
      owned.push_back(fi->create(filt_opts)), chain.push_back(owned.back().get());
      needs |= fi->needs(filt_opts);
    }
    if (needs & ~unsigned(filter::kNeedGeometry | filter::kNeedImage))
      throw std::runtime_error("lwir-jpl-filter.json: a filter needs inputs this benchmark does not make");
  }
};

// One frame in flight: its stage outputs, reused frame after frame.
struct Slot {
  cv::Mat rect[2];
  std::vector<stereo::LevelOutput> levels;
  cv::Mat left_l1;  // the rectified left image at the disparity's level (filter guide, vegetation)
  filter::ChainResult filtered;
};

enum GridVariant { kTerrain = 0, kOccupancy = 1, kBoth = 2 };
const char* kVariantNames[] = {"terrain", "occupancy", "terrain+occupancy"};

// The lwir pipeline preset's occupancy options, when its file is there.
const char* kOccupancyConfig = "pipelines/lwir-occupancy.json";
bool g_occupancy_from_preset = false;
int g_errors = 0;  // cases that could not run (or whose runs disagreed): a failure, as a missed target
grid::OccupancyOptions occupancy_options() {
  const std::string path = std::string(NOCTUA_SOURCE_DIR) + "/configs/" + kOccupancyConfig;
  if (!fs::exists(path)) return {};
  g_occupancy_from_preset = true;
  OptionSet o;
  declare_options(o, "occupancy.", grid::OccupancyOptions{});
  o.apply_json({{"occupancy", io::read_json_file(path).at("occupancy")}}, path);
  return load_options<grid::OccupancyOptions>(o, "occupancy.");
}

// The maps of a grid variant and the buffers their updates keep across frames.
struct Map {
  bool terrain = false, occupancy = false;
  std::unique_ptr<grid::TerrainMap> terrain_map;
  std::unique_ptr<grid::OccupancyMap> occupancy_map;
  grid::VegetationPixelOptions veg_opts;
  grid::VegetationCounts counts;
  cv::Mat texture, labels;

  Map(GridVariant v, const Sequence& s) : terrain(v != kOccupancy), occupancy(v != kTerrain) {
    if (occupancy) occupancy_map = std::make_unique<grid::OccupancyMap>(occupancy_options());
    if (!terrain) return;
    terrain_map = std::make_unique<grid::TerrainMap>(grid::TerrainOptions{});
    // As noctua-grid terrain: the counts cover the cameras' reach on the map's cells.
    const double res = grid::TerrainOptions{}.resolution_m, r = veg_opts.max_range_m;
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const Rigid& p : s.world_from_camera)
      x0 = std::min(x0, p.t[0]), x1 = std::max(x1, p.t[0]), y0 = std::min(y0, p.t[1]), y1 = std::max(y1, p.t[1]);
    grid::CellWindow w;
    w.resolution = res;
    const double c0 = std::floor((x0 - r) / res), r0 = std::floor((y0 - r) / res);
    w.x0 = c0 * res, w.y0 = r0 * res;
    w.cols = int(std::ceil((x1 + r) / res) - c0), w.rows = int(std::ceil((y1 + r) / res) - r0);
    counts.reset(w);
  }
};

class Chain {
 public:
  Chain(const Preset& p, const Sequence& s) : p_(p), s_(s) {}

  // Left and right as two tasks: OpenCV's remap runs on one thread inside
  // run_with_threads (core/parallel.hpp), so this is what uses a second core.
  void rectify(size_t i, Slot& slot) const {
    parallel_for_each_index(2, [&](size_t k) {
      calib::rectify_image(s_.maps, k == 1, k ? s_.right[i] : s_.left[i], slot.rect[k]);
    });
  }
  void disparity(Slot& slot) const {
    stereo::compute_disparity_levels(slot.rect[0], slot.rect[1], *p_.matcher, *p_.info, p_.range, p_.conv,
                                     p_.prefilter, p_.stage, slot.levels);
  }
  void filter(Slot& slot) const {
    filter::FilterInputs in;
    in.geometry = s_.cam_l1;
    if (p_.needs & filter::kNeedImage) in.image = left_l1(slot);
    filter::run_chain(slot.levels[0].disparity, p_.chain, p_.names, in, slot.filtered);
  }
  // What the map update reads besides the disparity (the L1 left image of the
  // vegetation step), made ahead so that a pipeline makes it in a parallel stage.
  void grid_inputs(Slot& slot, const Map& m) const {
    if (m.terrain) left_l1(slot);
  }
  void grid(size_t i, size_t frame, Slot& slot, Map& m) const {
    occupancy(i, slot, m);
    terrain(i, frame, slot, m);
  }
  void occupancy(size_t i, Slot& slot, Map& m) const {
    if (m.occupancy) m.occupancy_map->insert_disparity(slot.filtered.disparity, s_.cam_l1, s_.world_from_camera[i]);
  }
  // frame: the running frame number (time and map state advance with it).
  void terrain(size_t i, size_t frame, Slot& slot, Map& m) const {
    if (!m.terrain) return;
    const cv::Mat& d = slot.filtered.disparity;
    // The sequence repeats; its time keeps increasing, as the map requires.
    const double t = s_.t[i] + double(frame / s_.t.size()) * (s_.t.back() + 0.1);
    const grid::VegetationStep veg{left_l1(slot), s_.full_scale, m.veg_opts, &m.texture, &m.labels, &m.counts};
    grid::update_terrain_frame(*m.terrain_map, d, s_.cam_l1, s_.world_from_camera[i], s_.ground_z[i], t, veg);
  }

 private:
  // noctua-grid terrain and noctua-filter reduce the rectified left image to the
  // disparity's level as the matcher's pyramid does.
  static const cv::Mat& left_l1(Slot& slot) {
    if (slot.left_l1.empty()) slot.left_l1 = stereo::pyramid_level(slot.rect[0], 1);
    return slot.left_l1;
  }
  const Preset& p_;
  const Sequence& s_;
};

double ms_between(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// A run over the sequence into one map, serial or pipelined, `frame` counting on.
struct Runner {
  const Chain& chain;
  Map map;
  std::vector<Slot> slots;
  size_t frame = 0;
  std::vector<double> stage_ms[4];  // serial runs only: per frame and stage

  Runner(const Chain& c, GridVariant v, const Sequence& s, size_t nslots) : chain(c), map(v, s), slots(nslots) {}

  void serial(size_t n) {
    Slot& slot = slots[0];
    for (size_t k = 0; k < n; ++k, ++frame) {
      const size_t i = frame % kFrames;
      slot.left_l1.release();
      auto t0 = std::chrono::steady_clock::now();
      chain.rectify(i, slot);
      auto t1 = std::chrono::steady_clock::now();
      chain.disparity(slot);
      auto t2 = std::chrono::steady_clock::now();
      chain.filter(slot);
      auto t3 = std::chrono::steady_clock::now();
      chain.grid_inputs(slot, map);
      chain.grid(i, frame, slot, map);
      auto t4 = std::chrono::steady_clock::now();
      stage_ms[0].push_back(ms_between(t0, t1)), stage_ms[1].push_back(ms_between(t1, t2));
      stage_ms[2].push_back(ms_between(t2, t3)), stage_ms[3].push_back(ms_between(t3, t4));
    }
  }

  // At most slots.size() frames in flight. Frame f uses slot f % slots.size(): the
  // last filter is serial in order, so frames finish in order, and when frame f
  // starts (fewer than slots.size() tokens live) frame f - slots.size() has finished.
  // The two maps are two serial stages: one frame's terrain update can run beside
  // the next frame's occupancy update.
  void pipelined(size_t n) {
    const size_t first = frame, end = frame + n, ns = slots.size();
    size_t next = first;
    tbb::parallel_pipeline(
        ns,
        tbb::make_filter<void, size_t>(tbb::filter_mode::serial_in_order,
                                       [&](tbb::flow_control& fc) -> size_t {
                                         if (next == end) fc.stop();
                                         return next++;
                                       }) &
            tbb::make_filter<size_t, size_t>(tbb::filter_mode::parallel,
                                             [&](size_t f) {
                                               Slot& slot = slots[f % ns];
                                               slot.left_l1.release();
                                               chain.rectify(f % kFrames, slot);
                                               chain.disparity(slot);
                                               chain.filter(slot);
                                               chain.grid_inputs(slot, map);
                                               return f;
                                             }) &
            tbb::make_filter<size_t, size_t>(tbb::filter_mode::serial_in_order,
                                             [&](size_t f) {
                                               chain.occupancy(f % kFrames, slots[f % ns], map);
                                               return f;
                                             }) &
            tbb::make_filter<size_t, void>(tbb::filter_mode::serial_in_order,
                                           [&](size_t f) { chain.terrain(f % kFrames, f, slots[f % ns], map); }));
    frame = end;
  }
};

bool same_bytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int r = 0; r < a.rows; ++r)
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  return true;
}

// Whether two runs over the same frames built the same maps.
bool same_map(const Map& a, const Map& b) {
  if (a.occupancy) {
    const auto &x = a.occupancy_map->log_odds(), &y = b.occupancy_map->log_odds();
    if (x.size() != y.size() || std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) != 0) return false;
  }
  if (!a.terrain) return true;
  const grid::CellWindow w = a.terrain_map->known_extent();
  const grid::TerrainLayers la = a.terrain_map->layers(w), lb = b.terrain_map->layers(w);
  for (cv::Mat grid::TerrainLayers::*f : {&grid::TerrainLayers::elevation, &grid::TerrainLayers::variance,
                                          &grid::TerrainLayers::slope, &grid::TerrainLayers::roughness,
                                          &grid::TerrainLayers::step_height, &grid::TerrainLayers::negative_step,
                                          &grid::TerrainLayers::count, &grid::TerrainLayers::age,
                                          &grid::TerrainLayers::classes})
    if (!same_bytes(la.*f, lb.*f)) return false;
  return same_bytes(a.counts.points, b.counts.points) && same_bytes(a.counts.discontinuities, b.counts.discontinuities);
}

double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}

// The frames and the preset, or nullptr after skipping the case with the reason
// (no frames rendered, a config that does not load).
std::unique_ptr<Preset> load_or_skip(benchmark::State& state) {
  try {
    sequence();
    return std::make_unique<Preset>();
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    ++g_errors;
    return nullptr;
  }
}

void BM_LwirPreset(benchmark::State& state) {
  const auto variant = GridVariant(state.range(0));
  const std::unique_ptr<Preset> preset = load_or_skip(state);
  if (!preset) return;
  const Sequence& s = sequence();
  const Preset& p = *preset;
  const Chain chain(p, s);
  // Four frames in flight: one in each map update, two in the parallel stages.
  constexpr size_t kSlots = 4;
  Runner serial(chain, variant, s, 1), piped(chain, variant, s, kSlots);
  // The process's CPU time during the pipelined runs (both threads, spinning
  // included): what the pipeline costs, however much of the cores it was given.
  std::vector<double> piped_cpu;
  bench::paired_medians(
      state, kColumns, [&] { run_with_threads(kThreads, [&] { serial.serial(kFrames); }); },
      [&] {
        const double c0 = process_cpu_ms();
        run_with_threads(kThreads, [&] { piped.pipelined(kFrames); });
        piped_cpu.push_back((process_cpu_ms() - c0) / kFrames);
      });
  state.counters["pipelined_cpu_ms"] = bench::median(piped_cpu);
  // paired_medians times a batch of kFrames frames: per frame below.
  for (const char* c : {"serial_ms", "pipelined_ms"}) state.counters[c] = state.counters[c] / kFrames;
  state.counters["fps"] = 1000.0 / state.counters["pipelined_ms"];
  state.counters["serial_fps"] = 1000.0 / state.counters["serial_ms"];
  for (int k = 0; k < 4; ++k) state.counters[std::string(kStages[k]) + "_ms"] = bench::median(serial.stage_ms[k]);
  state.counters["peak_MB"] = bench::rss_mb();  // the process so far: both runs' buffers and the maps
  if (!same_map(serial.map, piped.map) ||
      !same_bytes(serial.slots[0].filtered.disparity, piped.slots[(piped.frame - 1) % kSlots].filtered.disparity)) {
    state.SkipWithError("the pipelined run's map or disparity differs from the serial run's");
    ++g_errors;
    return;
  }
  g_fps[kVariantNames[variant]] = state.counters["fps"];
}

BENCHMARK(BM_LwirPreset)
    ->Arg(kTerrain)
    ->Arg(kOccupancy)
    ->Arg(kBoth)
    ->ArgName("grid")
    ->Iterations(12)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}

// Each stage's CPU time per frame on one thread (a 1-thread arena runs its work on
// the calling thread, so its CPU clock sees all of it).
void BM_StageCpu(benchmark::State& state) {
  const auto variant = GridVariant(state.range(0));
  const std::unique_ptr<Preset> preset = load_or_skip(state);
  if (!preset) return;
  const Sequence& s = sequence();
  const Chain chain(*preset, s);
  Map map(variant, s);
  Slot slot;
  size_t frame = 0;
  double sum[4] = {0, 0, 0, 0};
  auto one = [&](bool timed) {
    const size_t i = frame % kFrames;
    slot.left_l1.release();
    double c[5];
    run_with_threads(1, [&] {
      c[0] = thread_cpu_ms(), chain.rectify(i, slot);
      c[1] = thread_cpu_ms(), chain.disparity(slot);
      c[2] = thread_cpu_ms(), chain.filter(slot);
      c[3] = thread_cpu_ms(), chain.grid_inputs(slot, map), chain.grid(i, frame, slot, map);
      c[4] = thread_cpu_ms();
    });
    ++frame;
    if (timed)
      for (int k = 0; k < 4; ++k) sum[k] += c[k + 1] - c[k];
    return c[4] - c[0];
  };
  for (int k = 0; k < kFrames; ++k) one(false);  // first touch of every buffer
  for (auto _ : state) state.SetIterationTime(one(true) / 1000.0);
  double total = 0;
  for (int k = 0; k < 4; ++k) {
    const double ms = sum[k] / double(state.iterations());
    state.counters[std::string(kStages[k]) + "_cpu_ms"] = ms, total += ms;
    g_cpu[kVariantNames[variant]][kStages[k]] = ms;
  }
  state.counters["frame_cpu_ms"] = total;
  state.counters["serial_ms"] = total;  // the table's column: one thread, CPU ms per frame
}

BENCHMARK(BM_StageCpu)->Arg(kTerrain)->Arg(kOccupancy)->Arg(kBoth)->ArgName("grid")->Iterations(24)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  int code = bench::run_with_table(argc, argv, kColumns, {});
  for (const auto& [grid, ms] : g_cpu) {
    double total = 0;
    std::printf("cpu per frame, 1 thread, grid %s:", grid.c_str());
    for (const char* st : kStages) std::printf(" %s %.2f ms", st, ms.at(st)), total += ms.at(st);
    std::printf(" = %.2f ms (2-core bound %.1f fps)\n", total, 2000.0 / total);
  }
  if (g_errors) std::printf("%d case(s) failed to run\n", g_errors), code = 1;
  std::printf("occupancy options: %s\n", g_occupancy_from_preset ? kOccupancyConfig : "defaults (no lwir-occupancy.json)");
  for (const auto& [name, fps] : g_fps) {
    const bool checked = name == kVariantNames[kBoth], met = fps >= kTargetFps;
    std::printf("absolute: grid %s, pipelined on %d threads: %.1f fps", name.c_str(), kThreads, fps);
    if (checked) std::printf(" (target >= %.0f: %s)", kTargetFps, met ? "yes" : "NO");
    std::printf("\n");
    const char* no_fail = std::getenv("NOCTUA_BENCH_NO_FAIL");
    if (checked && !met && !(no_fail && std::string(no_fail) == "1")) code = 1;
  }
  return code;
}
