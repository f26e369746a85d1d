#include "io/image_io.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "io/atomic_file.hpp"
#include "io/png_check.hpp"
#include "io_test_util.hpp"
#include "temp_dir.hpp"

namespace noctua::io {
namespace {

using test::error_message;
using test::TempDir;

cv::Mat random_image(int rows, int cols, int type, double lo, double hi, unsigned seed) {
  cv::Mat m(rows, cols, type);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, lo, hi);
  return m;
}

// Same type, size and bytes (NaN compares equal to the same NaN bits).
::testing::AssertionResult same_pixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type()) return ::testing::AssertionFailure() << "type " << a.type() << " vs " << b.type();
  if (a.size() != b.size())
    return ::testing::AssertionFailure() << "size " << a.size() << " vs " << b.size();
  const size_t row = a.cols * a.elemSize();
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), row) != 0) return ::testing::AssertionFailure() << "row " << y << " differs";
  return ::testing::AssertionSuccess();
}

TEST(ImageIo, Png8BitGrayRoundTrip) {
  TempDir dir;
  const cv::Mat img = random_image(31, 47, CV_8UC1, 0, 256, 1);
  const std::string path = dir.file("gray.png");
  write_image(path, img);
  const cv::Mat back = read_image(path);
  EXPECT_TRUE(same_pixels(back, img));
  const ImageInfo info = probe_image(path);
  EXPECT_EQ(info.width, 47);
  EXPECT_EQ(info.height, 31);
  EXPECT_EQ(info.channels, 1);
  EXPECT_EQ(info.depth, CV_8U);
  EXPECT_EQ(info.format, "png");
}

TEST(ImageIo, Png8BitRgbRoundTripKeepsChannelOrder) {
  TempDir dir;
  cv::Mat img = random_image(20, 30, CV_8UC3, 0, 256, 2);
  img.at<cv::Vec3b>(0, 0) = cv::Vec3b(255, 0, 10);  // R, G, B as written
  const std::string path = dir.file("rgb.png");
  write_image(path, img);
  const cv::Mat back = read_image(path);
  EXPECT_TRUE(same_pixels(back, img));
  EXPECT_EQ(back.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 0, 10));
  EXPECT_EQ(probe_image(path).channels, 3);
}

TEST(ImageIo, Png16BitKeeps14BitDataExactly) {
  TempDir dir;
  cv::Mat img = random_image(40, 64, CV_16UC1, 0, 16384, 3);
  img.at<uint16_t>(0, 0) = 0;
  img.at<uint16_t>(0, 1) = 16383;
  img.at<uint16_t>(0, 2) = 256;
  img.at<uint16_t>(0, 3) = 65535;
  const std::string path = dir.file("thermal.png");
  write_image(path, img);
  const cv::Mat back = read_image(path);
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_TRUE(same_pixels(back, img));
  EXPECT_EQ(back.at<uint16_t>(0, 1), 16383);
  EXPECT_EQ(back.at<uint16_t>(0, 3), 65535);
  double mx = 0;
  cv::minMaxLoc(back, nullptr, &mx);
  EXPECT_GT(mx, 255);
  EXPECT_EQ(probe_image(path).depth, CV_16U);
}

TEST(ImageIo, ExrFloatKeepsValuesAndNonFinite) {
  TempDir dir;
  cv::Mat img = random_image(16, 24, CV_32FC1, -100, 300, 4);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  img.at<float>(0, 0) = nan;
  img.at<float>(1, 1) = inf;
  img.at<float>(2, 2) = -inf;
  img.at<float>(3, 3) = 12.34567f;
  img.at<float>(4, 4) = 1e-7f;
  const std::string path = dir.file("disp.exr");
  write_image(path, img);
  const cv::Mat back = read_image(path);
  ASSERT_EQ(back.type(), CV_32FC1);
  ASSERT_EQ(back.size(), img.size());
  EXPECT_TRUE(std::isnan(back.at<float>(0, 0)));
  EXPECT_TRUE(std::isinf(back.at<float>(1, 1)) && back.at<float>(1, 1) > 0);
  EXPECT_TRUE(std::isinf(back.at<float>(2, 2)) && back.at<float>(2, 2) < 0);
  EXPECT_EQ(back.at<float>(3, 3), 12.34567f);  // full float, not half
  EXPECT_EQ(back.at<float>(4, 4), 1e-7f);
  int differ = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      float a = img.at<float>(y, x), b = back.at<float>(y, x);
      if (!(a == b || (std::isnan(a) && std::isnan(b)))) ++differ;
    }
  EXPECT_EQ(differ, 0);
  EXPECT_EQ(probe_image(path).format, "openexr");
}

