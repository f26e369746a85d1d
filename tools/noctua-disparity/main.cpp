// noctua-disparity: rectified stereo pairs -> left-view disparity (EXR/PFM/KITTI PNG)
// with a sidecar each, and optional colour previews.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <limits>

#include "app/batch.hpp"
#include "app/provenance.hpp"
#include "app/reproducible.hpp"
#include "app/tool.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"
#include "io/manifest.hpp"
#include "io/point_cloud.hpp"
#include "io/sidecar.hpp"
#include "stereo/disparity_stage.hpp"
#include "stereo/input_conversion.hpp"
#include "stereo/matcher.hpp"
#include "stereo/pyramid.hpp"
#include "stereo/range.hpp"
#include "viz/colorize.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace noctua;

namespace {

void declare(app::Tool& tool) {
  tool.io_option("left", "Left image, or a glob of left images ('rect/left/*.png')");
  tool.io_option("right", "Right image, or a glob of right images");
  tool.io_option("manifest", "Sequence manifest JSON (instead of left/right)");
  tool.io_option("out", "Output directory (<id><ext> per frame), or a file name for a single pair");
  tool.positionals({"left", "right"}, "LEFT RIGHT");
  auto opt = [&](OptionSpec s) { tool.options().declare(std::move(s)); };
  opt({"matcher", OptionType::kString, "opencv-sgbm", "", "Stereo matcher (--list-matchers)",
       std::nullopt, std::nullopt, stereo::matcher_names()});
  opt({"min_disparity", OptionType::kInt, 0, "px", "Smallest disparity searched", -1024.0, 4096.0});
  opt({"max_disparity", OptionType::kInt, 64, "px", "Largest disparity searched", -1024.0, 8192.0});
  opt({"range_source", OptionType::kString, "manifest", "",
       "Where max_disparity comes from: a frame's manifest max_disparity when it has one, or always the option",
       std::nullopt, std::nullopt, {"manifest", "option"}});
  opt({"format", OptionType::kString, "exr", "", "Output encoding: float EXR, float PFM, KITTI 16-bit PNG (d*256, 0 invalid, a valid 0 as 1/256)",
       std::nullopt, std::nullopt, {"exr", "pfm", "kitti-png"}});
  opt({"preview", OptionType::kBool, false, "", "Also write <id>.preview.png, colour-mapped with a legend"});
  opt({"levels", OptionType::kString, "0", "",
       "Pyramid levels to compute, comma-separated in [0, 3] (several: <id>.L<k>.exr each)"});
  opt({"disparity_units", OptionType::kString, "level", "",
       "Disparity values in pixels of their pyramid level, or in L0 (input) pixels", std::nullopt, std::nullopt,
       {"level", "l0"}});
  opt({"confidence", OptionType::kBool, false, "", "Also write <id>.confidence.exr (matchers that compute one)"});
  opt({"depth", OptionType::kBool, false, "",
       "Also write <id>.depth.exr and <id>.sigma.exr (range and its 1-sigma, metres; needs a camera model)"});
  opt({"cloud", OptionType::kString, "none", "", "Also write a point cloud <id>.ply or <id>.pcd (camera frame, metres)",
       std::nullopt, std::nullopt, {"none", "ply", "pcd"}});
  opt({"cloud_encoding", OptionType::kString, "binary", "", "Point cloud encoding", std::nullopt, std::nullopt,
       {"binary", "ascii"}});
  declare_options(tool.options(), "input.", stereo::InputConversion{}, "input conversion");
  declare_options(tool.options(), stereo::kPrefilterPrefix, stereo::PrefilterOptions{}, "pre-filters");
  declare_options(tool.options(), "range.", stereo::RangeOptions{}, "range products");
  for (const auto& m : stereo::matcher_registry()) m.declare(tool.options());
  tool.validator([](const OptionSet& o) {
    std::vector<std::string> v = load_options<stereo::InputConversion>(o, "input.").violations("input.");
    for (auto& s : load_options<stereo::PrefilterOptions>(o, stereo::kPrefilterPrefix).violations()) v.push_back(s);
    for (auto& s : load_options<stereo::RangeOptions>(o, "range.").violations()) v.push_back(s);
    try {
      stereo::parse_levels(o.get_string("levels"), "levels");
    } catch (const Error& e) {
      v.push_back(e.what());
    }
    if (const auto* m = stereo::find_matcher(o.get_string("matcher")))
      for (auto& s : m->violations(o)) v.push_back(std::move(s));
    if (o.get_int("max_disparity") <= o.get_int("min_disparity"))
      v.push_back("max_disparity = " + std::to_string(o.get_int("max_disparity")) + ": must exceed min_disparity");
    return v;
  });
  tool.requirement([](const OptionSet& o) {
    std::vector<std::string> v;
    bool pair = !o.get_string("left").empty() || !o.get_string("right").empty();
    if (pair == !o.get_string("manifest").empty())
      v.push_back("give either LEFT RIGHT (--left/--right) or --manifest");
    if (pair && (o.get_string("left").empty() || o.get_string("right").empty()))
      v.push_back("left and right go together");
    if (o.get_string("out").empty()) v.push_back("out = \"\": an output is required (--out)");
    return v;
  });
  tool.epilog(
      "\nExamples:\n"
      "  noctua-disparity left.png right.png --out disp/ --matcher opencv-sgbm --max_disparity 128\n"
      "  noctua-disparity --left 'rect/left/*.png' --right 'rect/right/*.png' --out disp/ --resume\n"
      "  noctua-disparity --manifest run/manifest.json --out run/disp --format kitti-png --preview\n");
}

struct Job {
  io::Sequence seq;
  std::string out;  // directory, or file for a single pair
  bool single_file = false;
  std::string ext;
  std::vector<int> levels;
  bool preview = false, confidence = false, depth = false;
  std::string cloud;  // "none", "ply", "pcd"

