#pragma once
// Online decalibration detection and re-calibration of a stereo rig over a
// sequence of pairs (raw, or rectified with the calibration's rectification).
//
// Per frame: features are matched between the left and right input images
// (match_features), taken to camera rays (rays_of_matches) and looked at through
// the rectification of the calibration in effect; the gate and statistics of the
// verification (residual_of_matches) give the frame's vertical residual, median
// |dy| in rectified pixels. A frame with fewer than `min_matches` gated matches
// has no residual and changes nothing.
//
// Detection: the median of the last `window` frame residuals (at least
// (window + 1) / 2 frames since the start or the last re-calibration) above
// `threshold_px` marks the rig decalibrated at that frame; the onset is the
// earliest frame of that window above the threshold. A single bad frame (motion
// blur, a wiper) never triggers it.
//
// Re-calibration: once `pool_frames` frames from the onset on are available (at
// detection when the window already holds them), their matches are pooled and
// fit_right_rotation re-estimates the right camera's rotation (intrinsics and the
// right camera centre fixed). The fit is accepted when the pooled median |dy|
// after it is below `threshold_px`; the calibration in effect becomes the rotated
// one (rectification recomputed) and the window restarts. A rejected fit is
// retried on the next frame, on the latest `pool_frames` frames since the onset.
//
// Observability (the report says so per fit, as 1-sigma per axis): pitch (about
// the right camera's x axis) moves every row and is seen from the first match;
// roll (z) tilts the rows, dy ~ angle * x; yaw (y) changes mostly the disparity
// and reaches dy only as angle * x * y / f at the image corners — a 0.2-degree yaw
// stays under a typical detection threshold. So whatever triggered a fit was pitch
// or roll, and yaw is refit only when the fit can see it: when its three-axis
// 1-sigma exceeds fit.yaw_sigma_max_deg it is held at the calibration's value
// (rotation_refit.hpp; the event's fit says which axes were refit, with the
// three-axis sigmas that decided it).
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calib/rotation_refit.hpp"
#include "calib/stereo_rays.hpp"
#include "calib/vertical_residual.hpp"

namespace noctua::calib {

struct DecalibrationOptions {
  double threshold_px = 0.5;  // window median of the frame residuals above this: decalibrated
  int window = 5;             // frames in the detection median
  int pool_frames = 3;        // frames (from the onset on) whose matches the re-fit pools
  int min_matches = 30;       // a frame with fewer gated matches has no residual

  template <class V>
  void visit(V& v) {
    v("threshold_px", threshold_px,
      Meta("Decalibrated when the median frame residual (median |dy|) over the window exceeds this").in("px").range(0.01, 100));
    v("window", window, Meta("Frames in the detection median").range(1, 1000));
    v("pool_frames", pool_frames, Meta("Frames from the onset on whose matches the rotation re-fit pools").range(1, 1000));
    v("min_matches", min_matches, Meta("A frame with fewer gated matches has no residual").range(1, 1000000));
  }
};

enum class RigState { kOk, kDecalibrated, kRecalibrated };
std::string state_name(RigState s);

struct FrameReport {
  size_t index = 0;
  VerticalResidual residual;   // under the calibration in effect when the frame came in
  bool has_residual = false;   // residual.matches >= min_matches
  double window_median_px = 0; // the detection statistic after this frame (0: too few frames)
  RigState state = RigState::kOk;
  int calibration = 0;         // index of the calibration in effect (0: the input one)
  std::string note;            // "detected", "recalibrated", a rejected fit's reason, or ""
};

struct RecalibrationEvent {
  size_t detected_frame = 0, onset_frame = 0, recalibrated_frame = 0;
  double window_median_px = 0;           // at detection
  double residual_before_px = 0;         // pooled median |dy| before the fit (all gated matches)
  double residual_after_px = 0;          // the same matches under the new calibration
  RotationFit fit;
  std::vector<size_t> pooled_frames;
  double total_rotation_deg = 0;         // of the new R against the input calibration's
};

class DecalibrationMonitor {
 public:
  // `input` says how the images' pixels relate to the cameras (raw or rectified);
  // its calibration is the starting point (stereo).
  DecalibrationMonitor(const PairGeometry& input, const DecalibrationOptions& options,
                       const ResidualOptions& residual, const RotationFitOptions& fit);

  // One pair (8-bit grey, already prepared with prepare_for_features); returns the
  // frame's report. Frames are numbered in the order they come in.
  const FrameReport& process(const cv::Mat& left8, const cv::Mat& right8);
  // The same from matches already found (in input pixels).
  const FrameReport& process_matches(const std::vector<FeatureMatch>& matches);

  const Calibration& calibration() const { return current_; }
  const std::vector<FrameReport>& frames() const { return frames_; }
  const std::vector<RecalibrationEvent>& events() const { return events_; }
  bool decalibrated() const { return decalibrated_; }

 private:
  VerticalResidual residual_of(const std::vector<RayMatch>& rays, const Calibration& c,
                               std::vector<size_t>* kept = nullptr) const;
  void try_recalibrate(FrameReport& f);

  PairGeometry input_;
  DecalibrationOptions options_;
  ResidualOptions residual_;
  RotationFitOptions fit_;
  Calibration current_;
  // Rays of the recent frames (the ones a pool can still reach).
  std::map<size_t, std::vector<RayMatch>> rays_;
  std::vector<FrameReport> frames_;
  std::vector<RecalibrationEvent> events_;
  std::vector<size_t> window_;  // frames with a residual since the start / last re-calibration
  bool decalibrated_ = false;
  RecalibrationEvent pending_;
};

// JSON of a frame report and of an event (the tool's report and provenance blocks).
nlohmann::json frame_report_json(const FrameReport& f);
nlohmann::json event_json(const RecalibrationEvent& e);

}  // namespace noctua::calib
