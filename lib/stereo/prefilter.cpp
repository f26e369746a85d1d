#include "stereo/prefilter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <vector>


#include "core/error.hpp"

namespace noctua::stereo {

namespace {

constexpr int kMaxBox = 255;  // keeps the exact int64 difference-of-boxes products in range

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void check_box(std::vector<std::string>& v, const std::string& key, int box, int min_box) {
  if (box < min_box || box > kMaxBox || box % 2 == 0)
    v.push_back(key + " = " + std::to_string(box) + ": must be odd, in [" + std::to_string(min_box) + ", " +
                std::to_string(kMaxBox) + "]");
}

void check_stretch(std::vector<std::string>& v, const std::string& p, double low, double high) {
  if (!(low >= 0 && low <= 100)) v.push_back(p + "stretch.low = " + num(low) + ": must be in [0, 100]");
  if (!(high >= 0 && high <= 100)) v.push_back(p + "stretch.high = " + num(high) + ": must be in [0, 100]");
  if (!(high > low))
    v.push_back(p + "stretch.high = " + num(high) + ": must exceed " + p + "stretch.low (" + num(low) + ")");
}

void check_dob(std::vector<std::string>& v, const std::string& p, int small_box, int large_box, double gain) {
  check_box(v, p + "dob.small", small_box, 1);
  check_box(v, p + "dob.large", large_box, 3);
  if (small_box >= large_box)
    v.push_back(p + "dob.small = " + std::to_string(small_box) + ": must be smaller than " + p + "dob.large (" +
                std::to_string(large_box) + ")");
  if (!(gain > 0 && std::isfinite(gain))) v.push_back(p + "dob.gain = " + num(gain) + ": must be > 0");
}

void check_gamma(std::vector<std::string>& v, const std::string& p, double gamma) {
  if (!(gamma > 0 && std::isfinite(gamma))) v.push_back(p + "gamma.value = " + num(gamma) + ": must be > 0");
}

void check_input(const cv::Mat& g, const char* step) {
  if (g.empty()) throw_usage("prefilter", "", "", "", std::string(step) + ": empty image");
  if (g.type() != CV_8UC1 && g.type() != CV_16UC1)
    throw_usage("prefilter", "", "", "",
                std::string(step) + ": input must be CV_8UC1 or CV_16UC1, not " + cv::typeToString(g.type()));
}

int max_of(const cv::Mat& g) { return g.depth() == CV_8U ? 255 : 65535; }
int mid_of(const cv::Mat& g) { return g.depth() == CV_8U ? 128 : 32768; }

// floor(a / b) for b > 0.
int64_t floor_div(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
// a / b rounded half up, b > 0.
int64_t div_round(int64_t a, int64_t b) { return floor_div(2 * a + b, 2 * b); }

// Applies a per-value table (size M + 1) to every pixel.
template <class T>
cv::Mat apply_lut(const cv::Mat& g, const std::vector<T>& lut) {
  cv::Mat out(g.size(), g.type());
  for (int y = 0; y < g.rows; ++y) {
    const T* s = g.ptr<T>(y);
    T* o = out.ptr<T>(y);
    for (int x = 0; x < g.cols; ++x) o[x] = lut[s[x]];
  }
  return out;
}

cv::Mat lut_of(const cv::Mat& g, const std::function<int(int)>& f) {
  const int m = max_of(g);
  if (g.depth() == CV_8U) {
    std::vector<uint8_t> lut(m + 1);
    for (int v = 0; v <= m; ++v) lut[v] = static_cast<uint8_t>(f(v));
    return apply_lut(g, lut);
  }
  std::vector<uint16_t> lut(m + 1);
  for (int v = 0; v <= m; ++v) lut[v] = static_cast<uint16_t>(f(v));
  return apply_lut(g, lut);
}

// Value at rank floor(p / 100 * (N - 1)) through the exact histogram.
int percentile_value(const cv::Mat& g, const std::vector<size_t>& hist, double pct) {
  const size_t target = static_cast<size_t>(pct / 100.0 * static_cast<double>(g.total() - 1));
  size_t acc = 0;
  for (size_t v = 0; v < hist.size(); ++v) {
    acc += hist[v];
    if (acc > target) return static_cast<int>(v);
  }
  return static_cast<int>(hist.size()) - 1;
}

template <class T>
std::vector<size_t> histogram(const cv::Mat& g) {
  std::vector<size_t> hist(size_t(std::numeric_limits<T>::max()) + 1, 0);
  for (int y = 0; y < g.rows; ++y) {
    const T* p = g.ptr<T>(y);
    for (int x = 0; x < g.cols; ++x) ++hist[p[x]];
  }
  return hist;
}

// Exact sums over the box x box windows centred on every pixel of `g`, with
// replicated borders: running column sums down the rows, then running sums of
// them along each row. Integers throughout (a 255 x 255 box of 16-bit pixels
// sums to under 2^32), so they equal the integral-image sums exactly; buffers
// are reused per thread (fresh pages cost more than the pass on a VM).
class BoxSums {
 public:
  // slot: which of the thread's two buffers holds the sums (dob keeps two at once).
  BoxSums(const cv::Mat& g, int box, int slot) : box_(box), cols_(g.cols), sums_(buffer(slot)) {
    if (g.depth() == CV_8U) fill<uint8_t>(g);
    else fill<uint16_t>(g);
  }
  // Sum over the box x box window centred on (x, y).
  int64_t sum(int y, int x) const { return int64_t(sums_[size_t(y) * size_t(cols_) + size_t(x)]); }

 private:
  static std::vector<uint32_t>& buffer(int slot) {
    thread_local std::vector<uint32_t> b[2];
    return b[slot];
  }
  template <class T>
  void fill(const cv::Mat& g) {
    const int W = g.cols, H = g.rows, h = box_ / 2;
    // The column sums of a row with h + 1 copies of the first one before them and
    // h of the last one after (the replicated border): ext[i] = column i - h - 1.
    thread_local std::vector<uint32_t> ext;
    ext.assign(size_t(W) + 2 * size_t(h) + 1, 0);
    uint32_t* col = ext.data() + h + 1;
    std::vector<uint32_t>& out = sums_;
    out.resize(size_t(W) * size_t(H));
    auto row = [&](int y) { return g.ptr<T>(std::clamp(y, 0, H - 1)); };
    for (int dy = -h; dy <= h; ++dy) {
      const T* r = row(dy);
      for (int x = 0; x < W; ++x) col[x] += r[x];
    }
    for (int y = 0; y < H; ++y) {
      if (y > 0) {  // the window moves down a row: add the entering row, drop the leaving one
        const T* in = row(y + h);
        const T* gone = row(y - h - 1);
        for (int x = 0; x < W; ++x) col[x] += uint32_t(in[x]) - uint32_t(gone[x]);
      }
      std::fill(ext.begin(), ext.begin() + h + 1, col[0]);
      std::fill(ext.begin() + h + 1 + W, ext.end(), col[W - 1]);
      uint32_t acc = 0;  // the window of pixel 0: ext[1 .. 2h + 1]
      for (int i = 1; i <= 2 * h + 1; ++i) acc += ext[size_t(i)];
      uint32_t* o = out.data() + size_t(y) * size_t(W);
      o[0] = acc;
      for (int x = 1; x < W; ++x) acc += ext[size_t(x + 2 * h + 1)] - ext[size_t(x)], o[x] = acc;
    }
  }
  int box_, cols_;
  std::vector<uint32_t>& sums_;
};

// out = mid + response(box sums, pixel), saturated; `response` returns the signed
// result already rounded.
template <class T, class F>
void offset_response(const cv::Mat& g, cv::Mat& out, const F& response) {
  const int64_t m = std::numeric_limits<T>::max(), mid = (m + 1) / 2;
  for (int y = 0; y < g.rows; ++y) {
    const T* s = g.ptr<T>(y);
    T* o = out.ptr<T>(y);
    for (int x = 0; x < g.cols; ++x) o[x] = static_cast<T>(std::clamp<int64_t>(mid + response(y, x, s[x]), 0, m));
  }
}

template <class F>
cv::Mat offset_image(const cv::Mat& g, const F& response) {
  cv::Mat out(g.size(), g.type());
  if (g.depth() == CV_8U) offset_response<uint8_t>(g, out, response);
  else offset_response<uint16_t>(g, out, response);
  return out;
}

}  // namespace

std::vector<std::string> PrefilterOptions::violations(const std::string& p) const {
  std::vector<std::string> v;
  check_stretch(v, p, stretch_low, stretch_high);
  check_box(v, p + "bandpass.box", bandpass_box, 3);
  check_dob(v, p, dob_small, dob_large, dob_gain);
  check_gamma(v, p, gamma_value);
  return v;
}

cv::Mat percentile_stretch(const cv::Mat& gray, double low_pct, double high_pct) {
  check_input(gray, "stretch");
  std::vector<std::string> v;
  check_stretch(v, kPrefilterPrefix, low_pct, high_pct);
  throw_violations("prefilter", v);
  const auto hist = gray.depth() == CV_8U ? histogram<uint8_t>(gray) : histogram<uint16_t>(gray);
  const int lo = percentile_value(gray, hist, low_pct);
  const int hi = percentile_value(gray, hist, high_pct);
  const int m = max_of(gray), mid = mid_of(gray);
  return lut_of(gray, [&](int x) -> int {
    if (x <= lo) return x < lo || lo < hi ? 0 : mid;
    if (x >= hi) return m;
    return static_cast<int>(div_round(int64_t(x - lo) * m, hi - lo));
  });
}

cv::Mat band_pass(const cv::Mat& gray, int box) {
  check_input(gray, "bandpass");
  std::vector<std::string> v;
  check_box(v, std::string(kPrefilterPrefix) + "bandpass.box", box, 3);
  throw_violations("prefilter", v);
  const BoxSums sums(gray, box, 0);
  const int64_t n = int64_t(box) * box;
  // div_round(a, n) = floor((2a + n) / 2n) through one double division: |2a + n|
  // < 2^34 and 2n <= 130050 are exact in a double, and the correctly rounded
  // quotient (|q| <= 65536, error < 1e-11) cannot cross an integer, which an
  // inexact quotient is at least 1 / 2n away from; an exact one is representable.
  const double two_n = 2.0 * double(n);
  return offset_image(gray, [&](int y, int x, int64_t p) {
    return static_cast<int64_t>(std::floor(double(2 * (n * p - sums.sum(y, x)) + n) / two_n));
  });
}

cv::Mat dob_log(const cv::Mat& gray, int small_box, int large_box, double gain) {
  check_input(gray, "dob");
  std::vector<std::string> v;
  check_dob(v, kPrefilterPrefix, small_box, large_box, gain);
  throw_violations("prefilter", v);
  const BoxSums small_sums(gray, small_box, 0), large_sums(gray, large_box, 1);
  const int64_t ns = int64_t(small_box) * small_box, nl = int64_t(large_box) * large_box;
  const double scale = gain / static_cast<double>(ns * nl);
  return offset_image(gray, [&](int y, int x, int64_t) {
    // Exact integer numerator: a constant image (or a constant offset) cancels to 0.
    const int64_t d = small_sums.sum(y, x) * nl - large_sums.sum(y, x) * ns;
    return static_cast<int64_t>(std::floor(static_cast<double>(d) * scale + 0.5));
  });
}

cv::Mat gamma_correct(const cv::Mat& gray, double gamma) {
  check_input(gray, "gamma");
  std::vector<std::string> v;
  check_gamma(v, kPrefilterPrefix, gamma);
  throw_violations("prefilter", v);
  const double m = max_of(gray);
  auto f = [&](int x) { return static_cast<int>(std::floor(m * std::pow(x / m, gamma) + 0.5)); };
  if (gray.depth() == CV_8U) return lut_of(gray, f);
  // The 16-bit table takes 65536 pow() calls, several times the cost of applying
  // it to a 320 x 256 frame: each thread keeps the last one it built.
  thread_local double cached_gamma = std::numeric_limits<double>::quiet_NaN();
  thread_local std::vector<uint16_t> lut;
  if (!(cached_gamma == gamma)) {
    lut.resize(size_t(m) + 1);
    for (int v = 0; v <= int(m); ++v) lut[size_t(v)] = static_cast<uint16_t>(f(v));
    cached_gamma = gamma;
  }
  return apply_lut(gray, lut);
}

const std::vector<PrefilterStep>& prefilter_steps() {
  static const std::vector<PrefilterStep> steps = {
      {"stretch", "Per-frame percentile contrast stretch: stretch.low % -> 0, stretch.high % -> max",
       [](const PrefilterOptions& o) { return o.stretch_enable; },
       [](const cv::Mat& g, const PrefilterOptions& o) { return percentile_stretch(g, o.stretch_low, o.stretch_high); }},
      {"bandpass", "Subtract the mean over a bandpass.box square (removes left/right intensity offsets)",
       [](const PrefilterOptions& o) { return o.bandpass_enable; },
       [](const cv::Mat& g, const PrefilterOptions& o) { return band_pass(g, o.bandpass_box); }},
      {"dob", "Laplacian-of-Gaussian enhancement: gain * (small box mean - large box mean)",
       [](const PrefilterOptions& o) { return o.dob_enable; },
       [](const cv::Mat& g, const PrefilterOptions& o) { return dob_log(g, o.dob_small, o.dob_large, o.dob_gain); }},
      {"gamma", "Gamma correction: max * (in / max)^gamma.value",
       [](const PrefilterOptions& o) { return o.gamma_enable; },
       [](const cv::Mat& g, const PrefilterOptions& o) { return gamma_correct(g, o.gamma_value); }},
  };
  return steps;
}

std::vector<std::string> enabled_steps(const PrefilterOptions& options) {
  std::vector<std::string> names;
  for (const auto& s : prefilter_steps())
    if (s.enabled(options)) names.push_back(s.name);
  return names;
}

cv::Mat apply_prefilters(const cv::Mat& gray, const PrefilterOptions& options) {
  check_input(gray, "input");
  throw_violations("prefilter", options.violations());
  cv::Mat out = gray;
  for (const auto& s : prefilter_steps())
    if (s.enabled(options)) out = s.apply(out, options);
  return out;
}

}  // namespace noctua::stereo
