#pragma once
// Netpbm images read and written by Noctua itself: binary PGM/PPM (P5/P6, 8- or
// 16-bit) and PFM (Pf/PF float). OpenImageIO 2.4 has no PFM writer and reads
// 16-bit PGM sample 65535 as 65534, so these simple formats bypass it.
// Samples are returned as stored: a 14-bit PGM (maxval 16383) keeps its counts.
#include <opencv2/core.hpp>
#include <string>

namespace noctua::io {

bool is_netpbm_path(const std::string& path);  // .pgm .ppm .pnm .pfm (any case)

// Throws a runtime Error naming the file on a malformed header, a header whose
// size the file cannot hold (checked before any allocation), a PFM scale of 0 or
// NaN (its sign is the byte order), or an image over the pixel budget
// (check_pixel_budget). Only regular files are read (check_input_file).
cv::Mat read_netpbm(const std::string& path);

// Header only, with the same checks.
struct NetpbmInfo {
  int width = 0, height = 0, channels = 0, depth = 0;
};
NetpbmInfo probe_netpbm(const std::string& path);
// Writes `image` to `tmp` (caller renames): 8/16-bit 1 or 3 channels as P5/P6,
// CV_32F 1 or 3 channels as PFM (little-endian, rows bottom to top as specified).
void write_netpbm(const std::string& tmp, const std::string& path, const cv::Mat& image);

}  // namespace noctua::io
