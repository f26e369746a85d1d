#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/parallel.hpp"

#include "core/error.hpp"
#include "filter/filter.hpp"

namespace noctua::filter {
namespace {

constexpr uint32_t kExponent = 0x7f800000u;  // finite <=> exponent bits not all ones (NaN, inf invalid)

// Counts one row's valid-before / removed / added / changed pixels between the
// disparity before (b) and after (a) a filter, on the floats' bits in 32-bit
// lanes (so that it vectorises). rv: the row of removed_value, finite exactly
// where an earlier filter removed the pixel. kMasked: b holds only where rv is
// NaN (elsewhere the pixel was invalid before). kInit (first filter): rv is
// written here, b where the filter removed the pixel and NaN elsewhere, instead
// of a separate fill.
template <bool kMasked, bool kInit>
void count_row(const uint32_t* b, const uint32_t* a, uint32_t* rv, int n, int32_t& valid, int32_t& removed,
               int32_t& added, int32_t& changed) {
  const uint32_t nan = 0x7fc00000u;
  for (int x = 0; x < n; ++x) {
    int32_t was = (b[x] & kExponent) != kExponent;
    if (kMasked) was &= (rv[x] & kExponent) == kExponent;
    const int32_t is = (a[x] & kExponent) != kExponent;
    const int32_t gone = was & (is ^ 1);
    valid += was, removed += gone, added += (was ^ 1) & is;
    changed += was & is & (a[x] != b[x]);  // bitwise: -0 vs +0 counts as changed
    if (kInit) rv[x] = gone ? b[x] : nan;
  }
}

}  // namespace

std::vector<std::string> parse_chain(const std::string& text, const std::string& key) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = std::min(text.find(',', start), text.size());
    const std::string name = text.substr(start, end - start);
    if (!name.empty()) {
      if (!find_filter(name)) {
        const std::string near = nearest_name(name, filter_names());
        throw_usage("filter", "", key, text,
                    "unknown filter '" + name + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)"));
      }
      out.push_back(name);
    }
    start = end + 1;
  }
  if (out.empty()) throw_usage("filter", "", key, text, "names no filter");
  if (out.size() > 255) throw_usage("filter", "", key, text, "at most 255 filters");
  return out;
}

