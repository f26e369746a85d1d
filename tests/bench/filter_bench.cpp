// The default filter chain against the sad5 matching it follows, on the same
// 640 x 512 frame (LWIR L0), same threads: the chain must cost under 20% of the
// match (sad5_over_chain >= 5). Each iteration times both back to back; the
// figures are medians.
#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "bench_table.hpp"
#include "core/parallel.hpp"
#include "filter/filter.hpp"
#include "stereo/local_matcher.hpp"

namespace {

const noctua::bench::TableColumns kColumns{"sad5_ms", "chain_ms", "sad5_over_chain"};

void BM_DefaultChainVsSad5(benchmark::State& state) {
  const int cols = state.range(0), rows = state.range(1), ndisp = state.range(2), threads = state.range(3);
  const auto p = noctua::bench::textured_pair(cols, rows, ndisp);
  const noctua::stereo::DisparityRange range{0, ndisp - 1};
  noctua::stereo::LocalMatcherOptions mo;
  noctua::OptionSet o;
  for (const auto& f : noctua::filter::filter_registry()) f.declare(o);
  const auto names = noctua::filter::parse_chain("fattening,blob", "chain");  // noctua-filter's default
  std::vector<std::unique_ptr<noctua::filter::Filter>> owned;
  std::vector<const noctua::filter::Filter*> chain;
  for (const auto& n : names) owned.push_back(noctua::filter::find_filter(n)->create(o)), chain.push_back(owned.back().get());
  noctua::filter::FilterInputs in;
  in.image = p.left;
  noctua::filter::ChainResult result;
  noctua::stereo::MatchResult match;  // reused across frames
  cv::Mat d;
  // The chain runs on the match it follows: "theirs" here is the sad5 match.
  noctua::bench::paired_medians(
      state, kColumns,
      [&] {
        noctua::run_with_threads(threads,
                                 [&] {
          noctua::stereo::local_match(p.left, p.right, range, mo, true, match, false);
          d = match.disparity.clone();  // the chain edits its input; the match stays for the next frame
        });
      },
      [&] { noctua::run_with_threads(threads, [&] { noctua::filter::run_chain(d, chain, names, in, result); }); });
}

BENCHMARK(BM_DefaultChainVsSad5)
    ->Args({640, 512, 64, 1})
    ->Args({640, 512, 64, 2})
    ->ArgNames({"cols", "rows", "ndisp", "threads"})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return noctua::bench::run_with_table(argc, argv, kColumns,
                                       {{"cols:640/rows:512/ndisp:64/", 5.0}});
}
