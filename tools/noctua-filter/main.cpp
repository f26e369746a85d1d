// noctua-filter: disparity maps -> filtered disparity maps through a chain of
// registered post-filters, each pixel's removal recorded (which filter, what value).
#include <chrono>
#include <filesystem>
#include <iostream>
#include <limits>

#include "app/batch.hpp"
#include "app/provenance.hpp"
#include "app/reproducible.hpp"
#include "app/tool.hpp"
#include "filter/filter.hpp"
#include "filter/mask_raster.hpp"
#include "io/atomic_file.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"
#include "io/manifest.hpp"
#include "io/pose_json.hpp"
#include "io/sidecar.hpp"
#include "stereo/input_conversion.hpp"
#include "stereo/pyramid.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace noctua;

namespace {

void declare(app::Tool& tool) {
  tool.io_option("disparity", "Disparity file of a single frame (camera model and level from its sidecar)");
  tool.io_option("input", "Directory of disparities <id><input_suffix> (e.g. noctua-disparity's --out)");
  tool.io_option("manifest", "Sequence manifest: frame ids, order and poses (temporal filter); with --input");
  tool.io_option("out", "Output directory (<id>.exr per frame), or a file name for a single frame");
  tool.io_option("coarse", "Single frame: disparity of the next pyramid level (multires)");
  tool.io_option("right", "Single frame: right-view disparity (lr)");
  tool.io_option("confidence_map", "Single frame: matcher confidence EXR (confidence)");
  tool.io_option("image", "Left image that guides fattening (default: the first input in the disparity's provenance)");
  tool.io_option("mask_image", "Static self-mask: image (nonzero = exclude) or polygon JSON {\"polygons\": ...}");
  tool.io_option("mask_track", "Per-frame masks: JSON {\"frames\": {\"<id>\": {\"boxes\": ..., \"polygons\": ...}}}");
  tool.positionals({"disparity"}, "DISPARITY");
  auto opt = [&](OptionSpec s) { tool.options().declare(std::move(s)); };
  opt({"chain", OptionType::kString, "fattening,blob", "",
       "Filters to run, in order, comma-separated (--list-filters)"});
  opt({"input_suffix", OptionType::kString, ".exr", "", "With --input: file name of a frame's disparity after its id"});
  opt({"coarse_suffix", OptionType::kString, ".L2.exr", "", "With --input: file name of the coarse level's disparity"});
  opt({"right_suffix", OptionType::kString, ".right.exr", "", "With --input: file name of the right-view disparity"});
  opt({"confidence_suffix", OptionType::kString, ".confidence.exr", "",
       "With --input: file name of the confidence map"});
  for (const auto& f : filter::filter_registry()) f.declare(tool.options());
  tool.validator([](const OptionSet& o) {
    std::vector<std::string> v;
    try {
      filter::parse_chain(o.get_string("chain"), "chain");
    } catch (const Error& e) {
      v.push_back(e.what());
    }
    for (const auto& f : filter::filter_registry())
      for (auto& s : f.violations(o)) v.push_back(std::move(s));
    return v;
  });
  tool.requirement([](const OptionSet& o) {
    std::vector<std::string> v;
    const bool single = !o.get_string("disparity").empty(), dir = !o.get_string("input").empty();
    if (single == dir) v.push_back("give either DISPARITY or --input DIR");
    if (o.get_string("out").empty()) v.push_back("out = \"\": an output is required (--out)");
    if (!o.get_string("manifest").empty() && !dir) v.push_back("manifest goes with --input");
    std::vector<std::string> chain;
    try {
      chain = filter::parse_chain(o.get_string("chain"), "chain");
    } catch (const Error&) {
      return v;  // the validator reported it
    }
    for (const auto& name : chain) {
      const unsigned needs = filter::find_filter(name)->needs(o);
      auto need = [&](unsigned bit, const std::string& key, const std::string& what) {
        if ((needs & bit) && single && o.get_string(key).empty())
          v.push_back("chain = " + o.get_string("chain") + ": " + name + " needs --" + key + " (" + what + ")");
      };
      need(filter::kNeedCoarse, "coarse", "the next pyramid level");
      need(filter::kNeedRight, "right", "the right-view disparity");
      need(filter::kNeedConfidence, "confidence_map", "the matcher's confidence");
      if ((needs & filter::kNeedMask) && o.get_string("mask_image").empty() && o.get_string("mask_track").empty())
        v.push_back("chain = " + o.get_string("chain") + ": mask needs --mask_image and/or --mask_track");
      if ((needs & filter::kNeedPast) && o.get_string("manifest").empty())
        v.push_back("chain = " + o.get_string("chain") + ": " + name + " needs --input with --manifest (poses)");
    }
    return v;
  });
  tool.epilog(
      "\nExamples:\n"
      "  noctua-filter disp/000000.exr --out filt/000000.exr --chain blob,streamer\n"
      "  noctua-filter --input disp/ --out filt/ --chain blob,streamer,multires --input_suffix .L1.exr\n"
      "  noctua-filter --input disp/ --manifest run/manifest.json --out filt/ --chain blob,temporal\n");
}

struct FrameFiles {
  std::string id, disparity, coarse, right, confidence;
  std::optional<Rigid> world_from_camera;
};

struct Job {
  std::vector<FrameFiles> frames;
  std::string out;
  bool single_file = false;
  std::vector<std::string> chain;
  std::vector<std::unique_ptr<filter::Filter>> filters;
  unsigned needs = 0;
  cv::Mat static_mask;  // empty, or CV_8UC1 (any size until checked)
  json static_shapes;   // polygon JSON, drawn per frame size
  std::string static_source;
  json track;           // per-frame masks, or null
  std::string track_source;
  std::string image;    // --image (single frame), or ""

