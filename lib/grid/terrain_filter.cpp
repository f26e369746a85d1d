#include "grid/terrain_filter.hpp"

#include <algorithm>
#include <cmath>

#include "core/parallel.hpp"

namespace noctua::grid {

namespace {
constexpr int kFilterRowsPerChunk = 32;
constexpr int kFilterColsPerChunk = 64;

template <class Fn>
void for_row_chunks(int rows, Fn&& fn) {
  const size_t chunks = size_t((rows + kFilterRowsPerChunk - 1) / kFilterRowsPerChunk);
  parallel_for_each_index(chunks, [&](size_t k) {
    const int r0 = int(k) * kFilterRowsPerChunk, r1 = std::min(rows, r0 + kFilterRowsPerChunk);
    for (int r = r0; r < r1; ++r) fn(r);
  });
}
}  // namespace

void age_weighted_filter(const cv::Mat& elev, const cv::Mat& count, const cv::Mat& age,
                         const TerrainFilterOptions& o, cv::Mat& out, TerrainFilterScratch& s) {
  CV_Assert(elev.type() == CV_32FC1 && count.type() == CV_32FC1 && age.type() == CV_32FC1);
  CV_Assert(elev.size() == count.size() && elev.size() == age.size());
  out.create(elev.size(), CV_32FC1);
  if (o.radius <= 0) {
    elev.copyTo(out);
    return;
  }
  const int rows = elev.rows, cols = elev.cols, k = o.radius;
  s.w.create(elev.size(), CV_64FC1), s.we.create(elev.size(), CV_64FC1);
  s.row_w.create(elev.size(), CV_64FC1), s.row_we.create(elev.size(), CV_64FC1);
  const double ln_half = std::log(0.5) / o.age_half_life_s;
  // Weights, then the horizontal running sums of each row.
  for_row_chunks(rows, [&](int r) {
    const float* e = elev.ptr<float>(r);
    const float* n = count.ptr<float>(r);
    const float* a = age.ptr<float>(r);
    double* w = s.w.ptr<double>(r);
    double* we = s.we.ptr<double>(r);
    for (int c = 0; c < cols; ++c) {
      double wc = 0;
      if (std::isfinite(e[c]))
        wc = o.age_weighting ? std::min<double>(n[c], o.count_cap) / o.count_cap * std::exp(ln_half * std::max(0.f, a[c])) : 1.0;
      w[c] = wc, we[c] = wc * (wc > 0 ? e[c] : 0.0);
    }
    double* rw = s.row_w.ptr<double>(r);
    double* rwe = s.row_we.ptr<double>(r);
    double sw = 0, swe = 0;
    for (int c = 0; c < std::min(k, cols); ++c) sw += w[c], swe += we[c];
    for (int c = 0; c < cols; ++c) {
      if (c + k < cols) sw += w[c + k], swe += we[c + k];
      if (c - k - 1 >= 0) sw -= w[c - k - 1], swe -= we[c - k - 1];
      rw[c] = sw, rwe[c] = swe;
    }
  });
  // Vertical running sums of the row sums, down fixed chunks of columns (each
  // chunk carries its own sums: chunking, not the thread count, fixes the result).
  const size_t col_chunks = size_t((cols + kFilterColsPerChunk - 1) / kFilterColsPerChunk);
  parallel_for_each_index(col_chunks, [&](size_t q) {
    const int c0 = int(q) * kFilterColsPerChunk, c1 = std::min(cols, c0 + kFilterColsPerChunk);
    double sw[kFilterColsPerChunk] = {}, swe[kFilterColsPerChunk] = {};
    for (int r = 0; r < std::min(k, rows); ++r)
      for (int c = c0; c < c1; ++c) sw[c - c0] += s.row_w.ptr<double>(r)[c], swe[c - c0] += s.row_we.ptr<double>(r)[c];
    for (int r = 0; r < rows; ++r) {
      const double* add_w = r + k < rows ? s.row_w.ptr<double>(r + k) : nullptr;
      const double* add_we = r + k < rows ? s.row_we.ptr<double>(r + k) : nullptr;
      const double* sub_w = r - k - 1 >= 0 ? s.row_w.ptr<double>(r - k - 1) : nullptr;
      const double* sub_we = r - k - 1 >= 0 ? s.row_we.ptr<double>(r - k - 1) : nullptr;
      const float* e = elev.ptr<float>(r);
      float* o_row = out.ptr<float>(r);
      for (int c = c0; c < c1; ++c) {
        const int i = c - c0;
        if (add_w) sw[i] += add_w[c], swe[i] += add_we[c];
        if (sub_w) sw[i] -= sub_w[c], swe[i] -= sub_we[c];
        // Unknown cells stay unknown; sw > 0 whenever the cell itself has weight.
        o_row[c] = !std::isfinite(e[c]) ? NAN : sw[i] > 0 ? float(swe[i] / sw[i]) : e[c];
      }
    }
  });
}

}  // namespace noctua::grid
