#include <array>
#include <chrono>
#include <cmath>
#include <vector>

#include "core/parallel.hpp"

#include "core/error.hpp"
#include "filter/filter.hpp"

namespace noctua::filter {
namespace {

long long count_valid(const cv::Mat& d) {
  long long n = 0;
  for (int y = 0; y < d.rows; ++y) {
    const uint32_t* p = d.ptr<uint32_t>(y);
    int32_t row = 0;  // finite <=> exponent bits not all ones; 32-bit lanes vectorise
    for (int x = 0; x < d.cols; ++x) row += (p[x] & 0x7f800000u) != 0x7f800000u;
    n += row;
  }
  return n;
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

void run_chain(const cv::Mat& disp, const std::vector<const Filter*>& chain, const std::vector<std::string>& names,
               const FilterInputs& in, ChainResult& r) {
  if (disp.type() != CV_32FC1) throw_usage("filter", "", "", "", "disparity must be one-channel float");
  disp.copyTo(r.disparity);
  r.removed_by.create(disp.size(), CV_8UC1);
  r.removed_by.setTo(0);
  r.removed_value.create(disp.size(), CV_32FC1);
  r.removed_value.setTo(std::numeric_limits<float>::quiet_NaN());
  r.stats.clear();
  const double total = std::max<double>(1, double(disp.total()));
  // Reused between frames: fresh image-sized buffers cost page faults.
  thread_local cv::Mat before;
  thread_local std::vector<std::array<long long, 3>> counts;
  long long valid = count_valid(disp);
  for (size_t k = 0; k < chain.size(); ++k) {
    FilterStats s;
    s.name = names[k];
    r.disparity.copyTo(before);
    s.valid_in = valid;
    const auto t0 = std::chrono::steady_clock::now();
    chain[k]->apply(r.disparity, in);
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Per row block (fixed partition); the counts are summed in block order.
    // The counting pass works on the floats' bits in 32-bit lanes (so that it
    // vectorises); labels and values are written only in rows with removals.
    constexpr int kRows = 32;
    const int blocks = (disp.rows + kRows - 1) / kRows;
    counts.assign(blocks, {0, 0, 0});  // removed, added, changed
    const uint8_t tag = static_cast<uint8_t>(k + 1);
    // The workers must use this thread's buffers, not their own thread_locals.
    const cv::Mat& prev = before;
    auto& sums = counts;
    parallel_for_each_index(blocks, [&](size_t blk) {
      long long removed = 0, added = 0, changed = 0;
      for (int y = int(blk) * kRows; y < std::min(disp.rows, int(blk + 1) * kRows); ++y) {
        const uint32_t* b = prev.ptr<uint32_t>(y);
        const uint32_t* a = r.disparity.ptr<uint32_t>(y);
        int32_t row_removed = 0, row_added = 0, row_changed = 0;
        for (int x = 0; x < disp.cols; ++x) {
          // Finite <=> exponent bits not all ones (NaN and inf are invalid).
          const int32_t was = (b[x] & 0x7f800000u) != 0x7f800000u, is = (a[x] & 0x7f800000u) != 0x7f800000u;
          row_removed += was & (is ^ 1), row_added += (was ^ 1) & is;
          row_changed += was & is & (a[x] != b[x]);  // bitwise: -0 vs +0 counts as changed
        }
        removed += row_removed, added += row_added, changed += row_changed;
        if (!row_removed) continue;
        const float* bf = prev.ptr<float>(y);
        const float* af = r.disparity.ptr<float>(y);
        uint8_t* label = r.removed_by.ptr<uint8_t>(y);
        float* value = r.removed_value.ptr<float>(y);
        for (int x = 0; x < disp.cols; ++x)
          if (std::isfinite(bf[x]) && !std::isfinite(af[x])) label[x] = tag, value[x] = bf[x];
      }
      sums[blk] = {removed, added, changed};
    });
    for (const auto& c : counts) s.removed += c[0], s.added += c[1], s.changed += c[2];
    s.density_before = double(s.valid_in) / total;
    s.density_after = double(s.valid_in - s.removed + s.added) / total;
    valid = valid - s.removed + s.added;
    r.stats.push_back(s);
  }
}

}  // namespace noctua::filter
