// `unidyn bench --sim`: the cost of a simulation, timed with Google Benchmark inside `unidyn` itself, so that what
// is measured is the build `unidyn sim` runs (portable flags), not the -march=native benchmark runner: the whole
// run of a scenario (→ the real-time factor and the cost per right-hand-side evaluation), and one evaluation split
// into its parts (the dynamics alone, the controller alone), the rest being the integrator's.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>

#include "cli.hpp"
#include "json_out.hpp"
#include "scenario.hpp"
#include "sim_builtin.hpp"
#include "sim_case.hpp"

namespace unidyn::cli {

namespace {

using Eigen::VectorXd;

/// Medians of CPU time per benchmark (ns), by name.
class Medians : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.error_occurred) {
        errors_[r.run_name.function_name] = r.error_message;
        continue;
      }
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      if (r.run_type == Run::RT_Aggregate && !median) continue;
      Sample& s = ns_[r.run_name.function_name];
      if (s.median && !median) continue;
      s.median = median;
      s.ns = r.GetAdjustedCPUTime();
    }
  }
  double ns(const std::string& name) const {
    const auto it = ns_.find(name);
    return it == ns_.end() ? -1.0 : it->second.ns;
  }
  const std::map<std::string, std::string>& errors() const { return errors_; }

 private:
  struct Sample {
    double ns = -1;
    bool median = false;
  };
  std::map<std::string, Sample> ns_;
  std::map<std::string, std::string> errors_;
};

struct Timed {
  double rtol = 0, atol = 0;
  long rhs_evals = 0, steps = 0;
  double run_ns = -1, rhs_ns = -1, dynamics_ns = -1, controller_ns = -1;
  std::string error;
};