  std::string base(size_t i) const {
    return single_file ? fs::path(out).replace_extension("").string() : (fs::path(out) / frames[i].id).string();
  }
  std::vector<std::string> outputs(size_t i) const {
    return {base(i) + ".exr", base(i) + ".removed.png", base(i) + ".removed.exr"};
  }
};

std::vector<FrameFiles> list_input(const OptionSet& o) {
  const std::string dir = o.get_string("input"), suffix = o.get_string("input_suffix");
  auto files = [&](const std::string& id) {
    const std::string b = (fs::path(dir) / id).string();
    return FrameFiles{id, b + suffix, b + o.get_string("coarse_suffix"), b + o.get_string("right_suffix"),
                      b + o.get_string("confidence_suffix"), std::nullopt};
  };
  std::vector<FrameFiles> out;
  if (!o.get_string("manifest").empty()) {
    const std::string m = o.get_string("manifest");
    const io::Sequence seq = io::read_manifest(m);
    const std::vector<std::optional<Rigid>> poses = io::camera_poses(seq);
    for (size_t i = 0; i < seq.frames.size(); ++i) {
      FrameFiles f = files(seq.frames[i].id);
      f.world_from_camera = poses[i];
      out.push_back(std::move(f));
    }
    return out;
  }
  for (const auto& id : io::disparity_ids(dir, suffix)) out.push_back(files(id));
  return out;
}

// Disparity scale between two maps from their sidecars: a value in `fine` equals
// the returned factor times the same point's value in `coarse`.
double coarse_scale(const json& fine, const json& coarse) {
  auto l0_factor = [](const json& s) {
    const int level = s.value("level", 0);
    const bool l0 = s.value("disparity_units", "px") == "L0 px";
    return l0 ? 1.0 : std::ldexp(1.0, level);
  };
  return l0_factor(coarse) / l0_factor(fine);
}

cv::Mat read_float_map(const std::string& path, const char* what) {
  if (!io::file_exists(path)) throw_usage("noctua-filter", path, what, path, "not found");
  cv::Mat m = io::read_image(path);
  if (m.type() != CV_32FC1) throw_usage("noctua-filter", path, what, "", "must be a one-channel float image");
  return m;
}

cv::Mat frame_mask(const Job& job, const std::string& id, cv::Size size) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
  if (!job.static_mask.empty()) {
    if (job.static_mask.size() != size)
      throw_usage("noctua-filter", job.static_source, "mask_image", "",
                  "size " + std::to_string(job.static_mask.cols) + "x" + std::to_string(job.static_mask.rows) +
                      " differs from the disparity's " + std::to_string(size.width) + "x" + std::to_string(size.height));
    mask.setTo(255, job.static_mask != 0);
  }
  if (!job.static_shapes.is_null()) filter::draw_mask_shapes(job.static_shapes, job.static_source, "", mask);
  if (!job.track.is_null()) filter::draw_frame_mask(job.track, job.track_source, id, mask);
  return mask;
}

// The left image of a frame: --image for a single frame, else the disparity's
// provenance (noctua-disparity lists the left image first).
std::string guide_image(const Job& job, const FrameFiles& f, const json& side) {
  if (!job.image.empty()) return job.image;
  const json* in = side.contains("provenance") ? &side["provenance"] : nullptr;
  if (!in || !in->contains("inputs") || !(*in)["inputs"].is_array() || (*in)["inputs"].empty() ||
      !(*in)["inputs"][0].contains("path"))
    throw_usage("noctua-filter", io::sidecar_path(f.disparity), "provenance.inputs", "missing",
                "fattening.guide = image needs the left image (--image, or a sidecar naming it)");
  return (*in)["inputs"][0]["path"].get<std::string>();
}

