// The per-frame sparse-vegetation steps (texture measure, discontinuity labels,
// projection into a 26 x 12 m map of 0.05 m cells) against the sad5 match they
// follow, on the same 512 x 384 frame (nir-trail's half rig), same threads. Each
// iteration times both back to back; the figures are medians. No target: the
// issue's 10 ms is for the whole terrain update, of which this is one part.
#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "bench_table.hpp"
#include "core/parallel.hpp"
#include "grid/vegetation_counts.hpp"
#include "grid/vegetation_pixels.hpp"
#include "stereo/local_matcher.hpp"

namespace {

const noctua::bench::TableColumns kColumns{"sad5_ms", "vegetation_ms", "sad5_over_vegetation"};

void BM_VegetationVsSad5(benchmark::State& state) {
  const int cols = state.range(0), rows = state.range(1), ndisp = state.range(2), threads = state.range(3);
  const auto p = noctua::bench::textured_pair(cols, rows, ndisp);
  const noctua::stereo::DisparityRange range{0, ndisp - 1};
  noctua::stereo::LocalMatcherOptions mo;
  noctua::stereo::MatchResult match;  // reused across frames
  noctua::run_with_threads(threads, [&] { noctua::stereo::local_match(p.left, p.right, range, mo, true, match, false); });
  // The half rig: f = 400 px, B = 0.5 m, 1.1 m up, pitched 15 degrees down.
  const noctua::stereo::StereoGeometry g{400, 400, (cols - 1) / 2.0, (rows - 1) / 2.0, 0.5, 0};
  const double s = std::sin(15 * CV_PI / 180), c = std::cos(15 * CV_PI / 180);
  noctua::Rigid world_from_cam;
  // camera x right, y down, z forward -> world x forward, y left, z up, pitched down.
  world_from_cam.R = cv::Matx33d(0, -s, c, -1, 0, 0, 0, -c, -s);
  world_from_cam.t = {0.2, 0.25, 1.1};
  noctua::grid::VegetationCounts counts;
  counts.reset(noctua::grid::CellWindow{0, -6, 0.05, 520, 240});
  const noctua::grid::VegetationPixelOptions vo;
  cv::Mat texture, labels;  // reused across frames
  noctua::bench::paired_medians(
      state, kColumns,
      [&] {
        noctua::run_with_threads(threads,
                                 [&] { noctua::stereo::local_match(p.left, p.right, range, mo, true, match, false); });
      },
      [&] {
        noctua::run_with_threads(threads, [&] {
          noctua::grid::label_vegetation_pixels(p.left, 255, match.disparity, g, vo, texture, labels);
          noctua::grid::accumulate_vegetation(labels, match.disparity, g, world_from_cam, counts);
        });
      });
}

BENCHMARK(BM_VegetationVsSad5)
    ->Args({512, 384, 128, 1})
    ->Args({512, 384, 128, 2})
    ->ArgNames({"cols", "rows", "ndisp", "threads"})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) { return noctua::bench::run_with_table(argc, argv, kColumns, {}); }
