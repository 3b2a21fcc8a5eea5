#pragma once
// Which of Google Benchmark's runs gives the figure the suite reports for a benchmark: the median of the
// repetitions, else the single run (--repetitions 0); the other aggregates (mean, stddev, cv) and runs that ended in
// an error never. Shared by the suite's Collector (suite.cpp) and unidyn_bench_pinocchio_urdf, which cannot share the
// suite itself (it links Debian's urdfdom, the other program the wheel's).

#include <benchmark/benchmark.h>

namespace unidyn::bench {

inline bool isMedian(const benchmark::BenchmarkReporter::Run& r) {
  return r.run_type == benchmark::BenchmarkReporter::Run::RT_Aggregate && r.aggregate_name == "median";
}

/// Whether run r replaces the figure held for its name; held_median: whether that figure is a median.
inline bool replacesHeld(const benchmark::BenchmarkReporter::Run& r, bool held_median) {
  if (r.error_occurred) return false;
  if (r.run_type == benchmark::BenchmarkReporter::Run::RT_Aggregate && !isMedian(r)) return false;
  return isMedian(r) || !held_median;
}

}  // namespace unidyn::bench
