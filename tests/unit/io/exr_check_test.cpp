// check_exr_header: an EXR header that declares more than the file holds, or a data
// window over the pixel budget, is one Error before OpenEXR allocates anything.
#include <cstring>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "io/exr_check.hpp"
#include "io/image_io.hpp"
#include "io_test_util.hpp"
#include "temp_dir.hpp"

namespace noctua::io {
namespace {

using test::error_message;
using test::TempDir;
using test::write_bytes;

void put_le32(std::string& b, size_t at, int32_t v) {
  for (int k = 0; k < 4; ++k) b[at + k] = static_cast<char>((static_cast<uint32_t>(v) >> (8 * k)) & 0xff);
}

// A small float EXR written by Noctua itself, as bytes.
std::string small_exr(const TempDir& dir) {
  const std::string p = dir.file("small.exr");
  write_image(p, cv::Mat(6, 8, CV_32F, cv::Scalar(1.5)));
  return test::read_bytes(p);
}

// Offset of attribute `name`'s 4-byte size field.
size_t size_field(const std::string& b, const std::string& name, const std::string& type) {
  const size_t at = b.find(name + std::string(1, '\0') + type + std::string(1, '\0'));
  EXPECT_NE(at, std::string::npos) << name;
  return at + name.size() + 1 + type.size() + 1;
}

TEST(ExrCheck, NoctuasOwnFilesPass) {
  TempDir dir;
  write_bytes(dir.file("ok.exr"), small_exr(dir));
  EXPECT_NO_THROW(check_exr_header(dir.file("ok.exr")));
  EXPECT_EQ(read_image(dir.file("ok.exr")).at<float>(5, 7), 1.5f);
  write_bytes(dir.file("not-exr.exr"), "plain text");
  EXPECT_NO_THROW(check_exr_header(dir.file("not-exr.exr")));  // the decoder reports what it is
}

// `b` with an attribute of a type OpenEXR does not know (read as declared) first.
std::string with_opaque_attribute(std::string b, int32_t declared) {
  std::string a = std::string("x") + '\0' + "opaque" + '\0' + "    ";
  put_le32(a, a.size() - 4, declared);
  return b.insert(8, a);
}

TEST(ExrCheck, AnAttributeLargerThanTheFileIsRefused) {
  TempDir dir;
  write_bytes(dir.file("bomb.exr"), with_opaque_attribute(small_exr(dir), 1800000000));
  std::string m = error_message([&] { read_image(dir.file("bomb.exr")); }, ExitCode::kRuntime);
  EXPECT_NE(m.find("bomb.exr: corrupt EXR: attribute of 1800000000 bytes runs past the end of the file"),
            std::string::npos) << m;
  write_bytes(dir.file("negative.exr"), with_opaque_attribute(small_exr(dir), -5));
  m = error_message([&] { check_exr_header(dir.file("negative.exr")); }, ExitCode::kRuntime);
  EXPECT_NE(m.find("corrupt EXR: attribute x of negative size"), std::string::npos) << m;
}

// OpenEXR reads a known type by its layout and ignores the size field: a size that
// lies must not make the walk lose step (a fuzzer found a 1.8 GB attribute behind one).
TEST(ExrCheck, TheWalkFollowsKnownTypesAsOpenExrReadsThem) {
  TempDir dir;
  std::string b = small_exr(dir);
  put_le32(b, size_field(b, "compression", "compression"), 1800000000);
  write_bytes(dir.file("lying-size.exr"), b);
  EXPECT_NO_THROW(check_exr_header(dir.file("lying-size.exr")));
  b = small_exr(dir);
  put_le32(b, size_field(b, "channels", "chlist"), 1);  // the list itself is longer
  write_bytes(dir.file("short-chlist.exr"), b);
  EXPECT_NO_THROW(check_exr_header(dir.file("short-chlist.exr")));
}

TEST(ExrCheck, AHugeDataWindowIsOverTheBudgetBeforeOpening) {
  TempDir dir;
  std::string b = small_exr(dir);
  const size_t box = size_field(b, "dataWindow", "box2i") + 4;
  put_le32(b, box + 8, 1 << 30);   // xMax
  put_le32(b, box + 12, 1 << 30);  // yMax
  write_bytes(dir.file("window.exr"), b);
  std::string m = error_message([&] { probe_image(dir.file("window.exr")); }, ExitCode::kRuntime);
  EXPECT_NE(m.find("window.exr: cannot read image: 1073741825x1073741825x1"), std::string::npos) << m;
  EXPECT_NE(m.find("NOCTUA_IMAGE_LIMIT_MB"), std::string::npos) << m;
}

TEST(ExrCheck, ATruncatedHeaderIsRefused) {
  TempDir dir;
  const std::string b = small_exr(dir);
  write_bytes(dir.file("cut.exr"), b.substr(0, size_field(b, "channels", "chlist") - 3));
  std::string m = error_message([&] { check_exr_header(dir.file("cut.exr")); }, ExitCode::kRuntime);
  EXPECT_NE(m.find("cut.exr: corrupt EXR: header ends inside a name"), std::string::npos) << m;
}

}  // namespace
}  // namespace noctua::io
