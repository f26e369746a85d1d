// noctua-disparity: rectified stereo pairs -> left-view disparity (EXR/PFM/KITTI PNG)
// with a sidecar each, and optional colour previews.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <limits>

#include "app/batch.hpp"
#include "app/provenance.hpp"
#include "app/tool.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"
#include "io/manifest.hpp"
#include "io/sidecar.hpp"
#include "stereo/input_conversion.hpp"
#include "stereo/matcher.hpp"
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
  opt({"format", OptionType::kString, "exr", "", "Output encoding: float EXR, float PFM, KITTI 16-bit PNG",
       std::nullopt, std::nullopt, {"exr", "pfm", "kitti-png"}});
  opt({"preview", OptionType::kBool, false, "", "Also write <id>.preview.png, colour-mapped with a legend"});
  declare_options(tool.options(), "input.", stereo::InputConversion{}, "input conversion");
  for (const auto& m : stereo::matcher_registry()) m.declare(tool.options());
  tool.validator([](const OptionSet& o) {
    std::vector<std::string> v = load_options<stereo::InputConversion>(o, "input.").violations("input.");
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
  std::string output_of(size_t i) const {
    return single_file ? out : (fs::path(out) / (seq.frames[i].id + ext)).string();
  }
};

json disparity_stats(const cv::Mat& d) {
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

json process_frame(app::Tool& tool, const Job& job, size_t i, const stereo::Matcher& matcher,
                   const stereo::MatcherInfo& info, const json& options, const std::string& hash) {
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  std::string started = app::utc_now_iso8601();
  const io::Frame& f = job.seq.frames[i];
  const OptionSet& o = tool.options();
  cv::Mat left = io::read_image(f.left), right = io::read_image(f.right);
  if (left.size() != right.size())
    throw_usage("", f.right, "", "",
                "size " + std::to_string(right.cols) + "x" + std::to_string(right.rows) + " differs from left " +
                    f.left + " (" + std::to_string(left.cols) + "x" + std::to_string(left.rows) + ")");
  json camera;  // from the rectifier's sidecar when there is one
  if (auto side = io::read_sidecar(f.left); side && side->contains("camera"))
    camera = io::CameraModel::from_json((*side)["camera"], io::sidecar_path(f.left)).to_json();
  auto conv = load_options<stereo::InputConversion>(o, "input.");
  auto gray = [&](const cv::Mat& img, const std::string& path) {
    bool decoder = conv.gray == "decoder" && img.channels() > 1 && img.depth() == CV_8U;
    return decoder ? io::read_gray_like_decoder(path) : stereo::to_gray(img, path);
  };
  cv::Mat gl = gray(left, f.left), gr = gray(right, f.right);
  if (!info.accepts_16bit) gl = stereo::to_8bit(gl, conv), gr = stereo::to_8bit(gr, conv);
  stereo::DisparityRange range{o.get_int("min_disparity"), o.get_int("max_disparity")};
  if (o.get_string("range_source") == "manifest" && f.max_disparity) range.max = *f.max_disparity;
  auto t1 = clock::now();
  cv::Mat disp = matcher.match(gl, gr, range);
  auto t2 = clock::now();

  const std::string out = job.output_of(i);
  io::DisparityEncoding enc = io::encoding_for_format(o.get_string("format"));
  io::write_disparity(out, disp, enc);
  json stats = disparity_stats(disp);
  json side{{"kind", "disparity"},
            {"frame", {{"id", f.id}, {"t", f.t ? json(*f.t) : json()}}},
            {"view", "left"},
            {"matcher", info.name},
            {"range", {{"min", range.min}, {"max", range.max}}},
            {"camera", camera},
            {"encoding", enc.to_json()},
            {"stats", stats}};
  if (o.get_bool("preview")) {
    std::string prev = fs::path(out).replace_extension(".preview.png").string();
    io::write_image(prev, viz::colorize_with_legend(disp, range.min, range.max, "px"));
    io::write_sidecar(prev, {{"kind", "preview"}, {"of", fs::path(out).filename().string()},
                             {"colormap", "turbo"}, {"range", {range.min, range.max}}, {"units", "px"},
                             {"invalid", "black"}});
  }
  auto t3 = clock::now();
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  side["timings"] = {{"read_ms", ms(t0, t1)}, {"match_ms", ms(t1, t2)}, {"write_ms", ms(t2, t3)}};
  side["provenance"] = app::provenance(tool, options, hash, {f.left, f.right}, started,
                                       std::chrono::duration<double>(t3 - t0).count());
  io::write_sidecar(out, side);  // last: its presence marks the frame complete
  return stats;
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
  job.out = o.get_string("out");
  job.ext = io::extension_for_format(o.get_string("format"));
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
  spec.outputs = [&](size_t i) {
    std::vector<std::string> outs{job.output_of(i)};
    if (o.get_bool("preview")) outs.push_back(fs::path(outs[0]).replace_extension(".preview.png").string());
    return outs;
  };
  spec.process = [&](size_t i) { return process_frame(tool, job, i, *matcher, info, options, hash); };
  app::BatchResult r = app::run_batch(tool, spec);
  std::cout << r.summary.dump(2) << "\n";
  return static_cast<int>(r.code);
}

}  // namespace

int main(int argc, char** argv) {
  return app::guarded_main("noctua-disparity", [&] { return run(argc, argv); });
}
