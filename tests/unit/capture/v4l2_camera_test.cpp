#include "capture/v4l2_camera.hpp"

#include <gtest/gtest.h>

#include "expect_error.hpp"

namespace noctua::capture {
namespace {

using test::error_message;

CameraConfig v4l2_config(const std::string& path) {
  CameraConfig c;
  c.name = "left";
  c.backend = "v4l2";
  c.id = path;
  return c;
}

TEST(V4l2Camera, MissingDeviceNamesThePath) {
  const std::string m =
      error_message([] { open_v4l2_camera(v4l2_config("/dev/video-noctua-missing")); }, ExitCode::kRuntime);
  EXPECT_CONTAINS(m, "camera left: /dev/video-noctua-missing: cannot open the V4L2 device: No such file or directory");
}

TEST(V4l2Camera, ANodeOfAnotherKindIsNotAV4l2Device) {
  const std::string m = error_message([] { open_v4l2_camera(v4l2_config("/dev/null")); }, ExitCode::kRuntime);
  EXPECT_CONTAINS(m, "camera left: /dev/null: not a V4L2 device");
}

TEST(V4l2Camera, SettingsV4l2CannotTakeAreRefusedBeforeOpening) {
  // The path does not exist: the refusal comes first, as a usage error.
  CameraConfig c = v4l2_config("/dev/video-noctua-missing");
  c.gain_db = 6;
  EXPECT_CONTAINS(error_message([&] { open_v4l2_camera(c); }, ExitCode::kUsage),
                  "camera left: /dev/video-noctua-missing: gain_db = 6: V4L2 gain (V4L2_CID_GAIN) is in device units");
  c.gain_db.reset();
  c.trigger = "software";
  EXPECT_CONTAINS(error_message([&] { open_v4l2_camera(c); }, ExitCode::kUsage), "trigger = software");
  c.trigger = "free-run";
  c.packet_size = 1500;
  EXPECT_CONTAINS(error_message([&] { open_v4l2_camera(c); }, ExitCode::kUsage), "packet_size = 1500");
}

// Runs only where a camera is plugged in (this needs no particular model): the
// first capture device found, in its best format, streams a few frames.
TEST(V4l2Camera, DeviceStreamsFramesWithIncreasingTimestamps) {
  std::string path;
  for (const auto& info : list_v4l2_cameras()) {
    EXPECT_EQ(info.backend, "v4l2");
    if (path.empty() && !info.features.contains("error")) path = info.id;
  }
  if (path.empty()) GTEST_SKIP() << "no /dev/video* capture device: V4L2 device test skipped";

  auto camera = open_v4l2_camera(v4l2_config(path));
  const nlohmann::json applied = camera->applied_settings();
  ASSERT_TRUE(applied.contains("width")) << applied.dump();
  camera->start();
  // Few frames with short timeouts: the test watchdog allows 5 s in all.
  constexpr int kFrames = 3;
  std::optional<RawFrame> previous;
  for (int i = 0; i < kFrames; ++i) {
    std::optional<RawFrame> f = camera->next(std::chrono::milliseconds(1000));
    ASSERT_TRUE(f.has_value()) << "no frame within 1 s from " << camera->describe();
    EXPECT_EQ(f->camera, "left");
    EXPECT_EQ(f->image.cols, applied["width"].get<int>());
    EXPECT_EQ(f->image.rows, applied["height"].get<int>());
    EXPECT_EQ(f->pixel_format, applied["pixel_format"].get<std::string>());
    EXPECT_GT(f->host_ns, 0);
    if (previous) {
      EXPECT_GT(f->device_ns, previous->device_ns);
      EXPECT_GT(f->frame_id, previous->frame_id);
    }
    previous = std::move(f);
  }
  camera->stop();
  camera->stop();  // twice is safe
  const SourceStats s = camera->stats();
  EXPECT_EQ(s.delivered, uint64_t(kFrames));
}

}  // namespace
}  // namespace noctua::capture
