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
    const float* p = d.ptr<float>(y);
    for (int x = 0; x < d.cols; ++x) n += std::isfinite(p[x]) ? 1 : 0;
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
  for (size_t k = 0; k < chain.size(); ++k) {
    FilterStats s;
    s.name = names[k];
    static thread_local cv::Mat before_buffer;  // reused: a fresh copy per filter costs page faults
    // A reference, so that the workers below read this thread's copy, not their own.
    cv::Mat& before = before_buffer;
    r.disparity.copyTo(before);
    s.valid_in = count_valid(before);
    const auto t0 = std::chrono::steady_clock::now();
    chain[k]->apply(r.disparity, in);
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Per row block (fixed partition), branch-free so that it vectorises; the
    // counts are summed in block order.
    constexpr int kRows = 32;
    const int blocks = (disp.rows + kRows - 1) / kRows;
    std::vector<std::array<long long, 3>> counts(blocks, {0, 0, 0});  // removed, added, changed
    const uint8_t tag = static_cast<uint8_t>(k + 1);
    parallel_for_each_index(blocks, [&](size_t blk) {
      long long removed = 0, added = 0, changed = 0;
      for (int y = int(blk) * kRows; y < std::min(disp.rows, int(blk + 1) * kRows); ++y) {
        const float* b = before.ptr<float>(y);
        const float* a = r.disparity.ptr<float>(y);
        uint8_t* label = r.removed_by.ptr<uint8_t>(y);
        float* value = r.removed_value.ptr<float>(y);
        for (int x = 0; x < disp.cols; ++x) {
          const bool was = b[x] == b[x], is = a[x] == a[x];  // false for NaN
          const bool gone = was && !is;
          removed += gone, added += !was && is, changed += was && is && a[x] != b[x];
          label[x] = gone ? tag : label[x];
          value[x] = gone ? b[x] : value[x];
        }
      }
      counts[blk] = {removed, added, changed};
    });
    for (const auto& c : counts) s.removed += c[0], s.added += c[1], s.changed += c[2];
    s.density_before = double(s.valid_in) / total;
    s.density_after = double(s.valid_in - s.removed + s.added) / total;
    r.stats.push_back(s);
  }
}

}  // namespace noctua::filter
