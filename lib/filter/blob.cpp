#include "filter/blob.hpp"

#include <cmath>
#include <limits>
#include <vector>

namespace noctua::filter {
namespace {

// Union-find over provisional labels; a parent never exceeds its child, so one
// pass in increasing order flattens every label to its root.
int32_t find_root(std::vector<int32_t>& parent, int32_t a) {
  while (parent[a] != a) a = parent[a] = parent[parent[a]];
  return a;
}

void unite(std::vector<int32_t>& parent, int32_t a, int32_t b) {
  a = find_root(parent, a), b = find_root(parent, b);
  if (a < b) parent[b] = a;
  else if (b < a) parent[a] = b;
}

}  // namespace

// Two-pass connected-component labelling (4-connectivity): the relation "valid
// neighbours within max_diff_px" is symmetric, so the components are those a
// flood fill would find, at a fraction of its cost per pixel.
void remove_blobs(cv::Mat& disp, const BlobOptions& o) {
  const int W = disp.cols, H = disp.rows;
  if (W == 0 || H == 0) return;
  // Reused between calls of a thread: fresh buffers per frame cost more in page
  // faults than the labelling itself.
  thread_local std::vector<int32_t> label, parent;
  thread_local std::vector<int64_t> area;
  thread_local std::vector<uint8_t> small;
  label.resize(size_t(W) * H);  // every entry is written below: no zero fill
  parent.assign(1, 0);  // label 0: invalid pixel
  area.assign(1, 0);
  const float diff = static_cast<float>(o.max_diff_px);
  auto near = [diff](float a, float b) { return std::abs(a - b) <= diff; };  // false when either is NaN
  for (int y = 0; y < H; ++y) {
    const float* d = disp.ptr<float>(y);
    const float* up = y > 0 ? disp.ptr<float>(y - 1) : nullptr;
    int32_t* l = label.data() + size_t(y) * W;
    const int32_t* lu = y > 0 ? l - W : nullptr;
    for (int x = 0; x < W; ++x) {
      if (!std::isfinite(d[x])) {
        l[x] = 0;
        continue;
      }
      const bool left = x > 0 && l[x - 1] && near(d[x], d[x - 1]);
      const bool above = up && lu[x] && near(d[x], up[x]);
      if (left && above) {
        ++area[l[x - 1]];
        l[x] = l[x - 1];
        if (lu[x] != l[x - 1]) unite(parent, l[x - 1], lu[x]);
      } else if (left) {
        l[x] = l[x - 1];
        ++area[l[x]];
      } else if (above) {
        l[x] = lu[x];
        ++area[l[x]];
      } else {
        l[x] = static_cast<int32_t>(parent.size());
        parent.push_back(l[x]);
        area.push_back(1);
      }
    }
  }
  for (size_t i = 1; i < parent.size(); ++i) parent[i] = parent[parent[i]];
  // Areas per provisional label (counted in the first pass), summed into the
  // roots: one pass over the labels instead of one over the pixels.
  for (size_t i = parent.size(); i-- > 1;)
    if (parent[i] != int32_t(i)) area[parent[i]] += area[i];
  small.assign(parent.size(), 0);
  for (size_t i = 1; i < parent.size(); ++i) small[i] = area[parent[i]] < o.min_area_px;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < H; ++y) {
    float* row = disp.ptr<float>(y);
    const int32_t* l = label.data() + size_t(y) * W;
    for (int x = 0; x < W; ++x)
      if (small[l[x]]) row[x] = nan;  // small[0] = 0: invalid pixels stay
  }
}

}  // namespace noctua::filter