  // Path of frame i's outputs at a level, without extension: <out>/<id>[.L<k>].
  std::string base(size_t i, int level) const {
    std::string b = single_file ? fs::path(out).replace_extension("").string()
                                : (fs::path(out) / seq.frames[i].id).string();
    return levels.size() > 1 ? b + ".L" + std::to_string(level) : b;
  }
  std::string disparity_of(size_t i, int level) const { return base(i, level) + ext; }
  // Every file frame i produces; the first one's sidecar marks the frame complete.
  std::vector<std::string> outputs(size_t i) const {
    std::vector<std::string> o;
    for (int l : levels) o.push_back(disparity_of(i, l));
    for (int l : levels) {
      if (preview) o.push_back(base(i, l) + ".preview.png");
      if (confidence) o.push_back(base(i, l) + ".confidence.exr");
      if (depth) o.push_back(base(i, l) + ".depth.exr"), o.push_back(base(i, l) + ".sigma.exr");
      if (cloud != "none") o.push_back(base(i, l) + "." + cloud);
    }
    return o;
  }
};

json field_stats(const cv::Mat& d) {
  size_t valid = 0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum = 0;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      float v = d.at<float>(y, x);
      if (!std::isfinite(v)) continue;
      ++valid, sum += v, lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
    }
  json s{{"pixels", d.total()}, {"valid", valid}, {"density", double(valid) / d.total()}};
  if (valid) s["min"] = lo, s["max"] = hi, s["mean"] = sum / valid;
  return s;
}

// The camera model of the level-L image (DESIGN.md: a sidecar holds the values for its image).
std::optional<io::CameraModel> camera_at_level(const std::optional<io::CameraModel>& c0, int level, cv::Size size) {
  if (!c0) return std::nullopt;
  io::CameraModel c = *c0;
  const double s = stereo::level_scale(level);
  c.fx /= s, c.fy /= s, c.doffs /= s;
  c.cx = stereo::level_coordinate(c0->cx, level);
  c.cy = stereo::level_coordinate(c0->cy, level);
  c.width = size.width, c.height = size.height;
  c.level = c0->level + level;
  return c;
}

