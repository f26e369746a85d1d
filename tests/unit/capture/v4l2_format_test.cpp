#include "capture/v4l2_format.hpp"

#include <linux/videodev2.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <gtest/gtest.h>

#include "expect_error.hpp"

namespace noctua::capture {
namespace {

using test::error_message;

V4l2IntervalRange fps(uint32_t hz) { return V4l2IntervalRange::discrete({1, hz}); }

V4l2SizeOffer size(uint32_t w, uint32_t h, std::vector<V4l2IntervalRange> intervals = {}) {
  return {V4l2SizeRange::discrete(w, h), std::move(intervals)};
}

V4l2FormatOffer offer(uint32_t fourcc, std::vector<V4l2SizeOffer> sizes, bool emulated = false) {
  V4l2FormatOffer o;
  o.fourcc = fourcc;
  o.description = "test " + fourcc_display(fourcc);
  o.emulated = emulated;
  o.sizes = std::move(sizes);
  return o;
}

CameraConfig request(const std::string& pixel_format, std::optional<int> w = {}, std::optional<int> h = {},
                     std::optional<double> hz = {}) {
  CameraConfig c;
  c.name = "left";
  c.backend = "v4l2";
  c.id = "/dev/video7";
  c.pixel_format = pixel_format;
  c.width = w;
  c.height = h;
  c.frame_rate_hz = hz;
  return c;
}

// A webcam-like device: GREY and YUYV at two sizes, MJPG up to 1280x720.
std::vector<V4l2FormatOffer> webcam() {
  return {offer(V4L2_PIX_FMT_MJPEG, {size(1280, 720, {fps(30), fps(15)}), size(640, 480, {fps(30)})}),
          offer(V4L2_PIX_FMT_YUYV, {size(640, 480, {fps(30), fps(15)}), size(320, 240, {fps(60), fps(30)})}),
          offer(V4L2_PIX_FMT_GREY, {size(640, 480, {fps(30), fps(15)}), size(320, 240, {fps(60), fps(30)})})};
}

void expect_choice(const V4l2Choice& c, uint32_t fourcc, uint32_t w, uint32_t h, V4l2Fraction interval) {
  EXPECT_EQ(fourcc_display(c.fourcc), fourcc_display(fourcc));
  EXPECT_EQ(c.width, w);
  EXPECT_EQ(c.height, h);
  ASSERT_TRUE(c.interval.has_value());
  EXPECT_EQ(c.interval->numerator, interval.numerator);
  EXPECT_EQ(c.interval->denominator, interval.denominator);
}

TEST(V4l2Fourcc, NamesRoundTripWithTheTrailingSpaceOptional) {
  EXPECT_EQ(fourcc_from_name("Y16"), uint32_t(V4L2_PIX_FMT_Y16));
  EXPECT_EQ(fourcc_from_name("Y16 "), uint32_t(V4L2_PIX_FMT_Y16));
  EXPECT_EQ(fourcc_from_name("GREY"), uint32_t(V4L2_PIX_FMT_GREY));
  EXPECT_EQ(fourcc_name(V4L2_PIX_FMT_Y10), "Y10 ");
  EXPECT_EQ(fourcc_display(V4L2_PIX_FMT_Y10), "Y10");
  EXPECT_EQ(fourcc_from_name("Mono16"), 0u);
  EXPECT_EQ(fourcc_from_name(""), 0u);
  EXPECT_TRUE(is_supported_v4l2_format(V4L2_PIX_FMT_UYVY));
  EXPECT_FALSE(is_supported_v4l2_format(V4L2_PIX_FMT_NV12));
}

TEST(V4l2Negotiate, ExactRequestIsTaken) {
  expect_choice(negotiate_v4l2_format(webcam(), {}, request("YUYV", 320, 240, 60)), V4L2_PIX_FMT_YUYV, 320, 240,
                {1, 60});
  expect_choice(negotiate_v4l2_format(webcam(), {}, request("GREY", 640, 480, 15)), V4L2_PIX_FMT_GREY, 640, 480,
                {1, 15});
}

TEST(V4l2Negotiate, BestPrefersDeepMonoThenRawColourThenCompressed) {
  auto offers = webcam();
  EXPECT_EQ(fourcc_display(negotiate_v4l2_format(offers, {}, request("")).fourcc), "GREY");
  offers.push_back(offer(V4L2_PIX_FMT_Y10, {size(640, 480, {fps(30)})}));
  offers.push_back(offer(V4L2_PIX_FMT_Y12, {size(640, 480, {fps(30)})}));
  EXPECT_EQ(fourcc_display(negotiate_v4l2_format(offers, {}, request("")).fourcc), "Y12");
  // Without mono, raw colour beats MJPG.
  const std::vector<V4l2FormatOffer> colour = {offer(V4L2_PIX_FMT_MJPEG, {size(640, 480)}),
                                               offer(V4L2_PIX_FMT_RGB24, {size(640, 480)}),
                                               offer(V4L2_PIX_FMT_UYVY, {size(640, 480)})};
  EXPECT_EQ(fourcc_display(negotiate_v4l2_format(colour, {}, request("")).fourcc), "UYVY");
}

TEST(V4l2Negotiate, BestPrefersNativeFormatsOverLibv4l2Emulation) {
  const std::vector<V4l2FormatOffer> offers = {offer(V4L2_PIX_FMT_MJPEG, {size(640, 480)}),
                                               offer(V4L2_PIX_FMT_RGB24, {size(640, 480)}, true),
                                               offer(V4L2_PIX_FMT_Y16, {size(640, 480)}, true)};
  const V4l2Choice c = negotiate_v4l2_format(offers, {}, request(""));
  EXPECT_EQ(fourcc_display(c.fourcc), "MJPG");
  EXPECT_FALSE(c.emulated);
  EXPECT_TRUE(negotiate_v4l2_format(offers, {}, request("RGB3")).emulated);
}

TEST(V4l2Negotiate, NearestSizeWithTiesToTheLargerImage) {
  const auto offers = webcam();
  EXPECT_EQ(negotiate_v4l2_format(offers, {}, request("MJPG", 700, 500)).width, 640u);
  // |960 - 640| + |600 - 480| = |960 - 1280| + |600 - 720|: the larger wins.
  const V4l2Choice tie = negotiate_v4l2_format(offers, {}, request("MJPG", 960, 600));
  EXPECT_EQ(tie.width, 1280u);
  EXPECT_EQ(tie.height, 720u);
  // Only a width given: the height follows the nearest width's size.
  const V4l2Choice w_only = negotiate_v4l2_format(offers, {}, request("GREY", 300));
  EXPECT_EQ(w_only.width, 320u);
  EXPECT_EQ(w_only.height, 240u);
}

TEST(V4l2Negotiate, NearestIntervalByRateWithTiesToTheFaster) {
  const std::vector<V4l2FormatOffer> offers = {
      offer(V4L2_PIX_FMT_GREY, {size(640, 480, {fps(60), fps(50), fps(30), fps(25)})})};
  EXPECT_EQ(negotiate_v4l2_format(offers, {}, request("GREY", 640, 480, 27)).interval->denominator, 25u);
  EXPECT_EQ(negotiate_v4l2_format(offers, {}, request("GREY", 640, 480, 40)).interval->denominator, 50u);
  EXPECT_EQ(negotiate_v4l2_format(offers, {}, request("GREY", 640, 480, 1000)).interval->denominator, 60u);
  EXPECT_EQ(negotiate_v4l2_format(offers, {}, request("GREY", 640, 480, 1)).interval->denominator, 25u);
}

TEST(V4l2Negotiate, StepwiseAndContinuousSizes) {
  V4l2SizeOffer stepwise{{V4l2SizeRange::Kind::kStepwise, 16, 1920, 8, 16, 1080, 2}, {fps(30)}};
  const std::vector<V4l2FormatOffer> offers = {offer(V4L2_PIX_FMT_Y16, {stepwise})};
  // 1001 -> 16 + 123 * 8; 701 is halfway between 700 and 702: the larger.
  V4l2Choice c = negotiate_v4l2_format(offers, {}, request("Y16", 1001, 701));
  EXPECT_EQ(c.width, 1000u);
  EXPECT_EQ(c.height, 702u);
  c = negotiate_v4l2_format(offers, {}, request("Y16", 4000, 8));
  EXPECT_EQ(c.width, 1920u);
  EXPECT_EQ(c.height, 16u);
  // Left out, with a current size off the grid: the largest.
  c = negotiate_v4l2_format(offers, {V4L2_PIX_FMT_Y16, 1001, 701, {}}, request("Y16"));
  EXPECT_EQ(c.width, 1920u);
  EXPECT_EQ(c.height, 1080u);
  // On the grid: kept.
  c = negotiate_v4l2_format(offers, {V4L2_PIX_FMT_Y16, 1000, 702, {}}, request("Y16"));
  EXPECT_EQ(c.width, 1000u);
  EXPECT_EQ(c.height, 702u);

  V4l2SizeOffer continuous{{V4l2SizeRange::Kind::kContinuous, 16, 1920, 1, 16, 1080, 1}, {}};
  c = negotiate_v4l2_format({offer(V4L2_PIX_FMT_GREY, {continuous})}, {}, request("GREY", 1001, 701));
  EXPECT_EQ(c.width, 1001u);
  EXPECT_EQ(c.height, 701u);
  EXPECT_FALSE(c.interval.has_value());  // no intervals enumerated, none asked for
}

TEST(V4l2Negotiate, StepwiseAndContinuousIntervals) {
  // k / 120 s for k = 1 .. 120.
  V4l2SizeOffer stepwise{V4l2SizeRange::discrete(640, 480),
                         {{V4l2IntervalRange::Kind::kStepwise, {1, 120}, {1, 1}, {1, 120}}}};
  const std::vector<V4l2FormatOffer> offers = {offer(V4L2_PIX_FMT_GREY, {stepwise})};
  // 50 Hz lies between 2/120 (60 Hz) and 3/120 (40 Hz), 10 Hz from each: the faster.
  expect_choice(negotiate_v4l2_format(offers, {}, request("GREY", 640, 480, 50)), V4L2_PIX_FMT_GREY, 640, 480, {1, 60});
  // 7 Hz: 17/120 (7.06 Hz) beats 18/120 (6.67 Hz).
  expect_choice(negotiate_v4l2_format(offers, {}, request("GREY", 640, 480, 7)), V4L2_PIX_FMT_GREY, 640, 480,
                {17, 120});
  // Left out, current interval on the grid: kept; off the grid: the fastest.
  expect_choice(negotiate_v4l2_format(offers, {V4L2_PIX_FMT_GREY, 640, 480, V4l2Fraction{1, 24}}, request("GREY")),
                V4L2_PIX_FMT_GREY, 640, 480, {1, 24});
  expect_choice(negotiate_v4l2_format(offers, {V4L2_PIX_FMT_GREY, 640, 480, V4l2Fraction{1, 7}}, request("GREY")),
                V4L2_PIX_FMT_GREY, 640, 480, {1, 120});

  V4l2SizeOffer continuous{V4l2SizeRange::discrete(640, 480),
                           {{V4l2IntervalRange::Kind::kContinuous, {1, 100}, {1, 1}, {1, 1}}}};
  const std::vector<V4l2FormatOffer> cont = {offer(V4L2_PIX_FMT_GREY, {continuous})};
  expect_choice(negotiate_v4l2_format(cont, {}, request("GREY", 640, 480, 29.97)), V4L2_PIX_FMT_GREY, 640, 480,
                {100, 2997});
  expect_choice(negotiate_v4l2_format(cont, {}, request("GREY", 640, 480, 500)), V4L2_PIX_FMT_GREY, 640, 480, {1, 100});
}

TEST(V4l2Negotiate, LeftOutSettingsKeepTheDeviceCurrentOnes) {
  const V4l2Current current{V4L2_PIX_FMT_YUYV, 320, 240, V4l2Fraction{1, 60}};
  // The best format, GREY, offers the current size and interval: both kept.
  expect_choice(negotiate_v4l2_format(webcam(), current, request("")), V4L2_PIX_FMT_GREY, 320, 240, {1, 60});
  // MJPG offers neither 320x240 nor 60 fps at its largest size: largest and fastest.
  expect_choice(negotiate_v4l2_format(webcam(), current, request("MJPG")), V4L2_PIX_FMT_MJPEG, 1280, 720, {1, 30});
}

TEST(V4l2Negotiate, UnenumeratedSizesAndIntervalsPassTheRequestOn) {
  const std::vector<V4l2FormatOffer> offers = {offer(V4L2_PIX_FMT_GREY, {})};
  expect_choice(negotiate_v4l2_format(offers, {V4L2_PIX_FMT_GREY, 752, 480, {}}, request("GREY", {}, 400, 25)),
                V4L2_PIX_FMT_GREY, 752, 400, {1, 25});
}

TEST(V4l2Negotiate, ExplicitFormatNotOfferedListsTheOffers) {
  const std::string m =
      error_message([] { negotiate_v4l2_format(webcam(), {}, request("Y16", 640, 480)); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "camera left: /dev/video7: pixel_format = Y16: not offered");
  EXPECT_CONTAINS(m, "MJPG (test MJPG) 1280x720 @ 30, 15 fps, 640x480 @ 30 fps");
  EXPECT_CONTAINS(m, "YUYV (test YUYV) 640x480 @ 30, 15 fps, 320x240 @ 60, 30 fps");
  EXPECT_CONTAINS(m, "GREY");
}

TEST(V4l2Negotiate, UnknownFormatNamesListWhatIsSupported) {
  const std::string m = error_message([] { negotiate_v4l2_format(webcam(), {}, request("Mono16")); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m,
                  "pixel_format = Mono16: not a V4L2 pixel format this backend converts "
                  "(Y16, Y12, Y10, GREY, YUYV, UYVY, RGB3, BGR3, MJPG); the V4L2 name of Mono16 is Y16");
  EXPECT_CONTAINS(error_message([] { negotiate_v4l2_format(webcam(), {}, request("NV12")); }, ExitCode::kUsage),
                  "pixel_format = NV12: not a V4L2 pixel format this backend converts");
}

TEST(V4l2Negotiate, BestFailsWhenNothingSupportedIsOffered) {
  const std::vector<V4l2FormatOffer> offers = {offer(V4L2_PIX_FMT_NV12, {size(640, 480, {fps(30)})})};
  const std::string m = error_message([&] { negotiate_v4l2_format(offers, {}, request("")); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "NV12 (test NV12, not supported) 640x480 @ 30 fps");
}

// ---- conversions -----------------------------------------------------------

V4l2Layout layout(uint32_t fourcc, uint32_t w, uint32_t h, uint32_t bpl) { return {fourcc, w, h, bpl}; }

// Rows of `bpl` bytes: pixel bytes from `fill(x_byte, y)`, padding 0xEE.
std::vector<uint8_t> buffer(uint32_t row_bytes, uint32_t bpl, uint32_t h, uint8_t (*fill)(uint32_t, uint32_t)) {
  std::vector<uint8_t> b(size_t(bpl) * h, 0xEE);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < row_bytes; ++x) b[size_t(y) * bpl + x] = fill(x, y);
  return b;
}

uint8_t pattern(uint32_t x, uint32_t y) { return uint8_t(x * 7 + y * 31 + 1); }

TEST(V4l2Convert, GreyHonoursRowPaddingAndRejectsShortBuffers) {
  const auto l = layout(V4L2_PIX_FMT_GREY, 5, 3, 8);
  const auto b = buffer(5, 8, 3, pattern);
  EXPECT_EQ(v4l2_min_bytes(l), 2u * 8 + 5);  // the last row's padding may be left out
  cv::Mat out;
  ASSERT_TRUE(convert_v4l2_frame(b.data(), v4l2_min_bytes(l), l, out));
  ASSERT_EQ(out.type(), CV_8UC1);
  ASSERT_EQ(out.size(), cv::Size(5, 3));
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) EXPECT_EQ(out.at<uint8_t>(y, x), pattern(x, y)) << x << "," << y;
  EXPECT_FALSE(convert_v4l2_frame(b.data(), v4l2_min_bytes(l) - 1, l, out));
}

TEST(V4l2Convert, ZeroBytesPerLineMeansPackedRows) {
  const auto b = buffer(4, 4, 2, pattern);
  cv::Mat out;
  ASSERT_TRUE(convert_v4l2_frame(b.data(), b.size(), layout(V4L2_PIX_FMT_GREY, 4, 2, 0), out));
  EXPECT_EQ(out.at<uint8_t>(1, 3), pattern(3, 1));
}

TEST(V4l2Convert, SixteenBitContainersAreLittleEndianAndKeepTheirDepth) {
  for (uint32_t fourcc : {V4L2_PIX_FMT_Y10, V4L2_PIX_FMT_Y12, V4L2_PIX_FMT_Y16}) {
    const auto l = layout(fourcc, 3, 2, 10);  // 6 bytes of pixels + 4 of padding
    const auto b = buffer(6, 10, 2, pattern);
    cv::Mat out;
    ASSERT_TRUE(convert_v4l2_frame(b.data(), b.size(), l, out));
    ASSERT_EQ(out.type(), CV_16UC1);
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 3; ++x)
        EXPECT_EQ(out.at<uint16_t>(y, x), pattern(2 * x, y) | (pattern(2 * x + 1, y) << 8)) << fourcc_display(fourcc);
    EXPECT_EQ(v4l2_output_type(fourcc), CV_16UC1);
  }
  EXPECT_EQ(v4l2_bit_depth(V4L2_PIX_FMT_Y10), 10);
  EXPECT_EQ(v4l2_bit_depth(V4L2_PIX_FMT_Y12), 12);
  EXPECT_EQ(v4l2_bit_depth(V4L2_PIX_FMT_Y16), 16);
  EXPECT_EQ(v4l2_bit_depth(V4L2_PIX_FMT_GREY), 8);
  // A Y10 sample is delivered unshifted: 0x03ff stays 1023.
  const uint8_t y10[] = {0xff, 0x03, 0x00, 0x02};
  cv::Mat out;
  ASSERT_TRUE(convert_v4l2_frame(y10, 4, layout(V4L2_PIX_FMT_Y10, 2, 1, 4), out));
  EXPECT_EQ(out.at<uint16_t>(0, 0), 1023);
  EXPECT_EQ(out.at<uint16_t>(0, 1), 512);
}

TEST(V4l2Convert, YuvGivesTheLumaPlane) {
  const uint8_t yuyv[] = {10, 100, 11, 200, 12, 101, 13, 201};
  const uint8_t uyvy[] = {100, 10, 200, 11, 101, 12, 201, 13};
  for (auto [fourcc, data] : {std::pair{V4L2_PIX_FMT_YUYV, yuyv}, std::pair{V4L2_PIX_FMT_UYVY, uyvy}}) {
    cv::Mat out;
    ASSERT_TRUE(convert_v4l2_frame(data, 8, layout(fourcc, 2, 2, 4), out));
    ASSERT_EQ(out.type(), CV_8UC1);
    EXPECT_EQ(out.at<uint8_t>(0, 0), 10);
    EXPECT_EQ(out.at<uint8_t>(0, 1), 11);
    EXPECT_EQ(out.at<uint8_t>(1, 0), 12);
    EXPECT_EQ(out.at<uint8_t>(1, 1), 13);
  }
}

TEST(V4l2Convert, ColourIsRgbOrder) {
  const uint8_t pixels[] = {1, 2, 3, 4, 5, 6, 0xEE, 0xEE};  // 2 pixels + 2 bytes padding
  cv::Mat rgb, bgr;
  ASSERT_TRUE(convert_v4l2_frame(pixels, 6, layout(V4L2_PIX_FMT_RGB24, 2, 1, 8), rgb));
  ASSERT_TRUE(convert_v4l2_frame(pixels, 6, layout(V4L2_PIX_FMT_BGR24, 2, 1, 8), bgr));
  ASSERT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.at<cv::Vec3b>(0, 1), cv::Vec3b(4, 5, 6));
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(3, 2, 1));
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 1), cv::Vec3b(6, 5, 4));
}

