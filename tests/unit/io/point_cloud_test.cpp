#include "io/point_cloud.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include <gtest/gtest.h>

#include "io/atomic_file.hpp"
#include "io_test_util.hpp"
#include "temp_dir.hpp"

namespace noctua::io {
namespace {

using test::error_message;
using test::TempDir;
namespace fs = std::filesystem;

using Points = std::vector<cv::Point3f>;

// Values that a lossy text format would not round-trip.
Points awkward_points() {
  return {{1.0f / 3.0f, -2.5f, 7.0f},
          {-0.0f, 1e-20f, 123456.789f},
          {std::numeric_limits<float>::max(), std::numeric_limits<float>::denorm_min(), 0.1f}};
}
const std::vector<float> kIntensity{0.0f, 65535.0f, 0.123456789f};

std::string header_of(const std::string& bytes, const std::string& last_line) {
  const size_t end = bytes.find(last_line);
  return end == std::string::npos ? "" : bytes.substr(0, end + last_line.size());
}

// Little-endian float decoded independently of the library.
float le_float(const std::string& bytes, size_t offset) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + offset);
  const uint32_t u = b[0] | b[1] << 8 | b[2] << 16 | static_cast<uint32_t>(b[3]) << 24;
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

void expect_same_bits(const Points& a, const Points& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i)
    EXPECT_EQ(std::memcmp(&a[i], &b[i], sizeof(cv::Point3f)), 0)
        << i << ": " << a[i] << " vs " << b[i];
}

TEST(PointCloud, AsciiPlyBytesAreExact) {
  TempDir dir;
  const std::string path = dir.file("c.ply");
  write_ply(path, {{1.5f, -2.0f, 3.25f}, {0.1f, 0.0f, 10.0f}}, {255.0f, 0.5f}, CloudEncoding::kAscii);
  EXPECT_EQ(test::read_bytes(path),
            "ply\n"
            "format ascii 1.0\n"
            "comment noctua camera frame: x right, y down, z forward; metres\n"
            "element vertex 2\n"
            "property float x\n"
            "property float y\n"
            "property float z\n"
            "property float intensity\n"
            "end_header\n"
            "1.5 -2 3.25 255\n"
            "0.100000001 0 10 0.5\n");
}

TEST(PointCloud, AsciiPcdBytesAreExactWithoutIntensity) {
  TempDir dir;
  const std::string path = dir.file("c.pcd");
  write_pcd(path, {{1.5f, -2.0f, 3.25f}}, {}, CloudEncoding::kAscii);
  EXPECT_EQ(test::read_bytes(path),
            "# .PCD v0.7 - Point Cloud Data file format\n"
            "VERSION 0.7\n"
            "FIELDS x y z\n"
            "SIZE 4 4 4\n"
            "TYPE F F F\n"
            "COUNT 1 1 1\n"
            "WIDTH 1\n"
            "HEIGHT 1\n"
            "VIEWPOINT 0 0 0 1 0 0 0\n"
            "POINTS 1\n"
            "DATA ascii\n"
            "1.5 -2 3.25\n");
}

TEST(PointCloud, BinaryPlyIsLittleEndianFloatsAfterTheHeader) {
  TempDir dir;
  const std::string path = dir.file("c.ply");
  const Points p = awkward_points();
  write_ply(path, p, kIntensity, CloudEncoding::kBinary);
  const std::string bytes = test::read_bytes(path);
  const std::string header = header_of(bytes, "end_header\n");
  ASSERT_FALSE(header.empty());
  EXPECT_EQ(header,
            "ply\n"
            "format binary_little_endian 1.0\n"
            "comment noctua camera frame: x right, y down, z forward; metres\n"
            "element vertex 3\n"
            "property float x\n"
            "property float y\n"
            "property float z\n"
            "property float intensity\n"
            "end_header\n");
  ASSERT_EQ(bytes.size(), header.size() + 3 * 16);
  for (size_t i = 0; i < p.size(); ++i) {
    const size_t o = header.size() + 16 * i;
    EXPECT_EQ(le_float(bytes, o), p[i].x);
    EXPECT_EQ(le_float(bytes, o + 4), p[i].y);
    EXPECT_EQ(le_float(bytes, o + 8), p[i].z);
    EXPECT_EQ(le_float(bytes, o + 12), kIntensity[i]);
  }
}

