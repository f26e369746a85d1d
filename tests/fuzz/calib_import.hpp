#pragma once
// The calibration importers (lib/calib/calibration_formats.hpp), as
// noctua-calibrate --import.format runs them: each file read with
// io::read_text_file, the importer, then the calibration JSON the tool writes and,
// for formats that have one, the export back. An input holding "\n%%\n" is two
// files (OpenCV intrinsics.yml + extrinsics.yml, ROS left + right camera_info).
#include <string>
#include <vector>

#include "calib/calibration_formats.hpp"
#include "calib/calibration_json.hpp"
#include "core/error.hpp"
#include "fuzz_input.hpp"
#include "io/atomic_file.hpp"

namespace noctua::fuzz {

enum class CalibFormat { kOpenCvYaml, kRos, kKalibr, kMiddlebury, kKitti };

inline void import_calibration(CalibFormat format, std::string_view data) {
  const SplitInput in = split_input(data);
  std::vector<calib::TextFile> files;
  files.push_back({write_input(in.first, ".yml", 0), ""});
  if (in.has_second) files.push_back({write_input(in.second, ".yml", 1), ""});
  try {
    for (auto& f : files) f.text = io::read_text_file(f.path);
    // noctua-calibrate's defaults, but an image size so that intrinsics.yml alone imports.
    calib::ImportOptions options;
    options.size = cv::Size(640, 480);
    calib::Calibration c;
    switch (format) {
      case CalibFormat::kOpenCvYaml: c = calib::import_opencv_yaml(files, options); break;
      case CalibFormat::kRos: c = calib::import_ros(files[0], files.size() > 1 ? &files[1] : nullptr); break;
      case CalibFormat::kKalibr: c = calib::import_kalibr(files[0]); break;
      case CalibFormat::kMiddlebury: c = calib::import_middlebury(files[0]); break;
      case CalibFormat::kKitti: c = calib::import_kitti(files[0], options); break;
    }
    calib::calibration_to_json(c).dump();
    switch (format) {
      case CalibFormat::kOpenCvYaml: calib::export_opencv_yaml(c); break;
      case CalibFormat::kRos: calib::export_ros(c); break;
      case CalibFormat::kKalibr: calib::export_kalibr(c); break;
      default: break;
    }
  } catch (const Error&) {
  }
}

}  // namespace noctua::fuzz