cv::Mat gradient(int w, int h);

TEST(V4l2Convert, ReusesTheCallersImage) {
  const auto l = layout(V4L2_PIX_FMT_GREY, 64, 32, 64);
  const auto b = buffer(64, 64, 32, pattern);
  cv::Mat out(32, 64, CV_8UC1);
  const uint8_t* before = out.data;
  ASSERT_TRUE(convert_v4l2_frame(b.data(), b.size(), l, out));
  EXPECT_EQ(out.data, before);
  std::vector<uint8_t> j;
  ASSERT_TRUE(cv::imencode(".jpg", gradient(64, 32), j));
  ASSERT_TRUE(convert_v4l2_frame(j.data(), j.size(), layout(V4L2_PIX_FMT_MJPEG, 64, 32, 0), out));
  EXPECT_EQ(out.data, before);
}

TEST(V4l2Convert, BytesPerLineShorterThanARowIsALayoutError) {
  const uint8_t b[16] = {};
  cv::Mat out;
  error_message([&] { convert_v4l2_frame(b, 16, layout(V4L2_PIX_FMT_Y16, 4, 2, 6), out); }, ExitCode::kRuntime);
}

std::vector<uint8_t> jpeg_of(const cv::Mat& grey) {
  std::vector<uint8_t> j;
  EXPECT_TRUE(cv::imencode(".jpg", grey, j, {cv::IMWRITE_JPEG_QUALITY, 90}));
  return j;
}

