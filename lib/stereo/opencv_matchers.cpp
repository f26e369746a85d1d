#include "stereo/opencv_matchers.hpp"

#include <limits>
#include <opencv2/calib3d.hpp>

#include "core/error.hpp"

namespace noctua::stereo {
namespace {

void check_pair(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range,
                const char* who, int block) {
  if (left.size() != right.size() || left.type() != right.type())
    throw_usage(who, "", "", "", "left and right images differ in size or type");
  if (left.type() != CV_8UC1) throw_usage(who, "", "", "", "needs 8-bit single-channel input");
  if (range.max <= range.min)
    throw_usage(who, "", "max_disparity", std::to_string(range.max), "must exceed min_disparity");
  int needed = opencv_num_disparities(range) + block;
  if (left.cols <= needed)
    throw_usage(who, "", "max_disparity", std::to_string(range.max),
                "image width " + std::to_string(left.cols) + " is too small for this range");
}

// OpenCV reports bad input through cv::Exception; ours is one-line Error.
cv::Mat compute_float(cv::StereoMatcher& m, const cv::Mat& left, const cv::Mat& right,
                      const DisparityRange& range, const char* who) {
  cv::Mat fixed;
  try {
    m.compute(left, right, fixed);
  } catch (const cv::Exception& e) {
    throw_runtime(who, "", e.err);
  }
  return opencv_fixed_to_float(fixed, range.min);
}

class BmMatcher : public Matcher {
 public:
  explicit BmMatcher(OpenCvBmOptions o) : o_(std::move(o)) {}
  void compute(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range, MatchResult& out,
               bool) const override {
    check_pair(left, right, range, "opencv-bm", o_.blockSize);
    auto bm = cv::StereoBM::create(opencv_num_disparities(range), o_.blockSize);
    bm->setMinDisparity(range.min);
    bm->setPreFilterType(o_.preFilterType == "xsobel" ? cv::StereoBM::PREFILTER_XSOBEL
                                                      : cv::StereoBM::PREFILTER_NORMALIZED_RESPONSE);
    bm->setPreFilterSize(o_.preFilterSize);
    bm->setPreFilterCap(o_.preFilterCap);
    bm->setTextureThreshold(o_.textureThreshold);
    bm->setUniquenessRatio(o_.uniquenessRatio);
    bm->setSpeckleWindowSize(o_.speckleWindowSize);
    bm->setSpeckleRange(o_.speckleRange);
    bm->setDisp12MaxDiff(o_.disp12MaxDiff);
    out = {compute_float(*bm, left, right, range, "opencv-bm"), cv::Mat()};
  }

 private:
  OpenCvBmOptions o_;
};

class SgbmMatcher : public Matcher {
 public:
  explicit SgbmMatcher(OpenCvSgbmOptions o) : o_(std::move(o)) {}
  void compute(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range, MatchResult& out,
               bool) const override {
    check_pair(left, right, range, "opencv-sgbm", o_.blockSize);
    int mode = o_.mode == "sgbm" ? cv::StereoSGBM::MODE_SGBM
             : o_.mode == "hh"   ? cv::StereoSGBM::MODE_HH
             : o_.mode == "hh4"  ? cv::StereoSGBM::MODE_HH4
                                 : cv::StereoSGBM::MODE_SGBM_3WAY;
    auto sgbm = cv::StereoSGBM::create(range.min, opencv_num_disparities(range), o_.blockSize, o_.P1,
                                       o_.P2, o_.disp12MaxDiff, o_.preFilterCap, o_.uniquenessRatio,
                                       o_.speckleWindowSize, o_.speckleRange, mode);
    out = {compute_float(*sgbm, left, right, range, "opencv-sgbm"), cv::Mat()};
  }

 private:
  OpenCvSgbmOptions o_;
};

}  // namespace

std::vector<std::string> OpenCvBmOptions::violations() const {
  std::vector<std::string> v;
  if (blockSize % 2 == 0) v.push_back("bm.blockSize = " + std::to_string(blockSize) + ": must be odd");
  if (preFilterSize % 2 == 0)
    v.push_back("bm.preFilterSize = " + std::to_string(preFilterSize) + ": must be odd");
  return v;
}

std::vector<std::string> OpenCvSgbmOptions::violations() const {
  std::vector<std::string> v;
  if (blockSize % 2 == 0) v.push_back("sgbm.blockSize = " + std::to_string(blockSize) + ": must be odd");
  // OpenCV silently raises P2 to P1 + 1; we refuse instead.
  if (P2 <= P1)
    v.push_back("sgbm.P2 = " + std::to_string(P2) + ": must be > sgbm.P1 (" + std::to_string(P1) + ")");
  return v;
}

int opencv_num_disparities(const DisparityRange& range) {
  int span = range.max - range.min;
  return std::max(16, (span + 15) / 16 * 16);
}

cv::Mat opencv_fixed_to_float(const cv::Mat& fixed16, int min_disparity) {
  CV_Assert(fixed16.type() == CV_16SC1);
  cv::Mat out(fixed16.size(), CV_32FC1);
  const int lowest_valid = min_disparity * 16;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < fixed16.rows; ++y) {
    const int16_t* s = fixed16.ptr<int16_t>(y);
    float* d = out.ptr<float>(y);
    for (int x = 0; x < fixed16.cols; ++x) d[x] = s[x] < lowest_valid ? nan : s[x] / 16.0f;
  }
  return out;
}

MatcherInfo opencv_bm_info() {
  return {"opencv-bm", "OpenCV StereoBM block matching (8-bit)", "bm.", false,
          [](OptionSet& o) { declare_options(o, "bm.", OpenCvBmOptions{}, "opencv-bm"); },
          [](const OptionSet& o) { return load_options<OpenCvBmOptions>(o, "bm.").violations(); },
          [](const OptionSet& o) -> std::unique_ptr<Matcher> {
            auto opts = load_options<OpenCvBmOptions>(o, "bm.");
            throw_violations("opencv-bm", opts.violations());
            return std::make_unique<BmMatcher>(opts);
          }};
}

MatcherInfo opencv_sgbm_info() {
  return {"opencv-sgbm", "OpenCV StereoSGBM semi-global block matching (8-bit)", "sgbm.", false,
          [](OptionSet& o) { declare_options(o, "sgbm.", OpenCvSgbmOptions{}, "opencv-sgbm"); },
          [](const OptionSet& o) { return load_options<OpenCvSgbmOptions>(o, "sgbm.").violations(); },
          [](const OptionSet& o) -> std::unique_ptr<Matcher> {
            auto opts = load_options<OpenCvSgbmOptions>(o, "sgbm.");
            throw_violations("opencv-sgbm", opts.violations());
            return std::make_unique<SgbmMatcher>(opts);
          }};
}

}  // namespace noctua::stereo
