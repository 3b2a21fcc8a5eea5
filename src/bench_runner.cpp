// `unidyn bench`: the benchmark runner. Times unidyn's ABA, RNEA and CRBA, or the Schur-complement set (and
// Pinocchio's on the identical model,
// when built with it) with Google Benchmark, and prints medians, ns per DoF, ratios, allocations per call and the
// workspace size. The suite itself is bench/suite.hpp, shared with the `unidyn_benchmarks` executable.

#include <iostream>
#include <sstream>

#include "cli.hpp"

#if defined(UNIDYN_HAVE_BENCH)
#include "suite.hpp"
#endif

namespace unidyn::cli {

namespace {

const char kUsage[] =
    "usage: unidyn bench [MODEL ...] [--base MODE] [--algorithms LIST | --schur] [--no-pinocchio]\n"
    "                    [--min-time SECONDS] [--repetitions N] [--states N] [--json]\n"
    "\n"
    "Times forward dynamics (ABA), inverse dynamics (RNEA) and the generalized inertia (CRBA) with Google\n"
    "Benchmark, and Pinocchio's on the identical model in the same run when this build has Pinocchio.\n"
    "With --schur: the Schur-complement solve of the reduced model instead (below), by default on the space\n"
    "robots with 1 to 8 arms (7 to 56 active DoFs).\n"
    "\n"
    "MODEL is a URDF file or a built-in model: space_robot_1arm, space_robot_2arms, ... space_robot_8arms\n"
    "(or space1 ... space8), and example-robot-data's panda, baxter, talos (reduced), ur5 (found through\n"
    "UNIDYN_ROBOTS_DIR or the Pinocchio prefix the build was configured with). Without MODEL: the standard set\n"
    "(Panda fixed; the space robots with 1, 2, 4, 8 arms, Baxter and Talos free-floating).\n"
    "\n"
    "options:\n"
    "  --base MODE          fixed, free-floating, free-flying, flexible or mobile, for every model (default:\n"
    "                       free-floating for the space robots and, in the standard set, Baxter and Talos;\n"
    "                       fixed otherwise)\n"
    "  --algorithms LIST    comma-separated, from aba, rnea, crba and the Schur-complement ones (default:\n"
    "                       aba,rnea,crba):\n"
    "                         schur           form the reduced inertia M = Ma - Map^T Mp^-1 Map by the recursive\n"
    "                                         path [Pinocchio: its CRBA plus the same 6 x 6 Schur complement]\n"
    "                         schur_explicit  form M by the paper's dense operator products (the reference)\n"
    "                         fd_reduced      forward dynamics by the reduced M and Cholesky [Pinocchio: CRBA,\n"
    "                                         nonlinear effects, the same reduction]\n"
    "                         fd_crba         forward dynamics by the full (6 + d) inertia and Cholesky\n"
    "                                         [Pinocchio: CRBA, nonlinear effects, its sparse Cholesky]\n"
    "                         gjac            the generalized Jacobians J = Jq - Jb JD of every end-effector\n"
    "                                         [Pinocchio: computeJointJacobians]\n"
    "  --schur              the Schur-complement set: schur, schur_explicit, fd_reduced, fd_crba, aba, gjac\n"
    "  --no-pinocchio       time unidyn only\n"
    "  --min-time SECONDS   minimum time per repetition (default 0.1)\n"
    "  --repetitions N      repetitions; the table reports their median (default 3)\n"
    "  --states N           random states cycled through (default 100)\n"
    "  --json               print one JSON object instead of the table\n"
    "\n"
    "Columns: median CPU time per call (ns), per degree of freedom, Pinocchio's (the faster of its LOCAL and WORLD\n"
    "conventions for ABA and CRBA), the ratio unidyn / Pinocchio, heap allocations per call, and the bytes held by\n"
    "unidyn's Data. The machine's load shows in the times; the ratios, measured side by side, are steadier.\n";

#if defined(UNIDYN_HAVE_BENCH)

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
                                        {"--no-pinocchio"},
                                        {"--min-time", true},
                                        {"--repetitions", true},
                                        {"--states", true},
                                        {"--json"}});
  for (const char* o : {"--base", "--algorithms", "--min-time", "--repetitions", "--states"}) requireAtMostOnce(p, o);
  bench::Options options;
  options.min_time = 0.1;
  options.repetitions = 3;
  const bool schur = p.has("--schur");
  if (schur && p.value("--algorithms")) throw UsageError("--schur and --algorithms: give one of them");
  if (schur) options.algorithms = bench::schurAlgorithms();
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
  if (p.positional.empty() && schur) {
    models = bench::schurModels();
    if (base)
      for (bench::BenchModel& m : models) m = bench::loadBenchModel(m.name, *base);
  } else if (p.positional.empty()) {
    std::vector<std::string> missing;
    models = bench::standardModels(&missing);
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
  bench::registerBenchmarks(models, options);
  bench::Collector collector;
  std::cerr << "unidyn bench: timing " << models.size() << " model(s)...\n";
  benchmark::RunSpecifiedBenchmarks(&collector);
  benchmark::ClearRegisteredBenchmarks();
  const std::vector<bench::Row> rows = collector.rows(models);
  if (rows.empty()) throw std::runtime_error("no benchmark produced a result");

  if (p.has("--json")) {
    std::cout << bench::formatJson(rows, bench::buildFlags());
  } else {
    std::cout << bench::formatTable(rows);
    std::cout << "times: median CPU ns per call over " << options.repetitions << " repetition(s) of at least "
              << options.min_time << " s; flags: " << bench::buildFlags() << "\n";
    std::cout << "Pinocchio: "
              << (with_pinocchio ? bench::pinocchioVersion() + " (header-only, same flags)"
                                 : std::string(bench::pinocchioAvailable() ? "not timed" : "not in this build"))
              << "\n";
  }
  return kExitOk;
}

#else

int runBench(const std::vector<std::string>&) {
  throw std::runtime_error("this build of unidyn has no benchmark runner (Google Benchmark was not found at "
                           "configure time; Debian: libbenchmark-dev)");
}

#endif

}  // namespace

const Subcommand bench_command{"bench",
                               "time ABA, RNEA, CRBA and the Schur-complement solve (beside Pinocchio when built with it)",
                               kUsage, &runBench};

}  // namespace unidyn::cli