json process_frame(app::Tool& tool, const Job& job, size_t i, const stereo::Matcher& matcher,
                   const stereo::MatcherInfo& info, const json& options, const std::string& hash) {
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  std::string started = app::utc_now_iso8601();
  const io::Frame& f = job.seq.frames[i];
  const OptionSet& o = tool.options();
  // Headers first: a decompression bomb on one side is refused before it is decoded.
  const io::ImageInfo li = io::probe_image(f.left), ri = io::probe_image(f.right);
  if (li.width != ri.width || li.height != ri.height)
    throw_usage("", f.right, "", "",
                "size " + std::to_string(ri.width) + "x" + std::to_string(ri.height) + " differs from left " +
                    f.left + " (" + std::to_string(li.width) + "x" + std::to_string(li.height) + ")");
  cv::Mat left = io::read_image(f.left), right = io::read_image(f.right);
  std::optional<io::CameraModel> camera;  // from the rectifier's sidecar when there is one
  if (auto side = io::read_sidecar(f.left); side && side->contains("camera") && !(*side)["camera"].is_null())
    camera = io::CameraModel::from_json((*side)["camera"], io::sidecar_path(f.left));
  if ((job.depth || job.cloud != "none") && !camera)
    throw_usage("", io::sidecar_path(f.left), "camera", "missing",
                "depth and point clouds need the camera model of the rectified left image");
  auto conv = load_options<stereo::InputConversion>(o, "input.");
  auto gray = [&](const cv::Mat& img, const std::string& path) {
    bool decoder = conv.gray == "decoder" && img.channels() > 1 && img.depth() == CV_8U;
    return decoder ? io::read_gray_like_decoder(path) : stereo::to_gray(img, path);
  };
  cv::Mat gl = gray(left, f.left), gr = gray(right, f.right);
  stereo::DisparityRange range{o.get_int("min_disparity"), o.get_int("max_disparity")};
  if (o.get_string("range_source") == "manifest" && f.max_disparity) range.max = *f.max_disparity;
  stereo::StageOptions stage{job.levels, o.get_string("disparity_units") == "l0", job.confidence};
  auto t1 = clock::now();
  // Per worker thread and reused frame after frame (see compute_disparity_levels).
  thread_local std::vector<stereo::LevelOutput> results;
  stereo::compute_disparity_levels(gl, gr, matcher, info, range, conv,
                                   load_options<stereo::PrefilterOptions>(o, stereo::kPrefilterPrefix), stage,
                                   results);
  auto t2 = clock::now();

  // Images first, sidecars after, the primary sidecar last: it marks the frame complete.
  std::vector<std::pair<std::string, json>> sidecars;
  io::DisparityEncoding enc = io::encoding_for_format(o.get_string("format"));
  auto range_opts = load_options<stereo::RangeOptions>(o, "range.");
  const std::string units = stage.units_l0 ? "L0 px" : "px";
  json frame_stats = json::object();
  for (const auto& r : results) {
    auto cam = camera_at_level(camera, r.level, r.disparity.size());
    json common{{"frame", {{"id", f.id}, {"t", f.t ? json(*f.t) : json()}}},
                {"level", r.level},
                {"camera", cam ? cam->to_json() : json()}};
    const std::string out = job.disparity_of(i, r.level);
    io::write_disparity(out, r.disparity, enc);
    json stats = field_stats(r.disparity);
    frame_stats["L" + std::to_string(r.level)] = stats;
    json side = common;
    side.update({{"kind", "disparity"}, {"view", "left"}, {"matcher", info.name},
                 {"range", {{"min", r.range.min}, {"max", r.range.max}, {"units", "level px"}}},
                 {"disparity_units", units},
                 {"prefilters", stereo::enabled_steps(load_options<stereo::PrefilterOptions>(o, stereo::kPrefilterPrefix))},
                 {"encoding", enc.to_json()}, {"stats", stats}});
    side["encoding"]["units"] = units;
    sidecars.emplace_back(out, side);
    const std::string b = job.base(i, r.level);
    const double s = stage.units_l0 ? stereo::level_scale(r.level) : 1.0;
    if (job.preview) {
      std::string prev = b + ".preview.png";
      io::write_image(prev, viz::colorize_with_legend(r.disparity, r.range.min * s, r.range.max * s, units));
      sidecars.emplace_back(prev, json{{"kind", "preview"}, {"of", fs::path(out).filename().string()},
                                       {"colormap", "turbo"}, {"range", {r.range.min * s, r.range.max * s}},
                                       {"units", units}, {"invalid", "black"}});
    }
    if (job.confidence) {
      if (r.confidence.empty())
        throw_usage("", "", "confidence", "true", "matcher " + info.name + " computes no confidence");
      io::write_image(b + ".confidence.exr", r.confidence);
      json c = common;
      c.update({{"kind", "confidence"}, {"of", fs::path(out).filename().string()}, {"units", "1"},
                {"range", {0, 1}}, {"invalid", "nan"}, {"stats", field_stats(r.confidence)}});
      sidecars.emplace_back(b + ".confidence.exr", c);
    }
    if (job.depth || job.cloud != "none") {
      stereo::StereoGeometry g{cam->fx, cam->fy, cam->cx, cam->cy, cam->baseline_m, cam->doffs};
      cv::Mat d_level = r.disparity / s;  // products use level pixels with the level's camera
      cv::Mat z = stereo::depth_from_disparity(d_level, g, range_opts);
      if (job.depth) {
        cv::Mat sigma = stereo::depth_sigma(z, g, range_opts.sigma_d_px);
        io::write_image(b + ".depth.exr", z);
        io::write_image(b + ".sigma.exr", sigma);
        json dz = common, ds = common;
        dz.update({{"kind", "depth"}, {"units", "m"}, {"invalid", "nan"}, {"stats", field_stats(z)},
                   {"model", "Z = fx * baseline_m / (d + doffs)"}});
        ds.update({{"kind", "depth_sigma"}, {"units", "m"}, {"invalid", "nan"}, {"stats", field_stats(sigma)},
                   {"model", "sigma_z = Z^2 * sigma_d_px / (fx * baseline_m)"}, {"sigma_d_px", range_opts.sigma_d_px}});
        sidecars.emplace_back(b + ".depth.exr", dz);
        sidecars.emplace_back(b + ".sigma.exr", ds);
      }
      if (job.cloud != "none") {
        stereo::PointCloud pc = stereo::points_from_depth(z, stereo::pyramid_level(gl, r.level), g);
        std::string path = b + "." + job.cloud;
        io::write_point_cloud(path, pc.xyz, pc.intensity, io::cloud_encoding_from_name(o.get_string("cloud_encoding")));
        json c = common;
        c.update({{"kind", "point_cloud"}, {"frame_of_points", "camera (x right, y down, z forward)"},
                  {"units", "m"}, {"points", pc.xyz.size()}, {"intensity", "grey level of the left image"}});
        sidecars.emplace_back(path, c);
      }
    }
  }
  auto t3 = clock::now();
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  json prov = app::provenance(tool, options, hash, {f.left, f.right}, started,
                              std::chrono::duration<double>(t3 - t0).count());
  json timings{{"read_ms", ms(t0, t1)}, {"match_ms", ms(t1, t2)}, {"write_ms", ms(t2, t3)}};
  for (size_t k = sidecars.size(); k-- > 0;) {  // reverse: the primary disparity's sidecar last
    sidecars[k].second["provenance"] = prov;
    app::put_measured(sidecars[k].second, "timings", timings);
    io::write_sidecar(sidecars[k].first, sidecars[k].second);
  }
  return frame_stats;
}