// PFM stores rows bottom to top; a reader that forgets to flip fails here.
TEST(ImageIo, PfmReadsFloatTopRowFirst) {
  TempDir dir;
  const std::string path = dir.file("hand.pfm");
  std::string bytes = "Pf\n3 2\n-1.0\n";  // grey, little-endian
  const float rows[6] = {4, 5, std::numeric_limits<float>::infinity(),  // bottom row
                         1, 2, 3};                                      // top row
  bytes.append(reinterpret_cast<const char*>(rows), sizeof rows);
  test::write_bytes(path, bytes);
  const cv::Mat img = read_image(path);
  ASSERT_EQ(img.type(), CV_32FC1);
  ASSERT_EQ(img.size(), cv::Size(3, 2));
  EXPECT_EQ(img.at<float>(0, 0), 1.0f);
  EXPECT_EQ(img.at<float>(0, 2), 3.0f);
  EXPECT_EQ(img.at<float>(1, 0), 4.0f);
  EXPECT_TRUE(std::isinf(img.at<float>(1, 2)));
}

TEST(ImageIo, PfmFloatRoundTrip) {
  TempDir dir;
  cv::Mat img(10, 13, CV_32FC1);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) img.at<float>(y, x) = y * 100.0f + x + 0.25f;
  img.at<float>(9, 0) = std::numeric_limits<float>::infinity();
  const std::string path = dir.file("disp.pfm");
  write_image(path, img);  // header: PFM is a supported format
  const cv::Mat back = read_image(path);
  ASSERT_EQ(back.type(), CV_32FC1);
  EXPECT_TRUE(same_pixels(back, img));  // a flipped image would fail here
}

TEST(ImageIo, Tiff16BitRoundTrip) {
  TempDir dir;
  const cv::Mat img = random_image(21, 33, CV_16UC1, 0, 65536, 5);
  const std::string path = dir.file("frame.tif");
  write_image(path, img);
  EXPECT_TRUE(same_pixels(read_image(path), img));
}

TEST(ImageIo, TiffFloatRoundTrip) {
  TempDir dir;
  cv::Mat img = random_image(9, 11, CV_32FC1, -5, 5, 6);
  const std::string path = dir.file("frame.tiff");
  write_image(path, img);
  EXPECT_TRUE(same_pixels(read_image(path), img));
}

TEST(ImageIo, Pgm16BitReads) {
  TempDir dir;
  const std::string path = dir.file("cv.pgm");
  // Binary 16-bit PGM, big-endian samples: 300, 1300, 65535.
  static const char pgm[] = "P5\n3 1\n65535\n\x01\x2c\x05\x14\xff\xff";
  test::write_bytes(path, std::string(pgm, sizeof pgm - 1));
  const cv::Mat img = read_image(path);
  ASSERT_EQ(img.type(), CV_16UC1);
  EXPECT_EQ(img.at<uint16_t>(0, 0), 300);
  EXPECT_EQ(img.at<uint16_t>(0, 1), 1300);
  EXPECT_EQ(img.at<uint16_t>(0, 2), 65535);
}

TEST(ImageIo, Pgm16BitRoundTrip) {
  TempDir dir;
  const cv::Mat img = random_image(17, 19, CV_16UC1, 0, 65536, 7);
  const std::string path = dir.file("frame.pgm");
  write_image(path, img);
  EXPECT_TRUE(same_pixels(read_image(path), img));
}