cv::Mat gradient(int w, int h) {
  cv::Mat m(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<uint8_t>(y, x) = uint8_t(x * 2 + y * 3);  // smooth: JPEG keeps it close
  return m;
}

TEST(V4l2Convert, MjpgDecodesToGreyAndToleratesZeroPadding) {
  const cv::Mat src = gradient(48, 32);
  std::vector<uint8_t> j = jpeg_of(src);
  const cv::Mat reference = cv::imdecode(j, cv::IMREAD_GRAYSCALE);
  j.resize(j.size() + 100, 0);  // a driver's zero padding after EOI
  cv::Mat out;
  ASSERT_TRUE(convert_v4l2_frame(j.data(), j.size(), layout(V4L2_PIX_FMT_MJPEG, 48, 32, 0), out));
  ASSERT_EQ(out.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(out, reference, cv::NORM_INF), 0);
  EXPECT_LE(cv::norm(out, src, cv::NORM_INF), 16);  // it is the picture, up to JPEG loss
}

TEST(V4l2Convert, ColourMjpgGivesItsLuma) {
  cv::Mat colour;
  cv::merge(
      std::vector<cv::Mat>{gradient(48, 32), cv::Mat(32, 48, CV_8UC1, cv::Scalar(40)), cv::Mat(255 - gradient(48, 32))},
      colour);
  std::vector<uint8_t> j;
  ASSERT_TRUE(cv::imencode(".jpg", colour, j));
  cv::Mat out;
  ASSERT_TRUE(convert_v4l2_frame(j.data(), j.size(), layout(V4L2_PIX_FMT_MJPEG, 48, 32, 0), out));
  ASSERT_EQ(out.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(out, cv::imdecode(j, cv::IMREAD_GRAYSCALE), cv::NORM_INF), 0);
}

TEST(V4l2Convert, MjpgWithoutHuffmanTablesDecodes) {
  // UVC cameras send motion JPEG without DHT segments (the standard tables are implied).
  const cv::Mat src = gradient(48, 32);
  const std::vector<uint8_t> j = jpeg_of(src);
  std::vector<uint8_t> stripped = {j[0], j[1]};
  for (size_t i = 2; i + 4 <= j.size();) {
    ASSERT_EQ(j[i], 0xff);
    const uint8_t marker = j[i + 1];
    if (marker == 0xda) {  // start of scan: the rest is entropy-coded data and EOI
      stripped.insert(stripped.end(), j.begin() + long(i), j.end());
      break;
    }
    const size_t len = (size_t(j[i + 2]) << 8) | j[i + 3];
    if (marker != 0xc4) stripped.insert(stripped.end(), j.begin() + long(i), j.begin() + long(i + 2 + len));
    i += 2 + len;
  }
  ASSERT_LT(stripped.size(), j.size());
  cv::Mat out;
  ASSERT_TRUE(convert_v4l2_frame(stripped.data(), stripped.size(), layout(V4L2_PIX_FMT_MJPEG, 48, 32, 0), out));
  EXPECT_EQ(cv::norm(out, cv::imdecode(j, cv::IMREAD_GRAYSCALE), cv::NORM_INF), 0);
}

TEST(V4l2Convert, BrokenMjpgIsIncompleteAndNeverTheLastFrame) {
  const std::vector<uint8_t> j = jpeg_of(gradient(48, 32));
  const auto l = layout(V4L2_PIX_FMT_MJPEG, 48, 32, 0);
  cv::Mat out;
  ASSERT_TRUE(convert_v4l2_frame(j.data(), j.size(), l, out));       // `out` now holds a good frame
  EXPECT_FALSE(convert_v4l2_frame(j.data(), j.size() / 2, l, out));  // cut short: no EOI
  // A marker inside the entropy-coded data, as a lost USB packet can leave.
  std::vector<uint8_t> hit = j;
  hit[hit.size() - 20] = 0xff;
  hit[hit.size() - 19] = 0xd0;
  EXPECT_FALSE(convert_v4l2_frame(hit.data(), hit.size(), l, out));
  std::vector<uint8_t> garbage = {0xff, 0xd8, 1, 2, 3, 4, 5, 6, 0xff, 0xd9};
  EXPECT_FALSE(convert_v4l2_frame(garbage.data(), garbage.size(), l, out));
  EXPECT_FALSE(convert_v4l2_frame(j.data(), j.size(), layout(V4L2_PIX_FMT_MJPEG, 64, 32, 0), out));  // other size
  EXPECT_FALSE(convert_v4l2_frame(j.data(), 0, l, out));
}

}  // namespace
}  // namespace noctua::capture
