#pragma once
// Everything noctua-synth writes for one frame of one rig: both images through
// the rig's sensor model and the exact ground truth of the left view (disparity,
// depth, non-occlusion, surface ids) plus the right view's disparity and
// non-occlusion. Raw rigs have no disparity (their images are not rectified):
// disparity and disparity_right stay empty.
#include <opencv2/core.hpp>
#include <vector>

#include "synth/render.hpp"
#include "synth/scene.hpp"
#include "synth/sensor_lwir.hpp"
#include "synth/terrain.hpp"

namespace noctua::synth {

struct FrameSettings {
  int supersampling = 3;  // RenderOptions::supersampling
  bool noise = true;      // false: noise-free sensors (blur and quantisation only)
  uint64_t seed = 1;      // sensor noise
};

struct RigFrame {
  cv::Mat left, right;           // sensor output: CV_8U, or CV_16U (lwir, nir > 8 bits)
  cv::Mat disparity, disparity_right, depth;  // CV_32F, NaN where there is no surface
  cv::Mat nonocc;                // CV_8U 255 / 0 (ground_truth.hpp), left view
  cv::Mat nonocc_right;          // the same for the right view (its surface seen by the left camera)
  cv::Mat ids;                   // CV_16U surface ids (world.hpp)
  cv::Mat edges;                 // CV_8U 255 where the left view was supersampled
  Pose world_from_rig;
};

struct FrameContext {
  const Scene& scene;
  const TerrainModel& terrain;
  const PlanckBand& planck;
  const BoardTextures* boards = nullptr;  // board_textures(scene): required when the scene has boards
};

// Frame `frame` (time scene.frame_time(frame)) for each rig index in `rigs`.
std::vector<RigFrame> render_frame(const FrameContext& ctx, int frame, const std::vector<size_t>& rigs,
                                   const FrameSettings& settings);

}  // namespace noctua::synth
