#include "io/disparity_codec.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "io/image_io.hpp"
#include "io/sidecar.hpp"
#include "io_test_util.hpp"
#include "temp_dir.hpp"

namespace noctua::io {
namespace {

using nlohmann::json;
using test::error_message;
using test::TempDir;

const float kNaN = std::numeric_limits<float>::quiet_NaN();

cv::Mat disparity(std::initializer_list<float> values, int cols) {
  std::vector<float> v(values);
  return cv::Mat(static_cast<int>(v.size()) / cols, cols, CV_32FC1, v.data()).clone();
}

void expect_float_round_trip(const std::vector<std::string>& names) {
  TempDir dir;
  const cv::Mat d = disparity({0.0f, 12.5f, kNaN, 255.75f, 0.001f, 1000.0f}, 3);
  for (const std::string& name : names) {
    const std::string path = dir.file(name);
    write_disparity(path, d, DisparityEncoding::float_exr());
    const cv::Mat back = read_disparity(path);  // float files need no sidecar
    ASSERT_EQ(back.type(), CV_32FC1) << name;
    EXPECT_EQ(back.at<float>(0, 0), 0.0f) << name;
    EXPECT_EQ(back.at<float>(0, 1), 12.5f) << name;
    EXPECT_TRUE(std::isnan(back.at<float>(0, 2))) << name;
    EXPECT_EQ(back.at<float>(1, 0), 255.75f) << name;
    EXPECT_EQ(back.at<float>(1, 1), 0.001f) << name;
    EXPECT_EQ(back.at<float>(1, 2), 1000.0f) << name;
  }
}

TEST(DisparityCodec, FloatRoundTripWithNaNInvalid) { expect_float_round_trip({"d.exr", "d.tif"}); }

// --format pfm writes .pfm (extension_for_format), so write_disparity must handle it.
TEST(DisparityCodec, FloatPfmRoundTrip) { expect_float_round_trip({"d.pfm"}); }

TEST(DisparityCodec, FloatInfinityDecodesAsNaN) {
  const cv::Mat stored = disparity({std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(), 3.0f}, 3);
  const cv::Mat d = decode_disparity(stored, DisparityEncoding::float_exr(), "x.exr");
  EXPECT_TRUE(std::isnan(d.at<float>(0, 0)));
  EXPECT_TRUE(std::isnan(d.at<float>(0, 1)));
  EXPECT_EQ(d.at<float>(0, 2), 3.0f);
}

TEST(DisparityCodec, Kitti16EncodesTimes256WithZeroInvalid) {
  const cv::Mat d = disparity({12.5f, kNaN, 1.0f / 256, 255.99f, 100.0f, 0.5f}, 3);
  const cv::Mat code = encode_disparity(d, DisparityEncoding::kitti16(), "k.png");
  ASSERT_EQ(code.type(), CV_16UC1);
  EXPECT_EQ(code.at<uint16_t>(0, 0), 3200);
  EXPECT_EQ(code.at<uint16_t>(0, 1), 0);
  EXPECT_EQ(code.at<uint16_t>(0, 2), 1);
  EXPECT_EQ(code.at<uint16_t>(1, 0), 65533);  // round(255.99 * 256)
  EXPECT_EQ(code.at<uint16_t>(1, 1), 25600);
  EXPECT_EQ(code.at<uint16_t>(1, 2), 128);

  const cv::Mat back = decode_disparity(code, DisparityEncoding::kitti16(), "k.png");
  EXPECT_EQ(back.at<float>(0, 0), 12.5f);
  EXPECT_TRUE(std::isnan(back.at<float>(0, 1)));
  EXPECT_EQ(back.at<float>(1, 1), 100.0f);
  EXPECT_NEAR(back.at<float>(1, 0), 255.99f, 0.5 / 256);
}

TEST(DisparityCodec, Kitti16FileRoundTripThroughSidecarlessExplicitEncoding) {
  TempDir dir;
  const std::string path = dir.file("kitti.png");
  const cv::Mat d = disparity({12.5f, kNaN, 3.0f, 40.25f}, 2);
  write_disparity(path, d, DisparityEncoding::kitti16());
  EXPECT_EQ(read_image(path).at<uint16_t>(0, 0), 3200);
  const cv::Mat back = read_disparity(path, DisparityEncoding::kitti16());
  EXPECT_EQ(back.at<float>(0, 0), 12.5f);
  EXPECT_TRUE(std::isnan(back.at<float>(0, 1)));
  EXPECT_EQ(back.at<float>(1, 0), 3.0f);
  EXPECT_EQ(back.at<float>(1, 1), 40.25f);
}

TEST(DisparityCodec, Kitti16RefusesValuesItCannotStore) {
  for (float bad : {-1.0f, -0.01f, 256.0f, 300.0f}) {
    const cv::Mat d = disparity({5.0f, bad}, 2);
    std::string m = error_message([&] { encode_disparity(d, DisparityEncoding::kitti16(), "out.png"); },
                                  ExitCode::kRuntime);
    EXPECT_CONTAINS(m, "out.png");
    EXPECT_CONTAINS(m, "kitti16");
  }
}

// A valid disparity of 0 (or one that rounds to 0) would read back as KITTI's
// "invalid": it is stored as the smallest positive step instead.
TEST(DisparityCodec, Kitti16StoresAValidZeroAsTheSmallestStep) {
  const cv::Mat d = disparity({0.0f, 0.001f, -0.001f, kNaN}, 2);
  const cv::Mat code = encode_disparity(d, DisparityEncoding::kitti16(), "out.png");
  EXPECT_EQ(code.at<uint16_t>(0, 0), 1);
  EXPECT_EQ(code.at<uint16_t>(0, 1), 1);
  EXPECT_EQ(code.at<uint16_t>(1, 0), 1);
  EXPECT_EQ(code.at<uint16_t>(1, 1), 0);
  const cv::Mat back = decode_disparity(code, DisparityEncoding::kitti16(), "out.png");
  EXPECT_EQ(back.at<float>(0, 0), 1.0f / 256);
  EXPECT_TRUE(std::isnan(back.at<float>(1, 1)));
}

TEST(DisparityCodec, PngDivisorMiddleburyStyle) {
  const DisparityEncoding mb = DisparityEncoding::png_divisor(4);
  cv::Mat stored(1, 3, CV_8UC1);
  stored.at<uint8_t>(0, 0) = 0;
  stored.at<uint8_t>(0, 1) = 100;
  stored.at<uint8_t>(0, 2) = 255;
  const cv::Mat d = decode_disparity(stored, mb, "gt.png");
  EXPECT_TRUE(std::isnan(d.at<float>(0, 0)));
  EXPECT_EQ(d.at<float>(0, 1), 25.0f);
  EXPECT_EQ(d.at<float>(0, 2), 63.75f);

  const cv::Mat code = encode_disparity(disparity({25.0f, kNaN, 63.75f}, 3), mb, "gt.png");
  ASSERT_EQ(code.type(), CV_8UC1);
  EXPECT_EQ(code.at<uint8_t>(0, 0), 100);
  EXPECT_EQ(code.at<uint8_t>(0, 1), 0);
  EXPECT_EQ(code.at<uint8_t>(0, 2), 255);
  EXPECT_THROW(encode_disparity(disparity({64.0f}, 1), mb, "gt.png"), Error);  // 256 > 255

  // 16-bit storage decodes with the same rule.
  cv::Mat s16(1, 2, CV_16UC1);
  s16.at<uint16_t>(0, 0) = 1000;
  s16.at<uint16_t>(0, 1) = 0;
  const cv::Mat d16 = decode_disparity(s16, DisparityEncoding::png_divisor(16), "gt16.png");
  EXPECT_EQ(d16.at<float>(0, 0), 62.5f);
  EXPECT_TRUE(std::isnan(d16.at<float>(0, 1)));
}

TEST(DisparityCodec, DecodeRefusesMismatchedStorage) {
  const cv::Mat ints(2, 2, CV_16UC1, cv::Scalar(5));
  const cv::Mat floats(2, 2, CV_32FC1, cv::Scalar(5));
  const cv::Mat bytes(2, 2, CV_8UC1, cv::Scalar(5));
  EXPECT_THROW(decode_disparity(ints, DisparityEncoding::float_exr(), "a.png"), Error);
  EXPECT_THROW(decode_disparity(floats, DisparityEncoding::kitti16(), "a.exr"), Error);
  EXPECT_THROW(decode_disparity(bytes, DisparityEncoding::kitti16(), "a.png"), Error);
  EXPECT_THROW(decode_disparity(cv::Mat(2, 2, CV_16UC3, cv::Scalar(1, 2, 3)), DisparityEncoding::kitti16(), "a.png"),
               Error);
}

TEST(DisparityCodec, WriteChecksTheExtension) {
  TempDir dir;
  const cv::Mat d = disparity({1.0f, 2.0f}, 2);
  EXPECT_THROW(write_disparity(dir.file("a.png"), d, DisparityEncoding::float_exr()), Error);
  EXPECT_THROW(write_disparity(dir.file("a.exr"), d, DisparityEncoding::kitti16()), Error);
  EXPECT_FALSE(std::filesystem::exists(dir.file("a.png")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("a.exr")));
}

TEST(DisparityCodec, IntegerPngWithoutEncodingIsAUsageErrorNeverAGuess) {
  TempDir dir;
  const std::string path = dir.file("gt.png");
  write_image(path, cv::Mat(4, 4, CV_16UC1, cv::Scalar(3200)));
  std::string m = error_message([&] { read_disparity(path); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, path);
  EXPECT_CONTAINS(m, "encoding");
  write_image(path, cv::Mat(4, 4, CV_8UC1, cv::Scalar(100)));
  error_message([&] { read_disparity(path); }, ExitCode::kUsage);
}

TEST(DisparityCodec, ReadUsesTheSidecarEncodingBlock) {
  TempDir dir;
  const std::string path = dir.file("gt.png");
  cv::Mat stored(1, 2, CV_8UC1);
  stored.at<uint8_t>(0, 0) = 100;
  stored.at<uint8_t>(0, 1) = 0;
  write_image(path, stored);
  write_sidecar(path, json{{"encoding", DisparityEncoding::png_divisor(4).to_json()}});
  cv::Mat d = read_disparity(path);
  EXPECT_EQ(d.at<float>(0, 0), 25.0f);
  EXPECT_TRUE(std::isnan(d.at<float>(0, 1)));

  // The shared manifest form works in a sidecar too.
  write_sidecar(path, json{{"encoding", {{"type", "png"}, {"divisor", 16}, {"invalid", 0}}}});
  EXPECT_EQ(read_disparity(path).at<float>(0, 0), 6.25f);

  // An explicit encoding wins over the sidecar.
  EXPECT_EQ(read_disparity(path, DisparityEncoding::png_divisor(2)).at<float>(0, 0), 50.0f);

  // A sidecar without an encoding block is no help for an integer file.
  write_sidecar(path, json{{"tool", "x"}});
  error_message([&] { read_disparity(path); }, ExitCode::kUsage);
}

TEST(DisparityCodec, WriteThenReadKitti16WithSidecar) {
  TempDir dir;
  const std::string path = dir.file("out.png");
  write_disparity(path, disparity({12.5f, kNaN}, 2), DisparityEncoding::kitti16());
  write_sidecar(path, json{{"encoding", DisparityEncoding::kitti16().to_json()}});
  const cv::Mat d = read_disparity(path);
  EXPECT_EQ(d.at<float>(0, 0), 12.5f);
  EXPECT_TRUE(std::isnan(d.at<float>(0, 1)));
}

TEST(DisparityEncoding, JsonRoundTrip) {
  for (const DisparityEncoding& e :
       {DisparityEncoding::float_exr(), DisparityEncoding::kitti16(), DisparityEncoding::png_divisor(4)}) {
    const json j = e.to_json();
    EXPECT_EQ(j["units"], "px");
    const DisparityEncoding back = DisparityEncoding::from_json(j, "side.json");
    EXPECT_EQ(back.type, e.type);
    EXPECT_EQ(back.scale, e.scale);
    EXPECT_EQ(back.invalid, e.invalid);
  }
  EXPECT_EQ(DisparityEncoding::float_exr().to_json()["invalid"], "nan");
  EXPECT_EQ(DisparityEncoding::kitti16().to_json()["scale"], 256.0);
}

TEST(DisparityEncoding, FromJsonAcceptsTheManifestForm) {
  const DisparityEncoding e =
      DisparityEncoding::from_json(json::parse(R"({"type": "png", "divisor": 16, "invalid": 0})"), "manifest.json");
  EXPECT_EQ(e.type, "png");
  EXPECT_EQ(e.scale, 16.0);
  EXPECT_EQ(e.invalid, 0.0);
  const DisparityEncoding e8 = DisparityEncoding::from_json(json::parse(R"({"type": "png8", "divisor": 4})"), "m.json");
  EXPECT_EQ(e8.type, "png");
  EXPECT_EQ(e8.scale, 4.0);
}

TEST(DisparityEncoding, FromJsonRejectsBadBlocks) {
  std::string m = error_message([&] { DisparityEncoding::from_json(json{{"type", "png"}}, "m.json"); },
                                ExitCode::kUsage);  // no divisor: never a guess
  EXPECT_CONTAINS(m, "m.json");
  EXPECT_CONTAINS(m, "encoding.scale");
  m = error_message([&] { DisparityEncoding::from_json(json{{"type", "jpeg"}}, "m.json"); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "encoding.type = jpeg");
  m = error_message([&] { DisparityEncoding::from_json(json{{"type", "png"}, {"divisor", "4"}}, "m.json"); },
                    ExitCode::kUsage);
  EXPECT_CONTAINS(m, "encoding.divisor");
  error_message([&] { DisparityEncoding::from_json(json{{"type", "png"}, {"divisor", -4}}, "m.json"); },
                ExitCode::kUsage);
  error_message([&] { DisparityEncoding::from_json(json("kitti16"), "m.json"); }, ExitCode::kUsage);
  error_message([&] { DisparityEncoding::from_json(json::object(), "m.json"); }, ExitCode::kUsage);
}

TEST(DisparityEncoding, ParseCommandLineText) {
  EXPECT_EQ(DisparityEncoding::parse("float", "--gt-encoding").type, "float");
  EXPECT_EQ(DisparityEncoding::parse("kitti16", "--gt-encoding").scale, 256.0);
  const DisparityEncoding p = DisparityEncoding::parse("png:4", "--gt-encoding");
  EXPECT_EQ(p.type, "png");
  EXPECT_EQ(p.scale, 4.0);
  EXPECT_EQ(p.invalid, 0.0);
  EXPECT_EQ(DisparityEncoding::parse("png:2.5", "--gt-encoding").scale, 2.5);
  for (const char* bad : {"bogus", "png", "png:", "png:0", "png:-4", "png:4x", "PNG:4", ""}) {
    std::string m = error_message([&] { DisparityEncoding::parse(bad, "--gt-encoding"); }, ExitCode::kUsage);
    EXPECT_CONTAINS(m, "--gt-encoding");
  }
}

TEST(DisparityEncoding, FormatNames) {
  EXPECT_EQ(encoding_for_format("kitti-png").type, "kitti16");
  EXPECT_EQ(encoding_for_format("exr").type, "float");
  EXPECT_EQ(extension_for_format("pfm"), ".pfm");
  EXPECT_EQ(extension_for_format("kitti-png"), ".png");
  EXPECT_EQ(extension_for_format("exr"), ".exr");
}

}  // namespace
}  // namespace noctua::io