int runSimBench(const std::vector<std::string>& args) {
  const ParsedArgs p = parseArgs(args, {{"--sim"}, {"--scenario", true}, {"--rtol", true}, {"--min-time", true},
                                        {"--repetitions", true}, {"--json"}, {"--atol", true}});
  for (const char* o : {"--scenario", "--rtol", "--atol", "--min-time", "--repetitions"}) requireAtMostOnce(p, o);
  if (p.positional.size() > 1) throw UsageError("--sim: one scenario at most (got '" + p.positional[1] + "')");
  if (!p.positional.empty() && p.value("--scenario")) throw UsageError("--sim: give a scenario file or --scenario, not both");
  Scenario s;
  std::string label;
  if (!p.positional.empty()) {
    if (!isScenarioPath(p.positional[0])) throw UsageError("--sim times a scenario (a .json file), not '" + p.positional[0] + "'");
    s = readScenario(p.positional[0]);
    label = p.positional[0];
  } else {
    const BuiltinScenario& b = findBuiltinScenario(p.value("--scenario").value_or("default"));
    s = readScenarioText(b.json, std::string("built-in scenario '") + b.name + "'", ".");
    label = b.name;
  }
  const auto list = [&](const char* option) {
    std::vector<std::optional<double>> out{std::nullopt};
    const auto r = p.value(option);
    if (!r) return out;
    out.clear();
    std::stringstream ss(*r);
    std::string item;
    while (std::getline(ss, item, ',')) {
      const double x = parseNumber(item, std::string(option) + " value");
      if (!(x > 0)) throw UsageError(std::string("bad ") + option + " value '" + item + "' (expected numbers > 0, comma-separated)");
      out.push_back(x);
    }
    if (out.empty()) throw UsageError(std::string(option) + ": no value");
    return out;
  };
  const std::vector<std::optional<double>> rtols = list("--rtol");
  std::vector<std::optional<double>> atols = list("--atol");
  if (atols.size() == 1) atols.resize(rtols.size(), atols.front());
  if (atols.size() != rtols.size())
    throw UsageError("--atol: " + std::to_string(atols.size()) + " values for " + std::to_string(rtols.size()) +
                     " --rtol values (give one, or one per rtol)");
  double min_time = 0.5;
  int repetitions = 5;
  if (const auto t = p.value("--min-time")) {
    min_time = parseNumber(*t, "--min-time value");
    if (!(min_time > 0 && min_time <= 60)) throw UsageError("bad --min-time value '" + *t + "' (expected seconds, above 0 and at most 60)");
  }
  if (const auto r = p.value("--repetitions")) {
    const double n = parseNumber(*r, "--repetitions value");
    if (!(n >= 1 && n <= 1000 && n == static_cast<int>(n))) throw UsageError("bad --repetitions value '" + *r + "' (expected 1 to 1000)");
    repetitions = static_cast<int>(n);
  }

  // one case per tolerance; a reference run of each gives its work and the states the parts are timed at
  std::vector<std::unique_ptr<SimulationCase>> cases;
  std::vector<Timed> timed;
  std::vector<std::vector<std::pair<double, VectorXd>>> states;
  for (size_t c = 0; c < rtols.size(); ++c) {
    SimSettings settings;
    settings.rtol = rtols[c];
    settings.atol = atols[c];
    cases.push_back(std::make_unique<SimulationCase>(s, settings, [](const std::string&) {}));
    SimulationCase& sc = *cases.back();
    const SimRun ref = sc.run({}, false);
    Timed t;
    t.rtol = sc.options().rtol;
    t.atol = sc.options().atol;
    t.rhs_evals = ref.stats.rhs_evals + ref.stats.rhs_evals_jacobian;
    t.steps = ref.stats.steps;
    if (ref.failure) t.error = ref.failure->what();
    timed.push_back(t);
    // the parts at the run's own states (the first phase's: a capture's are on its own model, so only x0 there)
    std::vector<std::pair<double, VectorXd>> at{{0.0, sc.initialState()}};
    if (!sc.capturing())
      for (size_t k = 1; k < ref.t.size(); k += std::max<size_t>(1, ref.t.size() / 50)) at.emplace_back(ref.t[k], ref.x[k]);
    states.push_back(std::move(at));
  }

  int argc = 1;
  char name[] = "unidyn bench";
  char* argv[] = {name, nullptr};
  benchmark::Initialize(&argc, argv);
  const auto configure = [&](benchmark::internal::Benchmark* b) {
    b->Unit(benchmark::kMicrosecond)->MinTime(min_time)->Repetitions(repetitions)->ReportAggregatesOnly(true);
  };
  for (size_t c = 0; c < cases.size(); ++c) {
    SimulationCase* sc = cases[c].get();
    const auto* at = &states[c];
    const std::string tag = "/" + std::to_string(c);
    configure(benchmark::RegisterBenchmark(("SIM_RUN" + tag).c_str(), [sc](benchmark::State& st) {
      for (auto _ : st) {
        const SimRun r = sc->run({}, false);
        if (r.failure) {
          st.SkipWithError(r.failure->what());
          break;
        }
      }
    }));
    const auto parts = [&](const char* what, int kind) {
      configure(benchmark::RegisterBenchmark((std::string(what) + tag).c_str(), [sc, at, kind](benchmark::State& st) {
        VectorXd out = VectorXd::Zero(at->front().second.size());
        VectorXd tau;
        size_t k = 0;
        for (auto _ : st) {
          const auto& [t, x] = (*at)[k];
          if (kind == 0) sc->evaluate(t, x, out);
          else if (kind == 1) sc->evaluateUncontrolled(t, x, out);
          else sc->command(t, x, tau);
          benchmark::DoNotOptimize(out.data());
          benchmark::ClobberMemory();
          if (++k == at->size()) k = 0;
        }
      }));
    };
    parts("SIM_RHS", 0);
    parts("SIM_DYNAMICS", 1);
    parts("SIM_CONTROLLER", 2);
  }
  std::cerr << "unidyn bench: timing the scenario " << label << " (" << cases.size() << " tolerance(s), "
            << repetitions << " repetitions of at least " << min_time << " s each)...\n";
  Medians medians;
  benchmark::RunSpecifiedBenchmarks(&medians);
  benchmark::ClearRegisteredBenchmarks();
  for (size_t c = 0; c < cases.size(); ++c) {
    const std::string tag = "/" + std::to_string(c);
    Timed& t = timed[c];
    t.run_ns = 1e3 * medians.ns("SIM_RUN" + tag);  // the unit is µs
    t.rhs_ns = 1e3 * medians.ns("SIM_RHS" + tag);
    t.dynamics_ns = 1e3 * medians.ns("SIM_DYNAMICS" + tag);
    t.controller_ns = 1e3 * medians.ns("SIM_CONTROLLER" + tag);
    const auto e = medians.errors().find("SIM_RUN" + tag);
    if (e != medians.errors().end() && t.error.empty()) t.error = e->second;
  }

  const SimulationCase& first = *cases.front();
  const double duration = first.duration();
  if (p.has("--json")) {
    Json j;
    j["scenario"] = label;
    j["method"] = first.method();
    j["duration"] = duration;
    j["time"] = "median CPU time";
    Json runs = Json::array();
    for (const Timed& t : timed) {
      const double per = t.rhs_evals > 0 ? t.run_ns / static_cast<double>(t.rhs_evals) : -1;
      runs.push_back(Json{{"rtol", t.rtol},
                          {"atol", t.atol},
                          {"steps", t.steps},
                          {"rhs_evals", t.rhs_evals},
                          {"run_s", t.run_ns * 1e-9},
                          {"realtime_factor", t.run_ns > 0 ? duration / (t.run_ns * 1e-9) : -1.0},
                          {"run_us_per_rhs", per * 1e-3},
                          {"rhs_us", t.rhs_ns * 1e-3},
                          {"dynamics_us", t.dynamics_ns * 1e-3},
                          {"controller_us", t.controller_ns * 1e-3},
                          {"integrator_us_per_rhs", (per - t.rhs_ns) * 1e-3},
                          {"error", t.error.empty() ? Json(nullptr) : Json(t.error)}});
    }
    j["runs"] = runs;
    writeJson(std::cout, j, 2);
    std::cout << "\n";
  } else {
    std::cout << "unidyn bench --sim: " << label << ", " << formatNumber(duration) << " s simulated, " << first.method()
              << " (medians of CPU time over " << repetitions << " repetitions; this build's flags, as `unidyn sim`)\n";
    Table table({"rtol", "atol", "steps", "RHS evals", "run ms", "real-time", "us/RHS", "RHS us", "dynamics us", "controller us",
                 "integrator us/RHS"});
    for (const Timed& t : timed) {
      const double per = t.rhs_evals > 0 ? t.run_ns / static_cast<double>(t.rhs_evals) : -1;
      table.addRow({formatNumber(t.rtol), formatNumber(t.atol), std::to_string(t.steps), std::to_string(t.rhs_evals),
                    formatNumber(t.run_ns * 1e-6, 4),
                    t.run_ns > 0 ? formatNumber(duration / (t.run_ns * 1e-9), 4) + "x" : "-", formatNumber(per * 1e-3, 3),
                    formatNumber(t.rhs_ns * 1e-3, 3), formatNumber(t.dynamics_ns * 1e-3, 3),
                    formatNumber(t.controller_ns * 1e-3, 3), formatNumber((per - t.rhs_ns) * 1e-3, 3)});
    }
    table.print(std::cout, "  ");
    std::cout << "  RHS: one right-hand-side evaluation as the run makes it (dynamics and controller); dynamics: the same\n"
                 "  without the controller; controller: its command alone; integrator: the run's cost per evaluation\n"
                 "  less an evaluation's (CVODE, outputs and the rest)\n";
    for (const Timed& t : timed)
      if (!t.error.empty()) std::cout << "  rtol " << formatNumber(t.rtol) << ": failed: " << t.error << "\n";
  }
  for (const Timed& t : timed)
    if (!t.error.empty()) return kExitFailure;
  return kExitOk;
}

}  // namespace

int runSimBenchmark(const std::vector<std::string>& args) { return runSimBench(args); }

}  // namespace unidyn::cli
