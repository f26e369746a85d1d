#include "capture/aravis_pixel_format.hpp"

#include <arv.h>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace noctua::capture {
namespace {

TEST(AravisPixelFormat, MonoDepthsKeepTheirSignificantBits) {
  for (const auto& [name, type, bits] :
       {std::tuple{"Mono8", CV_8UC1, 8}, std::tuple{"Mono10", CV_16UC1, 10}, std::tuple{"Mono12", CV_16UC1, 12},
        std::tuple{"Mono14", CV_16UC1, 14}, std::tuple{"Mono16", CV_16UC1, 16}}) {
    const AravisPixelFormat* f = pixel_format_by_name(name);
    ASSERT_NE(f, nullptr) << name;
    EXPECT_EQ(f->cv_type, type) << name;
    EXPECT_EQ(f->bits, bits) << name;
    EXPECT_EQ(pixel_format_by_value(f->value), f) << name;
  }
  EXPECT_EQ(pixel_format_by_name("Mono14")->value, static_cast<uint32_t>(ARV_PIXEL_FORMAT_MONO_14));
}

TEST(AravisPixelFormat, BayerStaysRawAndRgbIsThreeChannels) {
  EXPECT_EQ(pixel_format_by_name("BayerRG8")->cv_type, CV_8UC1);
  EXPECT_EQ(pixel_format_by_name("BayerGB12")->cv_type, CV_16UC1);
  EXPECT_EQ(pixel_format_by_name("BayerGB12")->bits, 12);
  EXPECT_EQ(pixel_format_by_name("BayerBG16")->bits, 16);
  EXPECT_EQ(pixel_format_by_value(ARV_PIXEL_FORMAT_BAYER_GR_8)->name, std::string("BayerGR8"));
  EXPECT_EQ(pixel_format_by_name("RGB8")->cv_type, CV_8UC3);
}

TEST(AravisPixelFormat, PackedAndUnknownFormatsAreNotStoredAsDelivered) {
  for (const char* name : {"Mono12Packed", "Mono12p", "Mono10Packed", "BayerRG12p", "YUV422_8", "mono8", ""})
    EXPECT_EQ(pixel_format_by_name(name), nullptr) << name;
  EXPECT_EQ(pixel_format_by_value(ARV_PIXEL_FORMAT_MONO_12_PACKED), nullptr);
  EXPECT_EQ(pixel_format_by_value(0), nullptr);
}

}  // namespace
}  // namespace noctua::capture