TEST(ImageIo, JpegReadsWithItsSizeAndChannels) {
  TempDir dir;
  const cv::Mat img = random_image(24, 40, CV_8UC3, 0, 256, 8);
  const std::string path = dir.file("photo.jpg");
  write_image(path, img);
  const cv::Mat back = read_image(path);  // lossy: shape only
  EXPECT_EQ(back.type(), CV_8UC3);
  EXPECT_EQ(back.rows, 24);
  EXPECT_EQ(back.cols, 40);
  const cv::Mat gray = read_gray_like_decoder(path);
  EXPECT_EQ(gray.type(), CV_8UC1);
  EXPECT_EQ(gray.size(), img.size());
}

TEST(ImageIo, DecoderGrayOfAGrayPngIsThePixels) {
  TempDir dir;
  const cv::Mat img = random_image(12, 14, CV_8UC1, 0, 256, 9);
  const std::string path = dir.file("g.png");
  write_image(path, img);
  EXPECT_TRUE(same_pixels(read_gray_like_decoder(path), img));
  EXPECT_CONTAINS(error_message([&] { read_gray_like_decoder(dir.file("none.png")); }, ExitCode::kRuntime),
                  dir.file("none.png"));
}

TEST(ImageIo, MissingFileIsAnErrorNamingThePath) {
  TempDir dir;
  const std::string path = dir.file("missing.png");
  EXPECT_CONTAINS(error_message([&] { read_image(path); }, ExitCode::kRuntime), path);
  EXPECT_CONTAINS(error_message([&] { probe_image(path); }, ExitCode::kRuntime), path);
}

TEST(ImageIo, CorruptFileIsAnErrorNamingThePath) {
  TempDir dir;
  const std::string path = dir.file("corrupt.png");
  std::mt19937 rng(10);
  std::string bytes(4096, '\0');
  for (auto& c : bytes) c = static_cast<char>(rng() & 0xff);
  test::write_bytes(path, bytes);
  EXPECT_CONTAINS(error_message([&] { read_image(path); }, ExitCode::kRuntime), path);
}

TEST(ImageIo, TruncatedPngIsAnErrorNamingThePath) {
  TempDir dir;
  const std::string path = dir.file("truncated.png");
  write_image(path, random_image(64, 64, CV_8UC1, 0, 256, 11));  // noise: barely compressible
  const std::string full = test::read_bytes(path);
  ASSERT_GT(full.size(), 2000u);
  test::write_bytes(path, full.substr(0, full.size() / 2));
  EXPECT_CONTAINS(error_message([&] { read_image(path); }, ExitCode::kRuntime), path);
}

TEST(ImageIo, FloatIntoPngOrJpegIsRefused) {
  TempDir dir;
  const cv::Mat f(4, 4, CV_32FC1, cv::Scalar(1.5));
  EXPECT_CONTAINS(error_message([&] { write_image(dir.file("f.png"), f); }, ExitCode::kRuntime),
                  dir.file("f.png"));
  error_message([&] { write_image(dir.file("f.jpg"), f); }, ExitCode::kRuntime);
  EXPECT_FALSE(std::filesystem::exists(dir.file("f.png")));
  EXPECT_FALSE(test::has_temp_files(dir.path()));
}

TEST(ImageIo, UnwritableRequestsAreErrors) {
  TempDir dir;
  error_message([&] { write_image(dir.file("empty.png"), cv::Mat()); }, ExitCode::kRuntime);
  error_message([&] { write_image(dir.file("d.png"), cv::Mat(4, 4, CV_64FC1, cv::Scalar(1))); },
                ExitCode::kRuntime);
  error_message([&] { write_image(dir.file("x.unknownext"), cv::Mat(4, 4, CV_8UC1, cv::Scalar(1))); },
                ExitCode::kRuntime);
  EXPECT_FALSE(test::has_temp_files(dir.path()));
}

