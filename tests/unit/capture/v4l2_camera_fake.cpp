// V4l2Camera against a scripted device. This executable defines libv4l2's
// entry points (v4l2_open, v4l2_ioctl, v4l2_mmap, ...) itself, so the linker
// binds noctua_capture's calls to them instead of to libv4l2.so: the whole
// ioctl sequence (QUERYCAP, enumeration, S_FMT, S_PARM, controls, REQBUFS,
// mmap, QBUF / DQBUF with poll) runs without hardware. It is its own
// executable (not in the *_test.cpp glob) because every V4L2 call in it is fake.
#include <libv4l2.h>
#include <linux/videodev2.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <deque>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "capture/v4l2_camera.hpp"
#include "expect_error.hpp"

namespace {

constexpr const char* kPath = "/dev/fake-video0";
constexpr uint32_t kPadding = 8;  // bytes after each row

// What DQBUF hands out next: a frame, or the device going away.
struct Event {
  uint32_t sequence = 0;
  int64_t timestamp_us = 0;
  uint32_t flags = 0;         // V4L2_BUF_FLAG_ERROR ...
  bool short_buffer = false;  // bytesused one row short
  bool enodev = false;
};

struct FakeDevice {
  int fd = -1;  // an eventfd: readable while events are pending
  v4l2_pix_format pix{};
  v4l2_fract interval{1, 30};
  std::map<uint32_t, int32_t> controls{{V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_APERTURE_PRIORITY},
                                       {V4L2_CID_EXPOSURE_ABSOLUTE, 156},
                                       {V4L2_CID_GAIN, 32}};
  std::vector<uint32_t> set_controls;  // ids in S_CTRL order
  std::vector<std::vector<uint8_t>> buffers;
  std::deque<uint32_t> queued;
  bool streaming = false;
  std::deque<Event> events;
  int mapped = 0;
};

FakeDevice* g_device = nullptr;

const uint32_t kFormats[] = {V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_GREY};
const uint32_t kSizes[][2] = {{64, 48}, {32, 24}};
const uint32_t kRates[] = {30, 15};

uint32_t bytes_per_pixel(uint32_t fourcc) { return fourcc == V4L2_PIX_FMT_GREY ? 1 : 2; }

void set_pix(v4l2_pix_format& p, uint32_t fourcc, uint32_t w, uint32_t h) {
  p = {};
  p.pixelformat = fourcc;
  p.width = w;
  p.height = h;
  p.field = V4L2_FIELD_NONE;
  p.bytesperline = w * bytes_per_pixel(fourcc) + kPadding;
  p.sizeimage = p.bytesperline * h;
}

// Pixel (x, y) of frame `seq`; YUYV carries it as luma with chroma 0x80.
uint8_t luma(uint32_t seq, uint32_t x, uint32_t y) { return uint8_t(seq * 16 + x + 3 * y); }

void fill(std::vector<uint8_t>& b, uint32_t seq) {
  const auto& p = g_device->pix;
  std::fill(b.begin(), b.end(), 0xEE);
  for (uint32_t y = 0; y < p.height; ++y)
    for (uint32_t x = 0; x < p.width; ++x) {
      uint8_t* px = b.data() + y * p.bytesperline + x * bytes_per_pixel(p.pixelformat);
      px[0] = luma(seq, x, y);
      if (p.pixelformat == V4L2_PIX_FMT_YUYV) px[1] = 0x80;
    }
}

int fail(int e) {
  errno = e;
  return -1;
}

int handle(unsigned long request, void* arg) {
  FakeDevice& d = *g_device;
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* c = static_cast<v4l2_capability*>(arg);
      *c = {};
      std::strcpy(reinterpret_cast<char*>(c->driver), "fake");
      std::strcpy(reinterpret_cast<char*>(c->card), "Fake Cam");
      std::strcpy(reinterpret_cast<char*>(c->bus_info), "usb-fake-1");
      c->device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
      c->capabilities = c->device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* f = static_cast<v4l2_fmtdesc*>(arg);
      if (f->index >= std::size(kFormats)) return fail(EINVAL);
      f->pixelformat = kFormats[f->index];
      f->flags = f->pixelformat == V4L2_PIX_FMT_MJPEG ? V4L2_FMT_FLAG_COMPRESSED : 0;
      std::snprintf(reinterpret_cast<char*>(f->description), sizeof f->description, "fake %u", f->index);
      return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES: {
      auto* s = static_cast<v4l2_frmsizeenum*>(arg);
      if (s->index >= std::size(kSizes)) return fail(EINVAL);
      s->type = V4L2_FRMSIZE_TYPE_DISCRETE;
      s->discrete = {kSizes[s->index][0], kSizes[s->index][1]};
      return 0;
    }
    case VIDIOC_ENUM_FRAMEINTERVALS: {
      auto* i = static_cast<v4l2_frmivalenum*>(arg);
      if (i->index >= std::size(kRates)) return fail(EINVAL);
      i->type = V4L2_FRMIVAL_TYPE_DISCRETE;
      i->discrete = {1, kRates[i->index]};
      return 0;
    }
    case VIDIOC_G_FMT:
      static_cast<v4l2_format*>(arg)->fmt.pix = d.pix;
      return 0;
    case VIDIOC_S_FMT: {
      if (!d.buffers.empty()) return fail(EBUSY);
      auto& p = static_cast<v4l2_format*>(arg)->fmt.pix;
      bool offered = false;
      for (auto& s : kSizes) offered |= s[0] == p.width && s[1] == p.height;
      // Like a driver: an unknown format becomes the default, a size the largest.
      uint32_t fourcc = p.pixelformat;
      if (std::find(std::begin(kFormats), std::end(kFormats), fourcc) == std::end(kFormats)) fourcc = V4L2_PIX_FMT_YUYV;
      set_pix(d.pix, fourcc, offered ? p.width : 64, offered ? p.height : 48);
      p = d.pix;
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto& c = static_cast<v4l2_streamparm*>(arg)->parm.capture;
      if (request == VIDIOC_S_PARM) d.interval = c.timeperframe;
      c.capability = V4L2_CAP_TIMEPERFRAME;
      c.timeperframe = d.interval;
      return 0;
    }
    case VIDIOC_QUERYCTRL: {
      auto* q = static_cast<v4l2_queryctrl*>(arg);
      if (!d.controls.count(q->id)) return fail(EINVAL);
      q->flags = 0;
      q->minimum = q->id == V4L2_CID_EXPOSURE_ABSOLUTE ? 1 : 0;
      q->maximum = q->id == V4L2_CID_EXPOSURE_ABSOLUTE ? 10000 : q->id == V4L2_CID_GAIN ? 255 : 3;
      q->step = 1;
      return 0;
    }
    case VIDIOC_G_CTRL:
    case VIDIOC_S_CTRL: {
      auto* c = static_cast<v4l2_control*>(arg);
      if (!d.controls.count(c->id)) return fail(EINVAL);
      if (request == VIDIOC_S_CTRL) {
        d.controls[c->id] = c->value;
        d.set_controls.push_back(c->id);
      }
      c->value = d.controls[c->id];
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* r = static_cast<v4l2_requestbuffers*>(arg);
      if (d.streaming) return fail(EBUSY);
      d.buffers.assign(r->count ? 4 : 0, std::vector<uint8_t>(d.pix.sizeimage));
      d.queued.clear();
      r->count = uint32_t(d.buffers.size());
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= d.buffers.size()) return fail(EINVAL);
      b->length = uint32_t(d.buffers[b->index].size());
      b->m.offset = b->index << 20;
      b->flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
      return 0;
    }
    case VIDIOC_QBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= d.buffers.size()) return fail(EINVAL);
      d.queued.push_back(b->index);
      return 0;
    }
    case VIDIOC_STREAMON: {
      d.streaming = true;
      const uint64_t n = d.events.size();
      if (n && ::write(d.fd, &n, sizeof n) != sizeof n) return fail(EIO);
      return 0;
    }
    case VIDIOC_STREAMOFF:
      d.streaming = false;
      d.queued.clear();
      return 0;
    case VIDIOC_DQBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      uint64_t one;
      if (d.events.empty() || d.queued.empty() || ::read(d.fd, &one, sizeof one) != sizeof one) return fail(EAGAIN);
      const Event e = d.events.front();
      d.events.pop_front();
      if (e.enodev) return fail(ENODEV);
      b->index = d.queued.front();
      d.queued.pop_front();
      fill(d.buffers[b->index], e.sequence);
      b->bytesused = d.pix.sizeimage - (e.short_buffer ? d.pix.bytesperline : 0);
      b->flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | e.flags;
      b->sequence = e.sequence;
      b->timestamp.tv_sec = e.timestamp_us / 1000000;
      b->timestamp.tv_usec = e.timestamp_us % 1000000;
      return 0;
    }
  }
  return fail(ENOTTY);
}

}  // namespace

