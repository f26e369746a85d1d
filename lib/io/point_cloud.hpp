#pragma once
// Point-cloud files: PLY and PCD, ASCII or binary, each point x y z (float,
// metres) and optionally a float "intensity". The writers take plain arrays, so io
// knows nothing of stereo; stereo::PointCloud's two vectors go in as they are.
//
// Intensity is a float scalar property, not uchar red/green/blue: it carries 8-bit,
// 16-bit (thermal) and float intensities unchanged, and viewers (CloudCompare,
// pcl_viewer, Open3D via its tensor API) colour a scalar field with a colour map of
// the user's choosing. A grey RGB triple would lose 16-bit data and fix the map.
//
// Files are deterministic: the same points give the same bytes. Binary data is
// little-endian on every host (PLY binary_little_endian 1.0; PCD "DATA binary",
// which PCL reads in host order, i.e. little-endian on x86 and ARM). ASCII floats are
// printed "%.9g" — the shortest fixed format that round-trips every float exactly,
// so ASCII and binary files hold the same values.
//
// PLY header:                          PCD header (v0.7):
//   ply                                  # .PCD v0.7 - Point Cloud Data file format
//   format binary_little_endian 1.0      VERSION 0.7
//     (or: format ascii 1.0)             FIELDS x y z intensity   (or: x y z)
//   comment noctua camera frame ...      SIZE 4 4 4 4
//   element vertex N                     TYPE F F F F
//   property float x                     COUNT 1 1 1 1
//   property float y                     WIDTH N
//   property float z                     HEIGHT 1
//   property float intensity  (optional) VIEWPOINT 0 0 0 1 0 0 0
//   end_header                           POINTS N
//                                        DATA binary   (or: DATA ascii)
// An empty cloud is a valid file with N = 0.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace noctua::io {

enum class CloudEncoding { kAscii, kBinary };

// "ascii" / "binary" (the names used in options and in the files themselves).
const char* cloud_encoding_name(CloudEncoding e);
// Throws a usage Error for any other name.
CloudEncoding cloud_encoding_from_name(const std::string& name);

// Write atomically (temporary sibling + rename), creating parent directories.
// intensity is empty (x y z only) or has one value per point; any other size
// throws a usage Error naming the path. I/O failures throw a runtime Error.
void write_ply(const std::string& path, const std::vector<cv::Point3f>& xyz,
               const std::vector<float>& intensity, CloudEncoding encoding);
void write_pcd(const std::string& path, const std::vector<cv::Point3f>& xyz,
               const std::vector<float>& intensity, CloudEncoding encoding);
// write_ply or write_pcd by the path's extension (.ply / .pcd, any case); any
// other extension throws a usage Error.
void write_point_cloud(const std::string& path, const std::vector<cv::Point3f>& xyz,
                       const std::vector<float>& intensity, CloudEncoding encoding);

// What the readers return.
struct CloudFile {
  std::vector<cv::Point3f> xyz;
  std::vector<float> intensity;  // empty when the file has no intensity field
  CloudEncoding encoding = CloudEncoding::kBinary;
};

// Minimal readers for the layout above (vertex-only PLY with float x y z
// [intensity]; PCD with F/4/1 fields x y z [intensity], ascii or binary). Other
// files, truncated data or trailing bytes throw a runtime Error naming the path.
// Meant for tests and for tools reading clouds Noctua wrote, not as general readers.
CloudFile read_ply(const std::string& path);
CloudFile read_pcd(const std::string& path);

}  // namespace noctua::io
