#include "calib/stereo_calibration.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <opencv2/calib3d.hpp>

#include "core/error.hpp"

namespace noctua::calib {
using nlohmann::json;

void common_points(const ViewPoints& l, const ViewPoints& r, ViewPoints& lo, ViewPoints& ro) {
  std::map<int, size_t> in_right;
  for (size_t j = 0; j < r.feature_ids.size(); ++j) in_right[r.feature_ids[j]] = j;
  lo = ViewPoints{l.id, {}, {}, {}};
  ro = ViewPoints{r.id, {}, {}, {}};
  for (size_t i = 0; i < l.feature_ids.size(); ++i) {
    auto it = in_right.find(l.feature_ids[i]);
    if (it == in_right.end()) continue;
    for (auto* v : {&lo, &ro}) v->feature_ids.push_back(l.feature_ids[i]), v->object.push_back(l.object[i]);
    lo.image.push_back(l.image[i]);
    ro.image.push_back(r.image[it->second]);
  }
}

double epipolar_error(const std::vector<cv::Point2f>& left, const std::vector<cv::Point2f>& right,
                      const Calibration& c) {
  if (left.empty()) return 0;
  auto ul = undistort_to_pixels(left, c.left), ur = undistort_to_pixels(right, *c.right);
  const cv::Matx33d F = c.F();
  std::vector<cv::Vec3f> ll, lr;
  cv::computeCorrespondEpilines(ul, 1, F, lr);  // lines in the right image
  cv::computeCorrespondEpilines(ur, 2, F, ll);  // lines in the left image
  double sum = 0;
  for (size_t i = 0; i < ul.size(); ++i)
    sum += std::abs(ur[i].x * lr[i][0] + ur[i].y * lr[i][1] + lr[i][2]) +
           std::abs(ul[i].x * ll[i][0] + ul[i].y * ll[i][1] + ll[i][2]);
  return sum / (2.0 * ul.size());
}

StereoView make_stereo_view(const std::string& id, const Detection* left, const Detection* right,
                            const TargetSpec& target) {
  StereoView v;
  v.id = id;
  const bool found_l = left && left->found, found_r = right && right->found;
  if (found_l) v.left = view_points(id, *left, target);
  if (!found_r) return v;
  Detection r = *right;
  const bool symmetric = target.type == "chessboard" || target.type == "circles";
  if (found_l && symmetric && !r.points.empty()) {
    cv::Point2f dl = left->points.back() - left->points.front(), dr = r.points.back() - r.points.front();
    if (dl.dot(dr) < 0) std::reverse(r.points.begin(), r.points.end());
  }
  v.right = view_points(id, r, target);
  return v;
}

namespace {

struct Pair {
  size_t view;  // index into the input views
  ViewPoints l, r;
};

struct StereoFit {
  Calibration c;
  std::vector<double> rms_l, rms_r;  // per used pair
};

StereoFit stereo_fit(const std::vector<const Pair*>& pairs, const Calibration& mono, cv::Size size,
                     const CalibOptions& o) {
  StereoFit f;
  f.c = mono;
  cv::Mat K1(mono.left.K()), D1 = mono.left.D(), K2(mono.right->K()), D2 = mono.right->D(), R, T;
  const bool fisheye = mono.left.model == DistortionModel::kFisheye;
  const cv::TermCriteria crit(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-9);
  try {
    if (fisheye) {
      // cv::fisheye wants double precision points.
      std::vector<std::vector<cv::Point3d>> obj;
      std::vector<std::vector<cv::Point2d>> il, ir;
      for (const auto* p : pairs) {
        obj.emplace_back(p->l.object.begin(), p->l.object.end());
        il.emplace_back(p->l.image.begin(), p->l.image.end());
        ir.emplace_back(p->r.image.begin(), p->r.image.end());
      }
      int flags = o.refine_intrinsics ? cv::fisheye::CALIB_USE_INTRINSIC_GUESS | cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC |
                                            cv::fisheye::CALIB_FIX_SKEW
                                      : cv::fisheye::CALIB_FIX_INTRINSIC;
      f.c.rms_px = cv::fisheye::stereoCalibrate(obj, il, ir, K1, D1, K2, D2, size, R, T, flags, crit);
    } else {
      std::vector<std::vector<cv::Point3f>> obj;
      std::vector<std::vector<cv::Point2f>> il, ir;
      for (const auto* p : pairs) obj.push_back(p->l.object), il.push_back(p->l.image), ir.push_back(p->r.image);
      // The model flag is needed even with fixed intrinsics: without it OpenCV reads
      // only the first five coefficients of a rational model.
      int flags = cv::CALIB_FIX_INTRINSIC | (opencv_flags(o) & cv::CALIB_RATIONAL_MODEL);
      if (o.refine_intrinsics) {
        flags = cv::CALIB_USE_INTRINSIC_GUESS | opencv_flags(o);
        if (o.same_focal) flags |= cv::CALIB_SAME_FOCAL_LENGTH;
      }
      cv::Mat E, F;
      f.c.rms_px = cv::stereoCalibrate(obj, il, ir, K1, D1, K2, D2, size, R, T, E, F, flags, crit);
    }
  } catch (const cv::Exception& e) {
    throw_runtime("calibrate", "", std::string("OpenCV stereo calibration failed: ") + e.what());
  }
  f.c.left = CameraIntrinsics::from(K1, D1, size, mono.left.model);
  f.c.right = CameraIntrinsics::from(K2, D2, size, mono.right->model);
  f.c.R = cv::Matx33d(R);
  f.c.T = cv::Vec3d(T);
  // Per-pair residuals: the board pose from the left view (PnP under the fitted
  // left camera), carried to the right camera by the fitted extrinsics.
  for (const auto* p : pairs) {
    cv::Vec3d rl, tl;
    solve_pose(p->l, f.c.left, rl, tl);
    cv::Matx33d Rl;
    cv::Rodrigues(rl, Rl);
    cv::Vec3d rr, tr = f.c.R * tl + f.c.T;
    cv::Rodrigues(f.c.R * Rl, rr);
    f.rms_l.push_back(view_rms(p->l, rl, tl, f.c.left));
    f.rms_r.push_back(view_rms(p->r, rr, tr, *f.c.right));
  }
  return f;
}

}  // namespace

Calibration calibrate_single(const std::vector<StereoView>& views, cv::Size size, const CalibOptions& o) {
  std::vector<ViewPoints> lv;
  for (const auto& v : views)
    if (v.left) lv.push_back(*v.left);
  MonoResult m = calibrate_mono(lv, size, o);
  Calibration c;
  c.left = m.camera;
  c.rms_px = c.rms_left_px = m.rms_px;
  c.std_dev = {{"left", m.std_dev}};
  for (size_t i = 0; i < lv.size(); ++i) {
    ViewStat s;
    s.id = lv[i].id;
    s.points = static_cast<int>(lv[i].image.size());
    s.rms_left_px = m.view_rms[i];
    s.used = m.rejected[i].empty();
    s.rejected = m.rejected[i];
    c.views.push_back(s);
  }
  return c;
}

Calibration calibrate_stereo(const std::vector<StereoView>& views, cv::Size size, const CalibOptions& o) {
  std::vector<ViewPoints> lv, rv;
  std::vector<size_t> li, ri;  // view index of each mono view
  for (size_t i = 0; i < views.size(); ++i) {
    if (views[i].left) lv.push_back(*views[i].left), li.push_back(i);
    if (views[i].right) rv.push_back(*views[i].right), ri.push_back(i);
  }
  MonoResult ml = calibrate_mono(lv, size, o), mr = calibrate_mono(rv, size, o);
  std::vector<std::string> why(views.size());
  for (size_t k = 0; k < li.size(); ++k)
    if (!ml.rejected[k].empty()) why[li[k]] = "left " + ml.rejected[k];
  for (size_t k = 0; k < ri.size(); ++k)
    if (!mr.rejected[k].empty() && why[ri[k]].empty()) why[ri[k]] = "right " + mr.rejected[k];

  std::vector<Pair> pairs;
  for (size_t i = 0; i < views.size(); ++i) {
    if (!views[i].left || !views[i].right) {
      if (why[i].empty()) why[i] = views[i].left ? "not seen by the right camera" : "not seen by the left camera";
      continue;
    }
    if (!why[i].empty()) continue;
    Pair p{i, {}, {}};
    common_points(*views[i].left, *views[i].right, p.l, p.r);
    if (p.l.image.size() < 4) {
      why[i] = "fewer than 4 features seen by both cameras";
      continue;
    }
    pairs.push_back(std::move(p));
  }
  if (static_cast<int>(pairs.size()) < o.min_views)
    throw_runtime("calibrate", "", std::to_string(pairs.size()) +
                                       " views usable by both cameras; stereo calibration needs calib.min_views = " +
                                       std::to_string(o.min_views));
  Calibration mono;
  mono.left = ml.camera;
  mono.right = mr.camera;

  std::vector<bool> dropped(pairs.size(), false);
  StereoFit f;
  std::vector<const Pair*> used;
  for (int round = 0;; ++round) {
    used.clear();
    for (size_t k = 0; k < pairs.size(); ++k)
      if (!dropped[k]) used.push_back(&pairs[k]);
    f = stereo_fit(used, mono, size, o);
    if (round >= o.reject_rounds) break;
    std::vector<double> rms;
    for (size_t k = 0; k < used.size(); ++k) rms.push_back(std::hypot(f.rms_l[k], f.rms_r[k]) / std::sqrt(2.0));
    auto out = outlier_views(rms, o.rule());
    if (out.empty() || static_cast<int>(used.size() - out.size()) < o.min_views) break;
    for (auto& [k, w] : out) {
      size_t idx = static_cast<size_t>(used[k] - pairs.data());
      dropped[idx] = true;
      why[pairs[idx].view] = "stereo " + w;
    }
  }

  Calibration c = f.c;
  c.rms_left_px = ml.rms_px;
  c.rms_right_px = mr.rms_px;
  c.std_dev = {{"left", ml.std_dev}, {"right", mr.std_dev}};
  double epi_sum = 0;
  size_t epi_n = 0;
  std::map<size_t, size_t> used_of;  // view index -> index in `used`
  for (size_t k = 0; k < used.size(); ++k) used_of[used[k]->view] = k;
  std::map<size_t, const Pair*> pair_of;
  for (const auto& p : pairs) pair_of[p.view] = &p;
  for (size_t i = 0; i < views.size(); ++i) {
    ViewStat s;
    s.id = views[i].id;
    s.used = why[i].empty();
    s.rejected = why[i];
    if (auto p = pair_of.find(i); p != pair_of.end()) {
      const Pair& pr = *p->second;
      s.points = static_cast<int>(pr.l.image.size());
      s.epipolar_px = epipolar_error(pr.l.image, pr.r.image, c);
      if (auto u = used_of.find(i); u != used_of.end()) {
        s.rms_left_px = f.rms_l[u->second], s.rms_right_px = f.rms_r[u->second];
        epi_sum += s.epipolar_px * s.points, epi_n += s.points;
      } else {
        cv::Vec3d r, t;
        solve_pose(pr.l, c.left, r, t);
        s.rms_left_px = view_rms(pr.l, r, t, c.left);
        solve_pose(pr.r, *c.right, r, t);
        s.rms_right_px = view_rms(pr.r, r, t, *c.right);
      }
    } else {  // left out before the stereo fit: the mono fits' residuals
      // Neither camera may have seen the target: then no points (not a read of an empty optional).
      const auto& seen = views[i].left ? views[i].left : views[i].right;
      s.points = seen ? static_cast<int>(seen->image.size()) : 0;
      for (size_t k = 0; k < li.size(); ++k)
        if (li[k] == i) s.rms_left_px = ml.view_rms[k];
      for (size_t k = 0; k < ri.size(); ++k)
        if (ri[k] == i) s.rms_right_px = mr.view_rms[k];
    }
    c.views.push_back(s);
  }
  c.epipolar_mean_px = epi_n ? epi_sum / epi_n : 0;
  c.rect = compute_rectification(c, 0.0, size);
  return c;
}

}  // namespace noctua::calib
