#include "filter/blob.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/parallel.hpp"
#include "filter/run_check.hpp"

namespace noctua::filter {
namespace {

// A run of valid pixels of one row whose horizontal neighbours are all within
// max_diff_px of each other: [begin, end).
struct Segment {
  int32_t begin, end;
};

// Union-find over segment ids; a parent never exceeds its child, so one pass in
// increasing order flattens every id to its root.
int32_t find_root(int32_t* parent, int32_t a) {
  while (parent[a] != a) a = parent[a] = parent[parent[a]];
  return a;
}

void unite(int32_t* parent, int32_t a, int32_t b) {
  a = find_root(parent, a), b = find_root(parent, b);
  if (a < b) parent[b] = a;
  else if (b < a) parent[a] = b;
}

// Unites the segments of row y (ids from `id`) with those of row y - 1 (ids
// from `id_up`) that touch them. Two overlapping segments are one region iff
// some vertically adjacent pixel pair within the overlap is within max_diff.
void unite_rows(const float* up, const float* d, const Segment* su, int nu, const Segment* s, int n, int32_t id_up,
                int32_t id, float diff, int32_t* parent) {
  int i = 0, j = 0;
  while (i < nu && j < n) {
    const int lo = std::max(su[i].begin, s[j].begin), hi = std::min(su[i].end, s[j].end);
    if (lo < hi) {
      int x = lo;
      while (x < hi && !(std::abs(d[x] - up[x]) <= diff)) ++x;
      if (x < hi) unite(parent, id_up + i, id + j);
    }
    // Advance the segment that ends first (both when they end together).
    if (su[i].end <= s[j].end) ++i;
    else ++j;
  }
}

// Caller-owned scratch, reused between frames: fresh buffers per frame cost more
// in page faults than the labelling itself.
struct Scratch {
  std::vector<Segment> segments;  // row y's segments at [y * W, y * W + count[y])
  std::vector<int32_t> count, first, parent;  // first[y]: id of row y's first segment
  std::vector<int64_t> area;
};

Scratch& calling_thread_scratch() {
  thread_local Scratch scratch;
  return scratch;
}

constexpr int kRows = 32;  // fixed row blocks: the partition does not depend on the thread count
int block_count(int rows) { return (rows + kRows - 1) / kRows; }
std::pair<int, int> block_rows(size_t blk, int rows) { return {int(blk) * kRows, std::min(rows, int(blk + 1) * kRows)}; }

// Run-length connected-component labelling (4-connectivity): rows are cut into
// segments (in parallel, fixed row blocks), segments of consecutive rows are
// united within each block (in parallel, each block owns its ids) and then
// across the block boundaries (in order). The relation "valid neighbours within
// max_diff_px" is symmetric, so the components are those a flood fill would
// find, whatever the thread count.
// After it, sc.area[sc.parent[id]] is the area of segment id's region.
void label_regions(const cv::Mat& disp, double max_diff_px, Scratch& sc) {
  const int W = disp.cols, H = disp.rows;
  if (sc.segments.size() < size_t(W) * H) sc.segments.resize(size_t(W) * H);
  sc.count.resize(H);
  sc.first.resize(H + 1);
  const float diff = static_cast<float>(max_diff_px);
  const bool finite_diff = std::isfinite(diff);
  const int blocks = block_count(H);
  auto rows_of = [H](size_t blk) { return block_rows(blk, H); };
  parallel_for_each_index(blocks, [&](size_t blk) {
    for (int y = rows_of(blk).first; y < rows_of(blk).second; ++y) {
      const float* d = disp.ptr<float>(y);
      Segment* s = sc.segments.data() + size_t(y) * W;
      int n = 0, x = 0;
      while (x < W) {
        while (x < W && !std::isfinite(d[x])) ++x;
        if (x == W) break;
        const int begin = x++;
        // Whole chunks first (vectorised): with a finite diff, |d[x] - d[x-1]| <=
        // diff also says d[x] is finite, so a chunk that passes continues the run.
        if (finite_diff)
          while (x + kRunChunk <= W && steps_within(d + x, diff)) x += kRunChunk;
        while (x < W && std::isfinite(d[x]) && std::abs(d[x] - d[x - 1]) <= diff) ++x;
        s[n++] = {begin, x};
      }
      sc.count[y] = n;
    }
  });
  sc.first[0] = 0;
  for (int y = 0; y < H; ++y) sc.first[y + 1] = sc.first[y] + sc.count[y];
  const int32_t total = sc.first[H];
  sc.parent.resize(total);
  sc.area.resize(total);
  int32_t* parent = sc.parent.data();
  auto seg = [&](int y) { return sc.segments.data() + size_t(y) * W; };
  parallel_for_each_index(blocks, [&](size_t blk) {
    const auto [y0, y1] = rows_of(blk);
    for (int y = y0; y < y1; ++y) {
      const Segment* s = seg(y);
      for (int i = 0; i < sc.count[y]; ++i) parent[sc.first[y] + i] = sc.first[y] + i, sc.area[sc.first[y] + i] = s[i].end - s[i].begin;
      if (y > y0)
        unite_rows(disp.ptr<float>(y - 1), disp.ptr<float>(y), seg(y - 1), sc.count[y - 1], s, sc.count[y],
                   sc.first[y - 1], sc.first[y], diff, parent);
    }
  });
  for (int blk = 1; blk < blocks; ++blk) {
    const int y = blk * kRows;
    unite_rows(disp.ptr<float>(y - 1), disp.ptr<float>(y), seg(y - 1), sc.count[y - 1], seg(y), sc.count[y],
               sc.first[y - 1], sc.first[y], diff, parent);
  }
  for (int32_t i = 0; i < total; ++i) parent[i] = parent[parent[i]];
  // Areas per segment summed into the roots (after flattening, parent[i] is i's root).
  for (int32_t i = total; i-- > 0;)
    if (parent[i] != i) sc.area[parent[i]] += sc.area[i];
}

// Calls fn(row, segment, large) for every segment, in parallel over the
// row blocks; large: its region has at least min_area pixels.
template <class Fn>
void for_each_segment(const cv::Mat& disp, const Scratch& sc, int min_area, const Fn& fn) {
  const int W = disp.cols, H = disp.rows;
  parallel_for_each_index(block_count(H), [&](size_t blk) {
    const auto [y0, y1] = block_rows(blk, H);
    for (int y = y0; y < y1; ++y) {
      const Segment* s = sc.segments.data() + size_t(y) * W;
      for (int i = 0; i < sc.count[y]; ++i) fn(y, s[i], sc.area[sc.parent[sc.first[y] + i]] >= min_area);
    }
  });
}

}  // namespace

void remove_blobs(cv::Mat& disp, const BlobOptions& o) {
  if (disp.empty()) return;
  Scratch& sc = calling_thread_scratch();  // passed on: the workers must not use their own
  label_regions(disp, o.max_diff_px, sc);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for_each_segment(disp, sc, o.min_area_px, [&](int y, Segment s, bool large) {
    if (!large) std::fill(disp.ptr<float>(y) + s.begin, disp.ptr<float>(y) + s.end, nan);
  });
}

void mark_large_regions(const cv::Mat& disp, double max_diff_px, int min_area_px, cv::Mat& large) {
  large.create(disp.size(), CV_8UC1);
  large.setTo(0);
  if (disp.empty()) return;
  Scratch& sc = calling_thread_scratch();
  label_regions(disp, max_diff_px, sc);
  for_each_segment(disp, sc, min_area_px, [&](int y, Segment s, bool is_large) {
    if (is_large) std::fill(large.ptr<uint8_t>(y) + s.begin, large.ptr<uint8_t>(y) + s.end, uint8_t(1));
  });
}

}  // namespace noctua::filter