TEST(PointCloud, BinaryPcdIsLittleEndianFloatsAfterTheHeader) {
  TempDir dir;
  const std::string path = dir.file("c.pcd");
  const Points p = awkward_points();
  write_pcd(path, p, kIntensity, CloudEncoding::kBinary);
  const std::string bytes = test::read_bytes(path);
  const std::string header = header_of(bytes, "DATA binary\n");
  EXPECT_EQ(header,
            "# .PCD v0.7 - Point Cloud Data file format\n"
            "VERSION 0.7\n"
            "FIELDS x y z intensity\n"
            "SIZE 4 4 4 4\n"
            "TYPE F F F F\n"
            "COUNT 1 1 1 1\n"
            "WIDTH 3\n"
            "HEIGHT 1\n"
            "VIEWPOINT 0 0 0 1 0 0 0\n"
            "POINTS 3\n"
            "DATA binary\n");
  ASSERT_EQ(bytes.size(), header.size() + 3 * 16);
  EXPECT_EQ(le_float(bytes, header.size() + 16 + 8), p[1].z);
  EXPECT_EQ(le_float(bytes, header.size() + 32 + 12), kIntensity[2]);
}

struct Case {
  bool pcd;
  CloudEncoding encoding;
  bool with_intensity;
};

class PointCloudRoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(PointCloudRoundTrip, ReadsBackEveryBit) {
  const Case c = GetParam();
  TempDir dir;
  const std::string path = dir.file(c.pcd ? "c.pcd" : "c.ply");
  const Points p = awkward_points();
  const std::vector<float> in = c.with_intensity ? kIntensity : std::vector<float>{};
  if (c.pcd) write_pcd(path, p, in, c.encoding);
  else write_ply(path, p, in, c.encoding);
  const CloudFile f = c.pcd ? read_pcd(path) : read_ply(path);
  EXPECT_EQ(f.encoding, c.encoding);
  expect_same_bits(f.xyz, p);
  ASSERT_EQ(f.intensity.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) EXPECT_EQ(f.intensity[i], in[i]);
}

TEST_P(PointCloudRoundTrip, EmptyCloudIsAValidFileWithZeroPoints) {
  const Case c = GetParam();
  TempDir dir;
  const std::string path = dir.file(c.pcd ? "empty.pcd" : "empty.ply");
  const std::vector<float> no_intensity;
  if (c.pcd) write_pcd(path, {}, no_intensity, c.encoding);
  else write_ply(path, {}, no_intensity, c.encoding);
  const std::string bytes = test::read_bytes(path);
  if (c.pcd) {
    EXPECT_CONTAINS(bytes, "\nWIDTH 0\nHEIGHT 1\n");
    EXPECT_CONTAINS(bytes, "\nPOINTS 0\n");
  } else {
    EXPECT_CONTAINS(bytes, "\nelement vertex 0\n");
    EXPECT_EQ(bytes.substr(bytes.size() - 11), "end_header\n");
  }
  const CloudFile f = c.pcd ? read_pcd(path) : read_ply(path);
  EXPECT_TRUE(f.xyz.empty());
  EXPECT_TRUE(f.intensity.empty());
}

TEST_P(PointCloudRoundTrip, SameInputGivesSameBytes) {
  const Case c = GetParam();
  TempDir dir;
  const std::string a = dir.file(c.pcd ? "a.pcd" : "a.ply"), b = dir.file(c.pcd ? "b.pcd" : "b.ply");
  const std::vector<float> in = c.with_intensity ? kIntensity : std::vector<float>{};
  for (const auto& path : {a, b}) write_point_cloud(path, awkward_points(), in, c.encoding);
  EXPECT_EQ(test::read_bytes(a), test::read_bytes(b));
}

INSTANTIATE_TEST_SUITE_P(
    AllFormats, PointCloudRoundTrip,
    ::testing::Values(Case{false, CloudEncoding::kAscii, false}, Case{false, CloudEncoding::kAscii, true},
                      Case{false, CloudEncoding::kBinary, false}, Case{false, CloudEncoding::kBinary, true},
                      Case{true, CloudEncoding::kAscii, false}, Case{true, CloudEncoding::kAscii, true},
                      Case{true, CloudEncoding::kBinary, false}, Case{true, CloudEncoding::kBinary, true}),
    [](const ::testing::TestParamInfo<Case>& i) {
      return std::string(i.param.pcd ? "Pcd" : "Ply") +
             (i.param.encoding == CloudEncoding::kAscii ? "Ascii" : "Binary") +
             (i.param.with_intensity ? "Intensity" : "Xyz");
    });