void run_chain(const cv::Mat& input, const std::vector<const Filter*>& chain, const std::vector<std::string>& names,
               const FilterInputs& in, ChainResult& r) {
  if (input.type() != CV_32FC1) throw_usage("filter", "", "", "", "disparity must be one-channel float");
  // The input stays readable throughout (the counts compare with it): when it
  // shares memory with one of the outputs, a copy of it is used.
  thread_local cv::Mat own_copy;
  auto overlaps = [&input](const cv::Mat& m) {
    return !m.empty() && input.datastart < m.dataend && m.datastart < input.dataend;
  };
  const bool shared = !input.empty() && (overlaps(r.disparity) || overlaps(r.removed_by) || overlaps(r.removed_value));
  if (shared) input.copyTo(own_copy);
  const cv::Mat& disp = shared ? own_copy : input;
  r.disparity.create(disp.size(), CV_32FC1);
  r.removed_by.create(disp.size(), CV_8UC1);
  r.removed_value.create(disp.size(), CV_32FC1);
  // The copy and the zeroing in parallel row blocks (memcpy / memset: cv::Mat's
  // setTo costs several times more here).
  constexpr int kCopyRows = 64;
  parallel_for_each_index((disp.rows + kCopyRows - 1) / kCopyRows, [&](size_t blk) {
    for (int y = int(blk) * kCopyRows; y < std::min(disp.rows, int(blk + 1) * kCopyRows); ++y) {
      std::memcpy(r.disparity.ptr<float>(y), disp.ptr<float>(y), sizeof(float) * disp.cols);
      std::memset(r.removed_by.ptr<uint8_t>(y), 0, disp.cols);
    }
  });
  if (chain.empty()) r.removed_value.setTo(std::numeric_limits<float>::quiet_NaN());  // else the first count writes it
  r.stats.clear();
  const double total = std::max<double>(1, double(disp.total()));
  // Reused between frames: fresh image-sized buffers cost page faults.
  thread_local cv::Mat before;
  thread_local std::vector<std::array<long long, 4>> counts;
  // While every filter so far only removed pixels, the disparity a filter saw is
  // the input where removed_by is 0 and NaN elsewhere: no copy of it is needed.
  bool removals_only = true;
  for (size_t k = 0; k < chain.size(); ++k) {
    FilterStats s;
    s.name = names[k];
    if (!removals_only) r.disparity.copyTo(before);
    const auto t0 = std::chrono::steady_clock::now();
    chain[k]->apply(r.disparity, in);
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Per row block (fixed partition); the counts are summed in block order.
    // The counting pass works on the floats' bits in 32-bit lanes (so that it
    // vectorises); labels are written only in rows with removals.
    constexpr int kRows = 32;
    const int blocks = (disp.rows + kRows - 1) / kRows;
    counts.assign(blocks, {0, 0, 0, 0});  // valid before, removed, added, changed
    const uint8_t tag = static_cast<uint8_t>(k + 1);
    // The workers must use this thread's buffers, not their own thread_locals.
    const cv::Mat& prev = removals_only ? disp : before;
    const bool masked = removals_only && k > 0;  // prev is valid only where removed_by is 0 (removed_value NaN)
    auto& sums = counts;
    parallel_for_each_index(blocks, [&](size_t blk) {
      long long valid = 0, removed = 0, added = 0, changed = 0;
      for (int y = int(blk) * kRows; y < std::min(disp.rows, int(blk + 1) * kRows); ++y) {
        const uint32_t* b = prev.ptr<uint32_t>(y);
        const uint32_t* a = r.disparity.ptr<uint32_t>(y);
        uint32_t* rv = r.removed_value.ptr<uint32_t>(y);
        int32_t row_valid = 0, row_removed = 0, row_added = 0, row_changed = 0;
        if (k == 0)
          count_row<false, true>(b, a, rv, disp.cols, row_valid, row_removed, row_added, row_changed);
        else if (masked)
          count_row<true, false>(b, a, rv, disp.cols, row_valid, row_removed, row_added, row_changed);
        else
          count_row<false, false>(b, a, rv, disp.cols, row_valid, row_removed, row_added, row_changed);
        valid += row_valid, removed += row_removed, added += row_added, changed += row_changed;
        if (!row_removed) continue;
        const float* bf = prev.ptr<float>(y);
        const float* af = r.disparity.ptr<float>(y);
        uint8_t* label = r.removed_by.ptr<uint8_t>(y);
        float* value = r.removed_value.ptr<float>(y);
        // Chunks without a removal are skipped on a vectorised test (removals come in runs).
        constexpr int kChunk = 16;
        for (int x0 = 0; x0 < disp.cols; x0 += kChunk) {
          const int x1 = std::min(disp.cols, x0 + kChunk);
          if (x1 - x0 == kChunk) {
            int32_t any = 0;
            for (int x = x0; x < x1; ++x)
              any |= ((b[x] & kExponent) != kExponent) & ((a[x] & kExponent) == kExponent) &
                     (!masked | ((rv[x] & kExponent) == kExponent));
            if (!any) continue;
          }
          for (int x = x0; x < x1; ++x)
            if (std::isfinite(bf[x]) && !std::isfinite(af[x]) && (!masked || label[x] == 0)) label[x] = tag, value[x] = bf[x];
        }
      }
      sums[blk] = {valid, removed, added, changed};
    });
    for (const auto& c : counts) s.valid_in += c[0], s.removed += c[1], s.added += c[2], s.changed += c[3];
    s.density_before = double(s.valid_in) / total;
    s.density_after = double(s.valid_in - s.removed + s.added) / total;
    removals_only = removals_only && s.added == 0 && s.changed == 0;
    r.stats.push_back(s);
  }
}

}  // namespace noctua::filter