TEST(ImageIo, WriteIsAtomicAndOverwrites) {
  TempDir dir;
  const std::string path = dir.file("sub/dir/out.png");  // parent directories are created
  write_image(path, random_image(8, 8, CV_8UC1, 0, 256, 12));
  EXPECT_FALSE(test::has_temp_files(dir.path()));
  const cv::Mat second = random_image(5, 9, CV_8UC3, 0, 256, 13);
  write_image(path, second);
  EXPECT_TRUE(same_pixels(read_image(path), second));
  EXPECT_FALSE(test::has_temp_files(dir.path()));
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.file("sub/dir"))) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
}

TEST(ImageIo, NonContinuousViewsAreWritten) {
  TempDir dir;
  const cv::Mat big = random_image(20, 20, CV_16UC1, 0, 65536, 14);
  const cv::Mat roi = big(cv::Rect(3, 4, 7, 5));
  ASSERT_FALSE(roi.isContinuous());
  const std::string path = dir.file("roi.png");
  write_image(path, roi);
  EXPECT_TRUE(same_pixels(read_image(path), roi.clone()));
}

TEST(ImageIo, EncodePngIsLosslessAtEveryLevelAndTheLevelIsApplied) {
  // A smooth 14-bit ramp with noise: compressible, so the zlib level shows in the size.
  cv::Mat img(96, 128, CV_16UC1);
  cv::RNG rng(7);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) img.at<uint16_t>(y, x) = uint16_t(x * 100 + y * 20 + rng.uniform(0, 8));
  img.at<uint16_t>(0, 0) = 16383;
  TempDir dir;
  std::vector<unsigned char> buf;
  size_t sizes[2] = {0, 0};
  const int levels[2] = {1, 9};
  for (int i = 0; i < 2; ++i) {
    encode_png(img, levels[i], buf, "frame.png");
    sizes[i] = buf.size();
    const std::string path = dir.file("l" + std::to_string(levels[i]) + ".png");
    write_bytes_atomic(path, buf.data(), buf.size());
    EXPECT_TRUE(same_pixels(read_image(path), img)) << "level " << levels[i];
    EXPECT_TRUE(png_ends_with_iend(path));
  }
  EXPECT_LT(sizes[1], sizes[0]);  // level 9 packs tighter than level 1: the level reached zlib
  // The buffer is refilled, not appended to, and keeps its capacity.
  const size_t capacity = buf.capacity();
  encode_png(img(cv::Rect(0, 0, 16, 16)), 1, buf, "small.png");
  EXPECT_LT(buf.size(), sizes[0]);
  EXPECT_EQ(buf.capacity(), capacity);
  const std::string small = dir.file("small.png");
  write_bytes_atomic(small, buf.data(), buf.size());
  EXPECT_TRUE(same_pixels(read_image(small), img(cv::Rect(0, 0, 16, 16)).clone()));
}

TEST(ImageIo, EncodePngRefusesWhatPngCannotHold) {
  std::vector<unsigned char> buf;
  EXPECT_CONTAINS(error_message([&] { encode_png(cv::Mat(4, 4, CV_32FC1), 1, buf, "x/f.png"); }, ExitCode::kRuntime),
                  "x/f.png");
  EXPECT_CONTAINS(error_message([&] { encode_png(cv::Mat(4, 4, CV_8UC1), 0, buf, "f.png"); }, ExitCode::kRuntime),
                  "compression level 0");
}

TEST(ImageIo, PngEndsWithIendSeesTruncation) {
  TempDir dir;
  const std::string path = dir.file("a.png");
  write_image(path, cv::Mat(8, 8, CV_8UC1, cv::Scalar(3)));
  EXPECT_TRUE(png_ends_with_iend(path));
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 1);
  EXPECT_FALSE(png_ends_with_iend(path));
  EXPECT_FALSE(png_ends_with_iend(dir.file("missing.png")));
}

}  // namespace
}  // namespace noctua::io
