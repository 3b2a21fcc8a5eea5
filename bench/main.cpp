// `unidyn_benchmarks`: the model set (standardModels: Panda, UR5, Kinova fixed; space robots with 1, 2, 4, 8
// arms, Baxter, Talos reduced and full free-floating), ABA, RNEA and CRBA of unidyn and of Pinocchio twice: on the
// identical model side by side (the mirror), and loaded by its own URDF parser in a second process
// (addPinocchioUrdf), model by model (timeModelByModel); then a table of medians and ratios.
// `unidyn_benchmarks --schur`: the Schur-complement set instead (suite.hpp: forming M two ways, forward dynamics
// three ways, the generalized Jacobians) on the space robots with 1 to 8 arms, Baxter and the Taloses; Pinocchio's
// side forms M as its user writes it (pinocchio_schur.hpp), on the mirror and loaded by its URDF parser.
// `unidyn_benchmarks --closed`: the closed-chain set (suite.hpp: closedChainForwardDynamics, H alone and the open
// chain's ABA; Pinocchio's constraintDynamics and lcaba) on the space robots with 2, 4 and 8 arms, every arm
// grasping one object.
//
// Google Benchmark's own flags work (--benchmark_filter, --benchmark_repetitions, --benchmark_min_time,
// --benchmark_out=FILE --benchmark_out_format=json). Ratios use medians when repetitions were asked for
// (e.g. --benchmark_repetitions=5). UNIDYN_BENCH_JSON=FILE also writes the table as JSON.

#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>

#include "suite.hpp"

int main(int argc, char** argv) {
  // our one flag, taken out before Google Benchmark sees the rest
  bool schur = false, closed = false, benchmark_out = false;
  int kept = 1;
  for (int k = 1; k < argc; ++k) {
    if (std::strcmp(argv[k], "--schur") == 0) schur = true;
    else if (std::strcmp(argv[k], "--closed") == 0) closed = true;
    else argv[kept++] = argv[k];
    if (std::strncmp(argv[k], "--benchmark_out=", 16) == 0 || std::strcmp(argv[k], "--benchmark_out") == 0)
      benchmark_out = true;
  }
  argc = kept;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  using namespace unidyn::bench;
  if (closed) {
    const std::vector<BenchModel> models = closedChainModels();
    registerClosedChainBenchmarks(models, Options{});
    benchmark::ConsoleReporter console;
    Collector collector(&console);
    benchmark::RunSpecifiedBenchmarks(&collector);
    std::cout << "\n" << formatClosedChainTable(collector.closedChainRows(models));
    std::cout << "flags: " << buildFlags() << "\n";
    std::cout << "Pinocchio: " << (pinocchioAvailable() ? pinocchioVersion() : std::string("not built in")) << "\n";
    benchmark::Shutdown();
    return 0;
  }
  std::vector<std::string> missing;
  const std::vector<BenchModel> models = schur ? schurModels(&missing) : standardModels(&missing);
  for (const std::string& m : missing) std::cerr << "unidyn_benchmarks: left out: " << m << "\n";
  Options options;
  if (schur) options.algorithms = schurAlgorithms();
  benchmark::ConsoleReporter console;
  std::vector<Row> rows;
  std::vector<std::string> notes;
  if (benchmark_out) {
    // Google Benchmark reopens --benchmark_out's file on every run: one run of every model keeps it whole, and
    // Pinocchio's URDF-loaded side then follows all of ours
    std::cerr << "unidyn_benchmarks: --benchmark_out: one run of every model, Pinocchio by its URDF parser after it\n";
    registerBenchmarks(models, options);
    Collector collector(&console);
    benchmark::RunSpecifiedBenchmarks(&collector);
    rows = collector.rows(models);
    notes = addPinocchioUrdf(rows, models, options);
  } else {
    rows = timeModelByModel(models, options, &console, notes);
  }
  for (const std::string& note : notes) std::cerr << "unidyn_benchmarks: " << note << "\n";

  std::cout << "\n" << formatTable(rows);
  std::cout << "flags: " << buildFlags() << "; CPU: " << cpuName() << "\n";
  std::cout << "Pinocchio: " << (pinocchioAvailable() ? pinocchioVersion() : std::string("not built in")) << "\n";
  // linear scaling: ABA's ns per DoF over the space robots
  double lo = INFINITY, hi = 0, sum = 0;
  int n = 0;
  for (const Row& r : rows) {
    if (r.algorithm != "ABA" || r.model.rfind("space_robot_", 0) != 0) continue;
    const double per = r.unidyn_ns / static_cast<double>(r.nv);
    lo = std::min(lo, per), hi = std::max(hi, per), sum += per, ++n;
  }
  if (n > 1) {
    const double mean = sum / n;
    std::cout << "ABA ns/DoF over the space robots: " << lo << " to " << hi << " (" << 100 * (lo / mean - 1) << "% to +"
              << 100 * (hi / mean - 1) << "% of the mean)\n";
  }
  if (const char* path = std::getenv("UNIDYN_BENCH_JSON")) std::ofstream(path) << formatJson(rows, buildFlags());
  benchmark::Shutdown();
  return 0;
}