extern "C" {

int v4l2_open(const char* file, int, ...) {
  if (!g_device || std::strcmp(file, kPath) != 0) return fail(ENOENT);
  // A semaphore eventfd: poll() sees POLLIN while events are pending, each DQBUF takes one.
  g_device->fd = eventfd(0, EFD_NONBLOCK | EFD_SEMAPHORE);
  return g_device->fd;
}

int v4l2_close(int fd) { return ::close(fd); }

int v4l2_ioctl(int fd, unsigned long int request, ...) {
  va_list ap;
  va_start(ap, request);
  void* arg = va_arg(ap, void*);
  va_end(ap);
  if (!g_device || fd != g_device->fd) return fail(EBADF);
  return handle(request, arg);
}

void* v4l2_mmap(void*, size_t length, int, int, int fd, int64_t offset) {
  const size_t index = size_t(offset >> 20);
  if (!g_device || fd != g_device->fd || index >= g_device->buffers.size() || length != g_device->buffers[index].size())
    return MAP_FAILED;
  ++g_device->mapped;
  return g_device->buffers[index].data();
}

int v4l2_munmap(void*, size_t) {
  --g_device->mapped;
  return 0;
}

}  // extern "C"

namespace noctua::capture {
namespace {

using test::error_message;

class FakeV4l2 : public ::testing::Test {
 protected:
  FakeV4l2() {
    set_pix(device_.pix, V4L2_PIX_FMT_YUYV, 64, 48);
    g_device = &device_;
  }
  ~FakeV4l2() override { g_device = nullptr; }