TEST(PointCloud, WritesAtomicallyIntoNewDirectories) {
  TempDir dir;
  const std::string path = dir.file("a/b/cloud.ply");
  write_ply(path, awkward_points(), {}, CloudEncoding::kBinary);
  EXPECT_TRUE(file_exists(path));
  write_ply(path, {{1, 2, 3}}, {}, CloudEncoding::kBinary);  // overwrite replaces the whole file
  EXPECT_EQ(read_ply(path).xyz.size(), 1u);
  EXPECT_FALSE(test::has_temp_files(dir.path()));
}

TEST(PointCloud, IntensityOfTheWrongSizeIsAUsageErrorAndWritesNothing) {
  TempDir dir;
  const std::string path = dir.file("c.pcd");
  const std::string m =
      error_message([&] { write_pcd(path, awkward_points(), {1.0f}, CloudEncoding::kAscii); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, path);
  EXPECT_CONTAINS(m, "intensity has 1 values for 3 points");
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(test::has_temp_files(dir.path()));
}

TEST(PointCloud, WriterIsChosenByExtension) {
  TempDir dir;
  write_point_cloud(dir.file("a.PLY"), {{1, 2, 3}}, {}, CloudEncoding::kAscii);
  write_point_cloud(dir.file("a.pcd"), {{1, 2, 3}}, {}, CloudEncoding::kAscii);
  EXPECT_EQ(test::read_bytes(dir.file("a.PLY")).rfind("ply\n", 0), 0u);
  EXPECT_EQ(test::read_bytes(dir.file("a.pcd")).rfind("# .PCD v0.7", 0), 0u);
  const std::string m = error_message(
      [&] { write_point_cloud(dir.file("a.xyz"), {{1, 2, 3}}, {}, CloudEncoding::kAscii); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "point cloud files end in .ply or .pcd");
}

TEST(PointCloud, EncodingNames) {
  EXPECT_EQ(cloud_encoding_from_name("ascii"), CloudEncoding::kAscii);
  EXPECT_EQ(cloud_encoding_from_name("binary"), CloudEncoding::kBinary);
  EXPECT_STREQ(cloud_encoding_name(CloudEncoding::kBinary), "binary");
  const std::string m = error_message([] { cloud_encoding_from_name("binary_compressed"); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "encoding = binary_compressed: must be ascii or binary");
}

TEST(PointCloud, ReadersRejectTruncatedAndForeignFiles) {
  TempDir dir;
  const std::string ply = dir.file("c.ply"), pcd = dir.file("c.pcd");
  write_ply(ply, awkward_points(), kIntensity, CloudEncoding::kBinary);
  write_pcd(pcd, awkward_points(), kIntensity, CloudEncoding::kBinary);
  const std::string ply_bytes = test::read_bytes(ply), pcd_bytes = test::read_bytes(pcd);

  test::write_bytes(ply, ply_bytes.substr(0, ply_bytes.size() - 1));
  EXPECT_CONTAINS(error_message([&] { read_ply(ply); }, ExitCode::kRuntime), "truncated point data");
  test::write_bytes(ply, ply_bytes + "x");
  EXPECT_CONTAINS(error_message([&] { read_ply(ply); }, ExitCode::kRuntime), "unexpected bytes");
  test::write_bytes(pcd, pcd_bytes.substr(0, 40));
  EXPECT_CONTAINS(error_message([&] { read_pcd(pcd); }, ExitCode::kRuntime), pcd);

  test::write_bytes(ply, "ply\nformat binary_big_endian 1.0\nelement vertex 0\nend_header\n");
  EXPECT_CONTAINS(error_message([&] { read_ply(ply); }, ExitCode::kRuntime), "unsupported PLY format");
  test::write_bytes(ply, "ply\nformat ascii 1.0\nelement vertex 1\nproperty uchar red\nend_header\n1\n");
  EXPECT_CONTAINS(error_message([&] { read_ply(ply); }, ExitCode::kRuntime), "unsupported PLY property type");
  test::write_bytes(ply, "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                         "property float z\nend_header\n1 2 3\n4 5\n");
  EXPECT_CONTAINS(error_message([&] { read_ply(ply); }, ExitCode::kRuntime), "at point 1");
  test::write_bytes(pcd, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\n"
                         "HEIGHT 1\nPOINTS 0\nDATA binary_compressed\n");
  EXPECT_CONTAINS(error_message([&] { read_pcd(pcd); }, ExitCode::kRuntime), "unsupported PCD DATA");
  test::write_bytes(pcd, "not a cloud\n");
  EXPECT_CONTAINS(error_message([&] { read_pcd(pcd); }, ExitCode::kRuntime), "unsupported PCD header line");
  EXPECT_CONTAINS(error_message([&] { read_ply(dir.file("missing.ply")); }, ExitCode::kRuntime), "missing.ply");
}

}  // namespace
}  // namespace noctua::io