json process_frame(app::Tool& tool, const Job& job, size_t i, const json& options, const std::string& hash) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const std::string started = app::utc_now_iso8601();
  const FrameFiles& f = job.frames[i];
  if (!io::file_exists(f.disparity)) throw_usage("noctua-filter", f.disparity, "disparity", f.disparity, "not found");
  const cv::Mat disp = io::read_disparity(f.disparity);
  const json side = io::read_level_sidecar(f.disparity).value_or(json::object());
  std::vector<std::string> inputs{f.disparity};
  filter::FilterInputs in;
  if (side.contains("camera") && !side["camera"].is_null()) {
    const auto c = io::CameraModel::from_json(side["camera"], io::sidecar_path(f.disparity));
    in.geometry = stereo::StereoGeometry{c.fx, c.fy, c.cx, c.cy, c.baseline_m, c.doffs};
  }
  if ((job.needs & filter::kNeedGeometry) && !in.geometry)
    throw_usage("noctua-filter", io::sidecar_path(f.disparity), "camera", "missing",
                "the chain's range/temporal filters need the disparity's camera model");
  if (job.needs & filter::kNeedCoarse) {
    in.coarse = io::read_disparity(f.coarse);
    in.coarse_scale = coarse_scale(side, io::read_level_sidecar(f.coarse).value_or(json::object()));
    inputs.push_back(f.coarse);
  }
  if (job.needs & filter::kNeedRight) in.right = io::read_disparity(f.right), inputs.push_back(f.right);
  if (job.needs & filter::kNeedConfidence)
    in.confidence = read_float_map(f.confidence, "confidence_map"), inputs.push_back(f.confidence);
  if (job.needs & filter::kNeedMask) in.mask = frame_mask(job, f.id, disp.size());
  if (job.needs & filter::kNeedImage) {
    const std::string path = guide_image(job, f, side);
    in.image = stereo::pyramid_level(stereo::to_gray(io::read_image(path), path), side.value("level", 0));
    if (in.image.size() != disp.size())
      throw_usage("noctua-filter", path, "image", "", "its level " + std::to_string(side.value("level", 0)) +
                                                        " differs in size from the disparity " + f.disparity);
    inputs.push_back(path);
  }
  if (job.needs & filter::kNeedPast) {
    if (!f.world_from_camera) throw_usage("noctua-filter", "", "manifest", f.id, "frame has no pose (temporal)");
    const int n = filter::find_filter("temporal") ? tool.options().get_int("temporal.frames") : 0;
    for (int k = 1; k <= n && k <= int(i); ++k) {
      const FrameFiles& p = job.frames[i - k];
      if (!p.world_from_camera) break;
      in.past.push_back({io::read_disparity(p.disparity), f.world_from_camera->inverse() * *p.world_from_camera});
      inputs.push_back(p.disparity);
    }
  }
  std::vector<const filter::Filter*> chain;
  for (const auto& fl : job.filters) chain.push_back(fl.get());
  const auto t1 = clock::now();
  filter::ChainResult r;
  filter::run_chain(disp, chain, job.chain, in, r);
  const auto t2 = clock::now();

  json stats = json::array(), labels = json::object();
  for (size_t k = 0; k < r.stats.size(); ++k) {
    const auto& s = r.stats[k];
    stats.push_back({{"filter", s.name}, {"valid_in", s.valid_in}, {"removed", s.removed}, {"added", s.added},
                     {"changed", s.changed}, {"density_before", s.density_before},
                     {"density_after", s.density_after}});
    app::put_measured(stats.back(), "seconds", s.seconds);
    labels[std::to_string(k + 1)] = s.name;
  }
  const std::string b = job.base(i), out = b + ".exr";
  io::write_image(b + ".removed.png", r.removed_by);
  io::write_image(b + ".removed.exr", r.removed_value);
  io::write_disparity(out, r.disparity, io::DisparityEncoding::float_exr());
  const auto t3 = clock::now();
  auto ms = [](auto a, auto c) { return std::chrono::duration<double, std::milli>(c - a).count(); };
  const json prov = app::provenance(tool, options, hash, inputs, started, std::chrono::duration<double>(t3 - t0).count());
  const json timings{{"read_ms", ms(t0, t1)}, {"filter_ms", ms(t1, t2)}, {"write_ms", ms(t2, t3)}};
  json common{{"frame", side.value("frame", json{{"id", f.id}})}, {"level", side.value("level", 0)},
              {"camera", side.value("camera", json())}, {"provenance", prov}};
  app::put_measured(common, "timings", timings);
  json lab = common, val = common, main = common;
  lab.update({{"kind", "removal_labels"}, {"of", fs::path(out).filename().string()}, {"labels", labels},
              {"encoding", {{"type", "uint8"}, {"kept", 0}}}});
  val.update({{"kind", "removed_disparity"}, {"of", fs::path(out).filename().string()},
              {"units", side.value("disparity_units", "px")}, {"invalid", "nan"}});
  main.update({{"kind", "disparity"}, {"view", "left"}, {"disparity_units", side.value("disparity_units", "px")},
               {"encoding", io::DisparityEncoding::float_exr().to_json()}, {"filters", stats},
               {"filtered_from", f.disparity}});
  if (side.contains("matcher")) main["matcher"] = side["matcher"];
  io::write_sidecar(b + ".removed.png", lab);
  io::write_sidecar(b + ".removed.exr", val);
  io::write_sidecar(out, main);  // last: marks the frame complete
  return stats;
}