int run(int argc, char** argv) {
  app::Tool tool("noctua-disparity", "Compute left-view disparity from rectified stereo pairs");
  declare(tool);
  bool* list = tool.action_flag("--list-matchers", "List the registered matchers and exit");
  if (auto code = tool.parse(argc, argv)) return *code;
  if (*list) {
    for (const auto& m : stereo::matcher_registry())
      std::cout << m.name << "\t" << m.description << "\n";
    return 0;
  }
  const OptionSet& o = tool.options();
  const stereo::MatcherInfo& info = *stereo::find_matcher(o.get_string("matcher"));
  auto matcher = info.create(o);
  // The hash covers the options that shape this matcher's output, not other matchers'.
  auto relevant = [&](const std::string& key) {
    for (const auto& m : stereo::matcher_registry())
      if (key.rfind(m.prefix, 0) == 0) return m.name == info.name;
    return true;
  };
  json options = o.output_options_json(relevant);
  std::string hash = o.options_hash(relevant);

  Job job;
  job.seq = !o.get_string("manifest").empty() ? io::read_manifest(o.get_string("manifest"))
                                              : io::sequence_from_globs(o.get_string("left"), o.get_string("right"));
  if (o.get_string("range_source") == "manifest")  // a manifest value stands in for the option: same range
    for (const auto& f : job.seq.frames)
      if (f.max_disparity) {
        o.check_value("max_disparity", *f.max_disparity, job.seq.source + ": frame " + f.id);
        if (*f.max_disparity <= o.get_int("min_disparity"))
          throw_usage(job.seq.source + ": frame " + f.id, "", "max_disparity", std::to_string(*f.max_disparity),
                      "must exceed min_disparity (" + std::to_string(o.get_int("min_disparity")) + ")");
      }
  job.out = o.get_string("out");
  job.ext = io::extension_for_format(o.get_string("format"));
  job.levels = stereo::parse_levels(o.get_string("levels"), "levels");
  job.preview = o.get_bool("preview");
  job.confidence = o.get_bool("confidence");
  job.depth = o.get_bool("depth");
  job.cloud = o.get_string("cloud");
  std::string out_ext = fs::path(job.out).extension().string();
  job.single_file = job.seq.frames.size() == 1 && !out_ext.empty();
  if (job.single_file && out_ext != job.ext)
    throw_usage("noctua-disparity", "", "out", job.out,
                "extension does not match format " + o.get_string("format") + " (" + job.ext + ")");
  if (!job.single_file && !out_ext.empty() && job.seq.frames.size() > 1)
    throw_usage("noctua-disparity", "", "out", job.out, "several frames need an output directory");
  tool.log().debug("effective configuration: " + o.effective_json().dump());

  app::BatchSpec spec;
  for (const auto& f : job.seq.frames) spec.ids.push_back(f.id);
  spec.options_hash = hash;
  spec.outputs = [&](size_t i) { return job.outputs(i); };
  spec.inputs = [&](size_t i) { return std::vector<std::string>{job.seq.frames[i].left, job.seq.frames[i].right}; };
  if (!o.get_string("manifest").empty()) spec.io.inputs.push_back(o.get_string("manifest"));
  if (!job.single_file) spec.io.output_dirs = {job.out};
  spec.process = [&](size_t i) { return process_frame(tool, job, i, *matcher, info, options, hash); };
  app::BatchResult r = app::run_batch(tool, spec);
  std::cout << r.summary.dump(2) << "\n";
  return static_cast<int>(r.code);
}

}  // namespace

int main(int argc, char** argv) {
  return app::guarded_main("noctua-disparity", [&] { return run(argc, argv); });
}
