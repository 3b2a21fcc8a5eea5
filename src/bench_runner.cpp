// `unidyn-bench`: the benchmark runner behind `unidyn bench`. Times unidyn's ABA, RNEA and CRBA, or the
// Schur-complement set (and Pinocchio's on the identical model, when built with it) with Google Benchmark, and
// prints medians, ns per DoF, ratios, allocations per call and the workspace size. The suite itself is
// bench/suite.hpp, shared with the `unidyn_benchmarks` executable.
//
// A program of its own, compiled with the suite's flags (-O3 -march=native: a benchmark measures the CPU it runs
// on), so that the `unidyn` tool is not: `unidyn bench ARGS` runs `unidyn-bench ARGS` (src/bench.cpp) and returns
// its exit status. Its command line, messages and exit statuses are those of `unidyn bench`.

#include <iostream>
#include <sstream>
#include <utility>

#include "bench_usage.hpp"
#include "cli.hpp"
#include "suite.hpp"

namespace unidyn::cli {

namespace {

int positiveInt(const std::string& text, const std::string& what) {
  const double x = parseNumber(text, what);
  if (!(x >= 1 && x <= 1e6) || x != static_cast<double>(static_cast<int>(x)))
    throw UsageError("bad " + what + " '" + text + "' (expected a whole number from 1 to 1000000)");
  return static_cast<int>(x);
}

int runBench(const std::vector<std::string>& args) {
  const ParsedArgs p = parseArgs(args, {{"--base", true},
                                        {"--algorithms", true},
                                        {"--schur"},
                                        {"--batch"},
                                        {"--no-pinocchio"},
                                        {"--min-time", true},
                                        {"--repetitions", true},
                                        {"--states", true},
                                        {"--json"}});
  for (const char* o : {"--base", "--algorithms", "--min-time", "--repetitions", "--states"}) requireAtMostOnce(p, o);
  bench::Options options;
  options.min_time = 0.1;
  options.repetitions = 3;
  const bool schur = p.has("--schur"), batch = p.has("--batch");
  if (schur && p.value("--algorithms")) throw UsageError("--schur and --algorithms: give one of them");
  if (batch && p.value("--algorithms")) throw UsageError("--batch and --algorithms: give one of them");
  if (batch && schur) throw UsageError("--batch and --schur: give one of them");
  if (schur) options.algorithms = bench::schurAlgorithms();
  if (batch) options.algorithms = bench::batchAlgorithms();
  if (const auto a = p.value("--algorithms")) {
    options.algorithms.clear();
    std::stringstream ss(*a);
    std::string name;
    while (std::getline(ss, name, ',')) {
      if (name.empty()) throw UsageError("--algorithms: empty name in '" + *a + "' (expected " + bench::algorithmNames() + ")");
      bench::Algorithm alg;
      try {
        alg = bench::parseAlgorithm(name);
      } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--algorithms: ") + e.what());
      }
      if (std::find(options.algorithms.begin(), options.algorithms.end(), alg) == options.algorithms.end())
        options.algorithms.push_back(alg);
    }
    if (options.algorithms.empty()) throw UsageError("--algorithms: empty name in '" + *a + "' (expected " + bench::algorithmNames() + ")");
  }
  if (const auto t = p.value("--min-time")) {
    options.min_time = parseNumber(*t, "--min-time value");
    if (!(options.min_time > 0 && options.min_time <= 60))
      throw UsageError("bad --min-time value '" + *t + "' (expected seconds, above 0 and at most 60)");
  }
  if (const auto r = p.value("--repetitions")) options.repetitions = positiveInt(*r, "--repetitions value");
  if (const auto s = p.value("--states")) options.states = positiveInt(*s, "--states value");
  options.pinocchio = !p.has("--no-pinocchio");
  const std::optional<BaseMode> base =
      p.value("--base") ? std::optional<BaseMode>(parseBaseMode(*p.value("--base"))) : std::nullopt;

  std::vector<bench::BenchModel> models;
  if (p.positional.empty()) {
    std::vector<std::string> missing;
    models = schur ? bench::schurModels(&missing) : bench::standardModels(&missing);
    for (const std::string& m : missing) std::cerr << "unidyn bench: left out: " << m << "\n";
    if (base)
      for (bench::BenchModel& m : models) m = bench::loadBenchModel(m.source == "built-in" ? m.name : m.source, *base);
  } else {
    for (const std::string& what : p.positional) {
      const bool space = what.rfind("space", 0) == 0 && what.find('/') == std::string::npos &&
                         what.find(".urdf") == std::string::npos;
      models.push_back(bench::loadBenchModel(what, base ? *base : space ? BaseMode::FreeFloating : BaseMode::Fixed));
    }
  }
  if (models.empty()) throw std::runtime_error("no model to time");
  const bool with_pinocchio = options.pinocchio && bench::pinocchioAvailable();
  if (options.pinocchio && !bench::pinocchioAvailable())
    std::cerr << "unidyn bench: this build has no Pinocchio (configure with UNIDYN_PINOCCHIO_PREFIX): unidyn only\n";
  options.pinocchio = with_pinocchio;

  int argc = 1;
  char name[] = "unidyn bench";
  char* argv[] = {name, nullptr};
  benchmark::Initialize(&argc, argv);
  std::cerr << "unidyn bench: timing " << models.size() << " model(s)...\n";
  std::vector<std::string> notes;
  const std::vector<bench::Row> rows = bench::timeModelByModel(models, options, nullptr, notes);
  if (rows.empty()) throw std::runtime_error("no benchmark produced a result");
  for (const std::string& note : notes) std::cerr << "unidyn bench: " << note << "\n";

  if (p.has("--json")) {
    std::cout << bench::formatJson(rows, bench::buildFlags());
  } else {
    std::cout << bench::formatTable(rows);
    std::cout << "times: median CPU ns per call over " << options.repetitions << " repetition(s) of at least "
              << options.min_time << " s"
              << (bench::alternatesRounds(options)
                      ? ", alternated with Pinocchio's (ratios: the median of each repetition's ratio)"
                      : "")
              << "; flags: " << bench::buildFlags() << "; CPU: " << bench::cpuName() << "\n";
    std::cout << "Pinocchio: "
              << (with_pinocchio ? bench::pinocchioVersion() + " (header-only, same flags; 'URDF': loaded by its own "
                                                   "parser in " + bench::pinocchioUrdfProgram() + ", 'mirror': built "
                                                   "from unidyn's model in this process)"
                                 : std::string(bench::pinocchioAvailable() ? "not timed" : "not in this build"))
              << "\n";
  }
  return kExitOk;
}

}  // namespace

}  // namespace unidyn::cli

int main(int argc, char** argv) {
  using namespace unidyn::cli;
  const std::vector<std::string> args(argv + (argc > 0 ? 1 : 0), argv + (argc > 0 ? argc : 0));
  const std::string flags = "compiled with: " + unidyn::bench::buildFlags() + "\n";
  const auto options_end = std::find(args.begin(), args.end(), "--");
  if (std::find(args.begin(), options_end, "--version") != options_end) {
    std::cout << "unidyn-bench " << UNIDYN_VERSION << " (the benchmark runner of `unidyn bench`), " << flags;
    return kExitOk;
  }
  // the help names the flags too (wantsHelp answers it before runBench)
  static const std::string usage = std::string(kBenchUsage) + "\nThis runner was " + flags;
  const Subcommand bench{"bench", "", usage.c_str(), &runBench};
  return runSubcommand(bench, args);
}