  static CameraConfig config() {
    CameraConfig c;
    c.name = "left";
    c.backend = "v4l2";
    c.id = kPath;
    return c;
  }
  void frames(std::initializer_list<Event> events) { device_.events.insert(device_.events.end(), events); }

  FakeDevice device_;
};

TEST_F(FakeV4l2, NegotiatesAndReportsWhatTheDeviceApplied) {
  CameraConfig c = config();
  c.pixel_format = "GREY";
  c.width = 30;  // nearest offered: 32x24
  c.height = 25;
  c.frame_rate_hz = 16;  // nearest offered: 15
  c.exposure_us = 5000;
  auto camera = open_v4l2_camera(c);
  EXPECT_EQ(camera->describe(), "v4l2:Fake Cam (/dev/fake-video0)");
  const nlohmann::json a = camera->applied_settings();
  EXPECT_EQ(a["pixel_format"], "GREY");
  EXPECT_EQ(a["width"], 32);
  EXPECT_EQ(a["height"], 24);
  EXPECT_EQ(a["bytes_per_line"], 32 + kPadding);
  EXPECT_DOUBLE_EQ(a["frame_rate_hz"].get<double>(), 15.0);
  EXPECT_EQ(a["exposure_auto"], "manual");
  EXPECT_DOUBLE_EQ(a["exposure_us"].get<double>(), 5000.0);
  EXPECT_EQ(a["gain_raw"], 32);
  EXPECT_EQ(a["card"], "Fake Cam");
  EXPECT_FALSE(a.contains("timestamps"));  // known once streaming
  // Auto exposure is switched to manual before the absolute value is written.
  EXPECT_EQ(device_.set_controls, (std::vector<uint32_t>{V4L2_CID_EXPOSURE_AUTO, V4L2_CID_EXPOSURE_ABSOLUTE}));
  EXPECT_EQ(device_.controls[V4L2_CID_EXPOSURE_ABSOLUTE], 50);  // 100 us units
}

TEST_F(FakeV4l2, BestFormatKeepsTheCurrentSize) {
  set_pix(device_.pix, V4L2_PIX_FMT_YUYV, 32, 24);
  auto camera = open_v4l2_camera(config());
  const nlohmann::json a = camera->applied_settings();
  EXPECT_EQ(a["pixel_format"], "GREY");  // mono before YUYV and MJPG
  EXPECT_EQ(a["width"], 32);
  EXPECT_EQ(a["exposure_auto"], "aperture_priority");  // untouched without exposure_us
  EXPECT_TRUE(device_.set_controls.empty());
}

TEST_F(FakeV4l2, SettingsOutsideTheDeviceRangeAreUsageErrors) {
  CameraConfig c = config();
  c.exposure_us = 2e6;
  EXPECT_CONTAINS(error_message([&] { open_v4l2_camera(c); }, ExitCode::kUsage),
                  "camera left: /dev/fake-video0: exposure_us = 2e+06: outside the device's range [100, 1000000] us");
  c.exposure_us.reset();
  c.pixel_format = "Y16";
  EXPECT_CONTAINS(error_message([&] { open_v4l2_camera(c); }, ExitCode::kUsage),
                  "pixel_format = Y16: not offered by the device, which offers MJPG (fake 0) 64x48 @ 30, 15 fps");
}

TEST_F(FakeV4l2, StreamsFramesAndCountsGapsAndBrokenBuffers) {
  CameraConfig c = config();
  c.pixel_format = "YUYV";
  c.width = 32;
  c.height = 24;
  frames({{0, 1000000},
          {1, 1033333},
          {3, 1100000},
          {4, 1133333, V4L2_BUF_FLAG_ERROR},
          {5, 1166666, 0, true},
          {6, 1200000}});
  auto camera = open_v4l2_camera(c);
  camera->start();
  EXPECT_EQ(device_.mapped, 4);
  EXPECT_EQ(camera->applied_settings()["timestamps"], "device (CLOCK_MONOTONIC)");
  const std::vector<std::pair<uint64_t, int64_t>> expected = {
      {0, 1000000000}, {1, 1033333000}, {3, 1100000000}, {6, 1200000000}};
  for (const auto& [id, ns] : expected) {
    std::optional<RawFrame> f = camera->next(std::chrono::milliseconds(100));
    ASSERT_TRUE(f.has_value()) << "frame " << id;
    EXPECT_EQ(f->frame_id, id);
    EXPECT_EQ(f->device_ns, ns);
    EXPECT_GT(f->host_ns, 0);
    EXPECT_EQ(f->camera, "left");
    EXPECT_EQ(f->pixel_format, "YUYV");
    EXPECT_EQ(f->bit_depth, 8);
    ASSERT_EQ(f->image.type(), CV_8UC1);
    ASSERT_EQ(f->image.size(), cv::Size(32, 24));
    // The luma, read past each row's padding.
    for (int y : {0, 23})
      for (int x : {0, 31}) EXPECT_EQ(f->image.at<uint8_t>(y, x), luma(uint32_t(id), x, y)) << x << "," << y;
  }
  EXPECT_FALSE(camera->next(std::chrono::milliseconds(20)).has_value());  // nothing more: a timeout
  const SourceStats s = camera->stats();
  EXPECT_EQ(s.delivered, 4u);
  EXPECT_EQ(s.missed, 1u);      // sequence 2
  EXPECT_EQ(s.incomplete, 2u);  // the error buffer and the short one
  camera->stop();
  EXPECT_EQ(device_.mapped, 0);
  EXPECT_TRUE(device_.buffers.empty());  // REQBUFS 0 freed them
  camera->stop();
}

TEST_F(FakeV4l2, EnodevIsDeviceLostAndStopStaysSafe) {
  frames({{0, 1000}, Event{1, 0, 0, false, true}});
  auto camera = open_v4l2_camera(config());
  camera->start();
  ASSERT_TRUE(camera->next(std::chrono::milliseconds(100)).has_value());
  EXPECT_THROW(camera->next(std::chrono::milliseconds(100)), DeviceLost);
  camera->stop();
  camera->stop();
}

TEST_F(FakeV4l2, FrameImagesAreReusedOnceReleased) {
  frames({{0, 1000}, {1, 2000}, {2, 3000}});
  auto camera = open_v4l2_camera(config());
  camera->start();
  std::optional<RawFrame> first = camera->next(std::chrono::milliseconds(100));
  ASSERT_TRUE(first.has_value());
  const uint8_t* first_data = first->image.data;
  std::optional<RawFrame> second = camera->next(std::chrono::milliseconds(100));
  ASSERT_TRUE(second.has_value());
  EXPECT_NE(second->image.data, first_data);                 // the first is still held
  EXPECT_EQ(first->image.at<uint8_t>(0, 1), luma(0, 1, 0));  // and not overwritten
  first.reset();
  std::optional<RawFrame> third = camera->next(std::chrono::milliseconds(100));
  ASSERT_TRUE(third.has_value());
  EXPECT_EQ(third->image.data, first_data);  // released: its buffer comes back
}

TEST_F(FakeV4l2, NextBeforeStartIsAnError) {
  auto camera = open_v4l2_camera(config());
  EXPECT_CONTAINS(error_message([&] { camera->next(std::chrono::milliseconds(1)); }, ExitCode::kRuntime),
                  "next() before start()");
}

}  // namespace
}  // namespace noctua::capture
