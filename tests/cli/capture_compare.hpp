#pragma once
// Shared by the capture CLI tests: a replayed recording against the recording.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <string>

#include "cli_helpers.hpp"
#include "io/image_io.hpp"
#include "io/manifest.hpp"

namespace noctua::cli_test {

// Pair for pair: ids, device counters, both stamps (as skew and as time since
// the first frame: a replay stamps from its own start) and pixels.
inline void expect_same_pairs(const std::string& recorded_dir, const std::string& replayed_dir) {
  nlohmann::json a = read_json(recorded_dir + "/manifest.json"), b = read_json(replayed_dir + "/manifest.json");
  ASSERT_EQ(b["frames"].size(), a["frames"].size()) << replayed_dir;
  io::Sequence sa = io::read_manifest(recorded_dir + "/manifest.json"), sb = io::read_manifest(replayed_dir + "/manifest.json");
  auto ns = [](const nlohmann::json& f, const char* key) { return f[key].get<int64_t>(); };
  const nlohmann::json &a0 = a["frames"][0], &b0 = b["frames"][0];
  for (size_t i = 0; i < a["frames"].size(); ++i) {
    const nlohmann::json &fa = a["frames"][i], &fb = b["frames"][i];
    EXPECT_EQ(fb["id"], fa["id"]) << i;
    EXPECT_EQ(fb["left_frame_id"], fa["left_frame_id"]) << i;
    EXPECT_EQ(fb["right_frame_id"], fa["right_frame_id"]) << i;
    for (const char* clock : {"device", "host"}) {
      const std::string l = std::string("left_") + clock + "_ns", r = std::string("right_") + clock + "_ns";
      EXPECT_EQ(ns(fb, r.c_str()) - ns(fb, l.c_str()), ns(fa, r.c_str()) - ns(fa, l.c_str())) << clock << " skew, pair " << i;
      EXPECT_EQ(ns(fb, l.c_str()) - ns(b0, l.c_str()), ns(fa, l.c_str()) - ns(a0, l.c_str())) << clock << " time, pair " << i;
    }
    EXPECT_EQ(cv::norm(io::read_image(sa.frames[i].left), io::read_image(sb.frames[i].left), cv::NORM_INF), 0) << i;
    EXPECT_EQ(cv::norm(io::read_image(sa.frames[i].right), io::read_image(sb.frames[i].right), cv::NORM_INF), 0) << i;
  }
}

}  // namespace noctua::cli_test