int run(int argc, char** argv) {
  app::Tool tool("noctua-filter", "Remove false range data from disparity maps with a chain of post-filters");
  declare(tool);
  bool* list = tool.action_flag("--list-filters", "List the registered filters and exit");
  if (auto code = tool.parse(argc, argv)) return *code;
  if (*list) {
    for (const auto& f : filter::filter_registry()) std::cout << f.name << "\t" << f.description << "\n";
    return 0;
  }
  const OptionSet& o = tool.options();
  Job job;
  job.chain = filter::parse_chain(o.get_string("chain"), "chain");
  for (const auto& name : job.chain) {
    const filter::FilterInfo* info = filter::find_filter(name);
    job.filters.push_back(info->create(o));
    job.needs |= info->needs(o);
  }
  // The hash covers the chain and the options of the filters in it.
  auto relevant = [&](const std::string& key) {
    for (const auto& f : filter::filter_registry())
      if (key.rfind(f.name + ".", 0) == 0) return std::find(job.chain.begin(), job.chain.end(), f.name) != job.chain.end();
    return true;
  };
  const json options = o.output_options_json(relevant);
  const std::string hash = o.options_hash(relevant);
  if (!o.get_string("disparity").empty()) {
    job.frames.push_back({fs::path(o.get_string("disparity")).stem().string(), o.get_string("disparity"),
                          o.get_string("coarse"), o.get_string("right"), o.get_string("confidence_map"), std::nullopt});
  } else {
    job.frames = list_input(o);
  }
  if (const std::string m = o.get_string("mask_image"); !m.empty()) {
    job.static_source = m;
    if (fs::path(m).extension() == ".json") job.static_shapes = io::read_json_file(m);
    else job.static_mask = io::read_image(m);
    if (!job.static_mask.empty() && job.static_mask.channels() != 1)
      throw_usage("noctua-filter", m, "mask_image", m, "must be a one-channel image");
  }
  if (const std::string t = o.get_string("mask_track"); !t.empty()) job.track = io::read_json_file(t), job.track_source = t;
  job.image = o.get_string("image");
  job.out = o.get_string("out");
  const std::string out_ext = fs::path(job.out).extension().string();
  job.single_file = job.frames.size() == 1 && !out_ext.empty();
  if (job.single_file && out_ext != ".exr") throw_usage("noctua-filter", "", "out", job.out, "must end in .exr");
  if (!job.single_file && !out_ext.empty()) throw_usage("noctua-filter", "", "out", job.out, "several frames need a directory");

  app::BatchSpec spec;
  for (const auto& f : job.frames) spec.ids.push_back(f.id);
  spec.options_hash = hash;
  spec.outputs = [&](size_t i) { return job.outputs(i); };
  spec.inputs = [&](size_t i) {
    const FrameFiles& f = job.frames[i];
    std::vector<std::string> in{f.disparity};
    if (job.needs & filter::kNeedCoarse) in.push_back(f.coarse);
    if (job.needs & filter::kNeedRight) in.push_back(f.right);
    if (job.needs & filter::kNeedConfidence) in.push_back(f.confidence);
    if (job.needs & filter::kNeedImage) {
      try {  // the left image named by the disparity's sidecar
        in.push_back(guide_image(job, f, io::read_sidecar(f.disparity).value_or(json::object())));
      } catch (const Error&) {
        // no guide image: the frame reports it when it runs
      }
    }
    return in;
  };
  for (const char* key : {"input", "manifest", "image", "mask_image", "mask_track"})
    if (!o.get_string(key).empty()) spec.io.inputs.push_back(o.get_string(key));
  if (!job.single_file) spec.io.output_dirs = {job.out};
  spec.process = [&](size_t i) { return process_frame(tool, job, i, options, hash); };
  const app::BatchResult r = app::run_batch(tool, spec);
  std::cout << r.summary.dump(2) << "\n";
  return static_cast<int>(r.code);
}

}  // namespace

int main(int argc, char** argv) {
  return app::guarded_main("noctua-filter", [&] { return run(argc, argv); });
}
