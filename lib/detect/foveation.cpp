#include "detect/foveation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "detect/disparity_validity.hpp"
#include "core/parallel.hpp"

namespace noctua::detect {

namespace {

constexpr int kNodesPerChunk = 64;  // fixed: thread-count independent

// Lower-middle median of buf[0, n) (reorders it).
float median_of(float* buf, int n) {
  float* mid = buf + (n - 1) / 2;
  std::nth_element(buf, mid, buf + n);
  return *mid;
}

// Gathers the pixels px[0, n) of `image` (continuous: a row-major index is an
// element offset) into out; returns their sum.
template <class T>
double gather_intensity(const cv::Mat& image, const int* px, int n, float* out) {
  const T* base = image.ptr<T>();
  double sum = 0;
  for (int k = 0; k < n; ++k) sum += out[k] = float(base[px[k]]);
  return sum;
}

}  // namespace

std::vector<std::string> FoveationOptions::violations(const std::string& p) const {
  return range_violations(*this, p);
}

Foveation::Foveation(cv::Size size, const FoveationOptions& o) : opt_(o), size_(size) {
  std::vector<std::string> bad = o.violations();
  if (size.width <= 0 || size.height <= 0) {
    std::ostringstream s;
    s << "image size = " << size.width << "x" << size.height << ": must not be empty";
    bad.push_back(s.str());
  }
  const bool heading = o.centre_x >= 0 && o.centre_y >= 0;
  if (heading && (o.centre_x > size.width - 1 || o.centre_y > size.height - 1))
    bad.push_back(violation("fovea.centre_x", o.centre_x, "the heading point must lie inside the image"));
  throw_violations("fovea", bad);

  centre_ = heading ? cv::Point2d(o.centre_x, o.centre_y) : cv::Point2d((size.width - 1) / 2.0, (size.height - 1) / 2.0);
  const double r0 = o.fovea_radius_px;
  double rmax = 0;
  for (int v : {0, size.height - 1})
    for (int u : {0, size.width - 1}) rmax = std::max(rmax, std::hypot(u - centre_.x, v - centre_.y));
  rmax = std::max(rmax + 0.5, r0 * (1 + 1e-9));
  const double ring_scale = o.rings / std::log(rmax / r0);
  const int lp = o.rings * o.sectors, fg = o.fovea_grid;
  const int n_nodes = lp + fg * fg;
  const double cell = 2 * r0 / fg;

  map_.create(size, CV_32SC1);
  count_.assign(size_t(n_nodes), 0);
  for (int v = 0; v < size.height; ++v) {
    int* row = map_.ptr<int>(v);
    for (int u = 0; u < size.width; ++u) {
      const double x = u - centre_.x, y = v - centre_.y, r = std::hypot(x, y);
      int node;
      if (r < r0) {
        const int gx = std::clamp(int(std::floor((x + r0) / cell)), 0, fg - 1);
        const int gy = std::clamp(int(std::floor((y + r0) / cell)), 0, fg - 1);
        node = lp + gy * fg + gx;
      } else {
        const int ring = std::clamp(int(std::floor(ring_scale * std::log(r / r0))), 0, o.rings - 1);
        const int sector = std::clamp(int(std::floor(o.sectors * (std::atan2(y, x) + M_PI) / (2 * M_PI))), 0, o.sectors - 1);
        node = ring * o.sectors + sector;
      }
      row[u] = node;
      ++count_[size_t(node)];
    }
  }
  // Counting sort of the pixels by node: each node's list ascends (row-major).
  start_.assign(size_t(n_nodes) + 1, 0);
  for (int n = 0; n < n_nodes; ++n) start_[size_t(n) + 1] = start_[size_t(n)] + count_[size_t(n)];
  order_.resize(size_t(size.area()));
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (int v = 0; v < size.height; ++v) {
    const int* row = map_.ptr<int>(v);
    for (int u = 0; u < size.width; ++u) order_[size_t(fill[size_t(row[u])]++)] = v * size.width + u;
  }

  centroid_.assign(size_t(n_nodes), cv::Point2f(NAN, NAN));
  for (int n = 0; n < n_nodes; ++n) {
    if (count_[size_t(n)] == 0) continue;
    double su = 0, sv = 0;
    for (int k = start_[size_t(n)]; k < start_[size_t(n) + 1]; ++k) su += order_[size_t(k)] % size.width, sv += order_[size_t(k)] / size.width;
    centroid_[size_t(n)] = cv::Point2f(float(su / count_[size_t(n)]), float(sv / count_[size_t(n)]));
  }

  auto active = [&](int n) { return count_[size_t(n)] > 0; };
  auto add = [&](int a, int b) {
    if (a != b && active(a) && active(b)) edges_.emplace_back(std::min(a, b), std::max(a, b));
  };
  for (int ring = 0; ring < o.rings; ++ring)
    for (int s = 0; s < o.sectors; ++s) {
      const int n = ring * o.sectors + s;
      if (ring + 1 < o.rings) add(n, n + o.sectors);
      add(n, ring * o.sectors + (s + 1) % o.sectors);
    }
  for (int gy = 0; gy < fg; ++gy)
    for (int gx = 0; gx < fg; ++gx) {
      const int n = lp + gy * fg + gx;
      if (gx + 1 < fg) add(n, n + 1);
      if (gy + 1 < fg) add(n, n + fg);
    }
  // Fovea <-> ring 0 where their pixels touch (the disc's rim is not a grid line).
  for (int v = 0; v < size.height; ++v) {
    const int* row = map_.ptr<int>(v);
    const int* below = v + 1 < size.height ? map_.ptr<int>(v + 1) : nullptr;
    for (int u = 0; u < size.width; ++u) {
      const int a = row[u];
      for (int b : {u + 1 < size.width ? row[u + 1] : a, below ? below[u] : a})
        if ((a >= lp) != (b >= lp)) add(a, b);
    }
  }
  std::sort(edges_.begin(), edges_.end());
  edges_.erase(std::unique(edges_.begin(), edges_.end()), edges_.end());

  for (int first = 0; first < n_nodes; first += kNodesPerChunk) {
    const int last = std::min(n_nodes, first + kNodesPerChunk);
    int biggest = 0;
    for (int n = first; n < last; ++n) biggest = std::max(biggest, count_[size_t(n)]);
    chunks_.emplace_back(first, last);
    gather_.emplace_back(size_t(biggest) * 2);
  }
}

void Foveation::foveate(const cv::Mat& image, const cv::Mat& disparity, FoveatedNodes& out) const {
  const int depth = image.depth();
  if (image.channels() != 1 || (depth != CV_8U && depth != CV_16U && depth != CV_32F))
    throw_usage("fovea", "", "image type", cv::typeToString(image.type()), "must be one channel 8U, 16U or 32F");
  if (disparity.type() != CV_32FC1)
    throw_usage("fovea", "", "disparity type", cv::typeToString(disparity.type()), "must be CV_32FC1");
  if (image.size() != size_ || disparity.size() != size_) {
    std::ostringstream s;
    s << image.cols << "x" << image.rows << " / " << disparity.cols << "x" << disparity.rows;
    std::ostringstream w;
    w << "image and disparity must be " << size_.width << "x" << size_.height << " (the foveation's geometry)";
    throw_usage("fovea", "", "size", s.str(), w.str());
  }
  // Views (ROIs) are copied once so that a pixel index is an element offset.
  const cv::Mat img = image.isContinuous() ? image : image.clone();
  const cv::Mat dsp = disparity.isContinuous() ? disparity : disparity.clone();
  const size_t n_nodes = count_.size();
  out.intensity.resize(n_nodes);
  out.intensity_sum.resize(n_nodes);
  out.disparity.resize(n_nodes);
  out.valid.resize(n_nodes);
  const float* dbase = dsp.ptr<float>();
  parallel_for_each_index(chunks_.size(), [&](size_t c) {
    float* ibuf = gather_[c].data();
    float* dbuf = ibuf + gather_[c].size() / 2;
    for (int n = chunks_[c].first; n < chunks_[c].second; ++n) {
      const int cnt = count_[size_t(n)];
      const int* px = pixels(n);
      if (cnt == 0) {
        out.intensity[size_t(n)] = out.disparity[size_t(n)] = NAN;
        out.intensity_sum[size_t(n)] = 0;
        out.valid[size_t(n)] = 0;
        continue;
      }
      if (depth == CV_8U) {
        // 8-bit: a histogram gives the same lower median in O(n + 256), without
        // nth_element's passes over the node's pixels.
        int hist[256] = {};
        const uint8_t* base = img.ptr<uint8_t>();
        double sum = 0;
        for (int k = 0; k < cnt; ++k) ++hist[base[px[k]]], sum += base[px[k]];
        int value = 0;
        for (int seen = hist[0]; seen <= (cnt - 1) / 2;) seen += hist[++value];
        out.intensity_sum[size_t(n)] = sum;
        out.intensity[size_t(n)] = float(value);
      } else {
        out.intensity_sum[size_t(n)] = depth == CV_16U ? gather_intensity<uint16_t>(img, px, cnt, ibuf)
                                                       : gather_intensity<float>(img, px, cnt, ibuf);
        out.intensity[size_t(n)] = median_of(ibuf, cnt);
      }
      int nv = 0;
      for (int k = 0; k < cnt; ++k) {
        const float d = dbase[px[k]];
        if (valid_disparity(d, size_.width)) dbuf[nv++] = d;
      }
      out.valid[size_t(n)] = nv;
      out.disparity[size_t(n)] = nv > 0 && nv >= opt_.min_valid_fraction * cnt ? median_of(dbuf, nv) : NAN;
    }
  });
}

}  // namespace noctua::detect
