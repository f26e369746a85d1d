#pragma once
// The benchmarks' summary: after Google Benchmark's own output, one table of the
// figures we quote (OpenCV ms, Noctua ms, their ratio, peak memory) with the
// issue's target beside each ratio that has one, and a non-zero exit when a
// target is missed, so that scripts/bench.sh prints the whole story in one go.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <regex>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "bench_support.hpp"
#include "core/parallel.hpp"

namespace noctua::bench {

// A ratio counter that must reach `min` in the benchmarks whose name matches.
struct Target {
  std::string name_regex;
  double min = 0;
};

struct TableColumns {
  std::string theirs_ms, ours_ms, ratio;  // counter names, also the column headers
};

// Each iteration runs `theirs` then `ours` back to back, so a shared, noisy
// machine slows both alike; sets the median counters named by `cols` (the ratio
// is the median of the per-iteration ratios, > 1: ours is faster) and reports
// ours as the iteration time (register with UseManualTime). One untimed run of
// each first: the page faults of first touching buffers are not what a batch of
// frames pays per frame.
template <class Theirs, class Ours>
void paired_medians(benchmark::State& state, const TableColumns& cols, Theirs&& theirs, Ours&& ours) {
  theirs();
  ours();
  std::vector<double> t_theirs, t_ours, ratio;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    theirs();
    t_theirs.push_back(ms_since(t0));
    t0 = std::chrono::steady_clock::now();
    ours();
    t_ours.push_back(ms_since(t0));
    ratio.push_back(t_theirs.back() / t_ours.back());
    state.SetIterationTime(t_ours.back() / 1000.0);
  }
  state.counters[cols.theirs_ms] = median(t_theirs);
  state.counters[cols.ours_ms] = median(t_ours);
  state.counters[cols.ratio] = median(ratio);
  state.counters["rss_MB"] = rss_mb();
}

// paired_medians of an OpenCV stereo matcher (theirs, output reused across
// frames as in a batch) against `ours`, both with `threads` threads.
template <class Ours>
void paired_vs_opencv(benchmark::State& state, const TableColumns& cols, int threads, cv::StereoMatcher& theirs,
                      const Pair& p, Ours&& ours) {
  cv::Mat out;
  paired_medians(
      state, cols,
      [&] {
        cv::setNumThreads(threads);
        theirs.compute(p.left, p.right, out);
        cv::setNumThreads(-1);
      },
      [&] { run_with_threads(threads, ours); });
}

class TableReporter : public benchmark::ConsoleReporter {
 public:
  TableReporter(TableColumns cols, std::vector<Target> targets)
      : cols_(std::move(cols)), targets_(std::move(targets)) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs)
      if (!r.error_occurred && r.run_type == Run::RT_Iteration) rows_.push_back(r);
  }

  // Prints the table; returns the number of missed targets.
  int print_table() const {
    int missed = 0;
    std::printf("%-64s %14s %14s %16s %7s %8s %4s\n", "case", cols_.theirs_ms.c_str(), cols_.ours_ms.c_str(),
                cols_.ratio.c_str(), "target", "peak_MB", "met");
    for (const Run& r : rows_) {
      std::string name = r.benchmark_name();
      for (const char* suffix : {"/manual_time", "/real_time"})
        if (const auto at = name.find(suffix); at != std::string::npos) name.erase(at);
      const double ratio = get(r, cols_.ratio);
      const Target* t = nullptr;
      for (const Target& tg : targets_)
        if (std::regex_search(name, std::regex(tg.name_regex))) t = &tg;
      const bool met = !t || ratio >= t->min;
      missed += met ? 0 : 1;
      std::printf("%-64s %14.2f %14.2f %16.2f %7s %8.1f %4s\n", name.c_str(), get(r, cols_.theirs_ms),
                  get(r, cols_.ours_ms), ratio, t ? std::to_string(t->min).substr(0, 4).c_str() : "-",
                  get(r, "peak_MB"), t ? (met ? "yes" : "NO") : "");
    }
    return missed;
  }

 private:
  static double get(const Run& r, const std::string& key) {
    const auto it = r.counters.find(key);
    return it == r.counters.end() ? 0.0 : double(it->second);
  }
  TableColumns cols_;
  std::vector<Target> targets_;
  std::vector<Run> rows_;
};

// main() of a benchmark binary that ends with the table; exit 1 when a target
// is missed (NOCTUA_BENCH_NO_FAIL=1 keeps 0, for exploratory runs).
inline int run_with_table(int argc, char** argv, TableColumns cols, std::vector<Target> targets) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  TableReporter reporter(std::move(cols), std::move(targets));
  // Google Benchmark's per-run lines go to stderr, the table alone to stdout.
  reporter.SetOutputStream(&std::cerr);
  reporter.SetErrorStream(&std::cerr);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  const int missed = reporter.print_table();
  if (missed) std::printf("%d target(s) missed\n", missed);
  const char* no_fail = std::getenv("NOCTUA_BENCH_NO_FAIL");
  return missed && !(no_fail && std::string(no_fail) == "1") ? 1 : 0;
}

}  // namespace noctua::bench
