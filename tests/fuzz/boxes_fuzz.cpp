// noctua-detect --boxes: the box file through io::read_json_file and
// detect::boxes_from_json, then the depth of every box on a small disparity
// (detect::roi_depth), as the tool does per frame.
#include "core/error.hpp"
#include "detect/roi_depth.hpp"
#include "fuzz_input.hpp"
#include "io/json_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace noctua;
  const std::string path = fuzz::write_input(fuzz::as_text(data, size), ".json");
  try {
    const auto boxes = detect::boxes_from_json(io::read_json_file(path), path);
    // 32x24 level-1 disparity: a ramp with an invalid corner.
    cv::Mat disp(24, 32, CV_32FC1);
    for (int r = 0; r < disp.rows; ++r)
      for (int c = 0; c < disp.cols; ++c) disp.at<float>(r, c) = r < 4 && c < 4 ? NAN : 1.0f + 0.5f * c;
    stereo::StereoGeometry g;
    g.fx = g.fy = 200;
    g.cx = 16;
    g.cy = 12;
    g.baseline_m = 0.1;
    const cv::Rect centre(10, 0, 12, 24);
    for (const auto& [id, list] : boxes)
      for (const auto& b : list) detect::roi_depth(disp, 1, g, b, detect::RoiDepthOptions{}, centre);
  } catch (const Error&) {
  }
  return 0;
}
