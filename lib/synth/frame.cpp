#include "synth/frame.hpp"

#include <memory>

#include "synth/camera.hpp"
#include "synth/ground_truth.hpp"
#include "synth/noise.hpp"
#include "synth/sensor_nir.hpp"
#include "synth/sensor_visible.hpp"
#include "synth/world.hpp"

namespace noctua::synth {

namespace {

std::unique_ptr<Shader> make_shader(const FrameContext& ctx, const Rig& rig, const Pose& world_from_rig) {
  if (rig.sensor.modality == "nir") return std::make_unique<NirShader>(ctx.scene, leds_in_world(rig, world_from_rig));
  if (rig.sensor.modality == "lwir") return std::make_unique<LwirShader>(ctx.scene, ctx.planck);
  return std::make_unique<VisibleShader>(ctx.scene);
}

cv::Mat to_sensor(const FrameContext& ctx, const Rig& rig, const cv::Mat& radiance, const FrameSettings& fs,
                  size_t rig_index, int frame, View view) {
  const uint64_t v = static_cast<uint64_t>(view);
  const uint64_t frame_seed = hash4(fs.seed, rig_index, static_cast<uint64_t>(frame), v);
  if (rig.sensor.modality == "nir") return nir_sensor(radiance, rig.sensor, fs.noise, frame_seed);
  if (rig.sensor.modality == "lwir") {
    // The fixed pattern belongs to the camera, so its seed leaves out the frame.
    const uint64_t fixed_seed = hash4(fs.seed, rig_index, 0xf1bedull, v);
    return lwir_sensor(radiance, rig.sensor, ctx.planck, fs.noise, fixed_seed, frame_seed);
  }
  return visible_sensor(radiance, rig.sensor, fs.noise, frame_seed);
}

}  // namespace

std::vector<RigFrame> render_frame(const FrameContext& ctx, int frame, const std::vector<size_t>& rigs,
                                   const FrameSettings& fs) {
  const double t = ctx.scene.frame_time(frame);
  World world(ctx.scene, ctx.terrain, t, ctx.boards);
  const Pose world_from_rig = pose_at(ctx.scene.trajectory, t);
  std::vector<RigFrame> out;
  for (size_t r : rigs) {
    const Rig& rig = ctx.scene.rigs[r];
    StereoCamera cam(rig, world_from_rig);
    RenderOptions opt;
    opt.supersampling = fs.supersampling;
    auto shader = make_shader(ctx, rig, world_from_rig);
    const uint64_t sample_seed = hash4(ctx.scene.seed, r, static_cast<uint64_t>(frame), 0);
    ViewImage left = render_view(world, cam, View::kLeft, *shader, opt, sample_seed);
    ViewImage right = render_view(world, cam, View::kRight, *shader, opt, mix64(sample_seed));
    RigFrame f;
    f.world_from_rig = world_from_rig;
    f.depth = left.depth;
    if (!rig.raw.enabled) {
      f.disparity = disparity_from_depth(left.depth, rig);
      f.disparity_right = disparity_from_depth(right.depth, rig);
    }
    f.nonocc = visible_in_other_view(world, cam, View::kLeft, left);
    f.nonocc_right = visible_in_other_view(world, cam, View::kRight, right);
    f.ids = left.ids;
    f.edges = left.edges;
    cv::Mat rad_l = left.radiance, rad_r = right.radiance;
    const Sensor& s = rig.sensor;
    if (s.modality == "lwir" && s.integration_s > 0) {
      // Motion blur: the mean radiance over the integration time before the frame
      // instant, from sub-frame renders (ground truth stays at the frame instant).
      rad_l = cv::Mat::zeros(rad_l.size(), CV_32F), rad_r = cv::Mat::zeros(rad_r.size(), CV_32F);
      RenderOptions sub = opt;
      sub.ground_truth = false;
      for (int k = 0; k < s.motion_samples; ++k) {
        double tk = t - s.integration_s * (k + 0.5) / s.motion_samples;
        World wk(ctx.scene, ctx.terrain, tk, ctx.boards);
        StereoCamera ck(rig, pose_at(ctx.scene.trajectory, tk));
        rad_l += render_view(wk, ck, View::kLeft, *shader, sub, hash_combine(sample_seed, 2 * k)).radiance;
        rad_r += render_view(wk, ck, View::kRight, *shader, sub, hash_combine(sample_seed, 2 * k + 1)).radiance;
      }
      rad_l /= s.motion_samples, rad_r /= s.motion_samples;
    }
    f.left = to_sensor(ctx, rig, rad_l, fs, r, frame, View::kLeft);
    f.right = to_sensor(ctx, rig, rad_r, fs, r, frame, View::kRight);
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace noctua::synth
