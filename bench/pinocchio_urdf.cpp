// unidyn_bench_pinocchio_urdf: Pinocchio's ABA, RNEA and CRBA on a robot that Pinocchio's own URDF parser loaded,
// what a Pinocchio user times, for `unidyn bench` and `unidyn_benchmarks` (pinocchio_urdf_client.cpp); on a
// free-floating robot also the reduction onto the joints as a user writes it (SCHUR, FD_REDUCED: pinocchio_schur.hpp)
// and forward dynamics through CRBA and Pinocchio's sparse Cholesky (FD_CRBA).
//
//   unidyn_bench_pinocchio_urdf [--states N] [--seed S] [--min-time T] [--repetitions R] [--algorithms LIST]
//                               NAME PATH fixed|free-floating [NAME PATH BASE ...]
//   LIST: comma-separated, of aba, rnea, crba, schur, fd_reduced, fd_crba (default aba,rnea,crba)
//
// prints one JSON object on stdout:
//   {"pinocchio": version, "flags": the compiler flags,
//    "models": [{"name", "urdf", "base", "nq", "nv", "joints": [names, universe left out],
//                "trace_M_neutral": tr crba(neutral), "gravity_norm_neutral": |nle(neutral, 0)|,
//                "ns": {"ABA/LOCAL", "ABA/WORLD", "RNEA", "CRBA/LOCAL", "CRBA/WORLD", "SCHUR/LOCAL", ...:
//                       median CPU ns per call}}
//                or {"name", "error": why}]}
// The two invariants (a trace and a norm: neither depends on the order or the sign of the coordinates, nor on
// whether linear or angular comes first) let the caller check that both libraries loaded the same robot.
// Exit status: 0, 1 when a model failed (its entry says why), 2 for bad usage.
//
// A separate process because the parser (libpinocchio_parsers.so) links the pin wheel's urdfdom and unidyn::urdf
// links Debian's: two urdfdom versions in one process would interpose each other's symbols. Pinocchio's algorithms
// are compiled here, header-only, with the suite's flags (-O3 -march=native): PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
// (which pinocchio_parsers carries) is undefined, so rnea is not taken from the wheel's generic-x86-64 library. The
// Model the parser returns was allocated by that library (16-byte Eigen alignment), so this file is compiled with
// EIGEN_MAX_ALIGN_BYTES=16 and EIGEN_MALLOC_ALREADY_ALIGNED=1 (bench/CMakeLists.txt): both sides agree on the layout.

#undef PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/cholesky.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "median.hpp"
#include "pinocchio_schur.hpp"

namespace {

struct Case {
  std::string name, urdf, base;
  pinocchio::Model model;
  std::vector<Eigen::VectorXd> q, v, a, tau;
};

struct Settings {
  int states = 100;
  unsigned seed = 20261213u;
  double min_time = 0;
  int repetitions = 0;
  std::set<std::string> algorithms{"aba", "rnea", "crba"};
  bool has(const char* a) const { return algorithms.count(a) > 0; }
};
const std::set<std::string> kAlgorithms{"aba", "rnea", "crba", "schur", "fd_reduced", "fd_crba"};

// Random states as the suite draws them: q = the neutral configuration moved by a random tangent vector (uniform in
// [-1, 1] per DoF; within the joint limits where they are finite), v and a uniform in [-1, 1], τ = rnea(q, v, a).
void drawStates(Case& c, const Settings& s) {
  std::mt19937 rng(s.seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const pinocchio::Model& m = c.model;
  pinocchio::Data data(m);
  const Eigen::VectorXd q0 = pinocchio::neutral(m);
  for (int k = 0; k < s.states; ++k) {
    const Eigen::VectorXd dq = Eigen::VectorXd::NullaryExpr(m.nv, [&] { return U(rng); });
    Eigen::VectorXd q = pinocchio::integrate(m, q0, dq);
    for (int j = 1; j < m.njoints; ++j) {  // 1-DoF joints with finite limits: clamp into them
      const auto& jm = m.joints[static_cast<size_t>(j)];
      if (jm.nq() != 1) continue;
      const int i = jm.idx_q();
      const double lo = m.lowerPositionLimit[i], hi = m.upperPositionLimit[i];
      if (std::isfinite(lo) && std::isfinite(hi) && lo < hi) q[i] = lo + (hi - lo) * 0.5 * (U(rng) + 1.0);
    }
    c.q.push_back(q);
    c.v.push_back(Eigen::VectorXd::NullaryExpr(m.nv, [&] { return U(rng); }));
    c.a.push_back(Eigen::VectorXd::NullaryExpr(m.nv, [&] { return U(rng); }));
    c.tau.push_back(pinocchio::rnea(m, data, c.q.back(), c.v.back(), c.a.back()));
  }
}

// Medians (or the single run's time) of CPU time per call, ns, by benchmark name.
class Collect : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      const auto held = ns_.find(r.run_name.function_name);
      if (!unidyn::bench::replacesHeld(r, held != ns_.end() && held->second.second)) continue;
      ns_[r.run_name.function_name] = {r.GetAdjustedCPUTime(), unidyn::bench::isMedian(r)};
    }
  }
  // every figure of case `name`, by what was timed ("ABA/LOCAL", "RNEA", ...)
  nlohmann::json figures(const std::string& name) const {
    nlohmann::json out = nlohmann::json::object();
    const std::string prefix = name + "/";
    for (const auto& [benchmark, figure] : ns_)
      if (benchmark.rfind(prefix, 0) == 0 && figure.first > 0) out[benchmark.substr(prefix.size())] = figure.first;
    return out;
  }

 private:
  std::map<std::string, std::pair<double, bool>> ns_;
};

template <typename Call>
void loop(benchmark::State& st, size_t n, Call&& call) {
  size_t k = 0;
  for (auto _ : st) {
    call(k);
    benchmark::ClobberMemory();
    if (++k == n) k = 0;
  }
}

void registerCase(const std::shared_ptr<Case>& c, const Settings& s) {
  using pinocchio::Convention;
  const auto add = [&](const std::string& what, auto body) {
    benchmark::internal::Benchmark* b = benchmark::RegisterBenchmark((c->name + "/" + what).c_str(), body);
    b->Unit(benchmark::kNanosecond);
    if (s.min_time > 0) b->MinTime(s.min_time);
    if (s.repetitions > 0) b->Repetitions(s.repetitions)->ReportAggregatesOnly(true);
  };
  const bool free_base = c->model.njoints > 1 && c->model.joints[1].nv() == 6 && c->model.nv > 6;
  for (Convention conv : {Convention::LOCAL, Convention::WORLD}) {
    const std::string suffix = conv == Convention::LOCAL ? "/LOCAL" : "/WORLD";
    if (s.has("aba"))
      add("ABA" + suffix, [c, conv](benchmark::State& st) {
        pinocchio::Data data(c->model);
        loop(st, c->q.size(), [&](size_t k) {
          benchmark::DoNotOptimize(pinocchio::aba(c->model, data, c->q[k], c->v[k], c->tau[k], conv).data());
        });
      });
    if (s.has("crba"))
      add("CRBA" + suffix, [c, conv](benchmark::State& st) {
        pinocchio::Data data(c->model);
        loop(st, c->q.size(), [&](size_t k) { benchmark::DoNotOptimize(pinocchio::crba(c->model, data, c->q[k], conv).data()); });
      });
    if (!free_base) continue;
    for (const bool forward : {false, true})
      if (s.has(forward ? "fd_reduced" : "schur"))
        add((forward ? "FD_REDUCED" : "SCHUR") + suffix, [c, conv, forward](benchmark::State& st) {
          pinocchio::Data data(c->model);
          unidyn::bench::PinocchioUserSchur schur(c->model.nv - 6);
          loop(st, c->q.size(), [&](size_t k) {
            pinocchio::crba(c->model, data, c->q[k], conv);
            if (!schur.form(data.M)) {
              st.SkipWithError("Mp is not positive definite");
              return;
            }
            if (forward) {
              schur.forward(data.M, c->tau[k], pinocchio::nonLinearEffects(c->model, data, c->q[k], c->v[k]));
              benchmark::DoNotOptimize(schur.qdd_a.data());
              benchmark::DoNotOptimize(schur.vdot_p.data());
            } else {
              benchmark::DoNotOptimize(schur.M.data());
            }
          });
        });
    if (s.has("fd_crba"))
      add("FD_CRBA" + suffix, [c, conv](benchmark::State& st) {
        pinocchio::Data data(c->model);
        Eigen::VectorXd qdd(c->model.nv);
        loop(st, c->q.size(), [&](size_t k) {
          pinocchio::crba(c->model, data, c->q[k], conv);
          qdd = c->tau[k] - pinocchio::nonLinearEffects(c->model, data, c->q[k], c->v[k]);
          pinocchio::cholesky::decompose(c->model, data);  // the tree-sparse factor of data.M
          pinocchio::cholesky::solve(c->model, data, qdd);
          benchmark::DoNotOptimize(qdd.data());
        });
      });
  }
  if (s.has("rnea"))
    add("RNEA", [c](benchmark::State& st) {
      pinocchio::Data data(c->model);
      loop(st, c->q.size(), [&](size_t k) {
        benchmark::DoNotOptimize(pinocchio::rnea(c->model, data, c->q[k], c->v[k], c->a[k]).data());
      });
    });
}

int usage(const std::string& why) {
  std::cerr << "unidyn_bench_pinocchio_urdf: " << why
            << "\nusage: unidyn_bench_pinocchio_urdf [--states N] [--seed S] [--min-time T] [--repetitions R] "
               "[--algorithms aba,rnea,crba,schur,fd_reduced,fd_crba] NAME PATH fixed|free-floating [...]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Settings s;
  std::vector<std::string> positional;
  try {
    for (int k = 1; k < argc; ++k) {
      const std::string a = argv[k];
      const auto value = [&]() -> std::string {
        if (k + 1 >= argc) throw std::invalid_argument(a + " needs a value");
        return argv[++k];
      };
      if (a == "--states") s.states = std::stoi(value());
      else if (a == "--seed") s.seed = static_cast<unsigned>(std::stoul(value()));
      else if (a == "--min-time") s.min_time = std::stod(value());
      else if (a == "--repetitions") s.repetitions = std::stoi(value());
      else if (a == "--algorithms") {
        s.algorithms.clear();
        std::stringstream list(value());
        for (std::string name; std::getline(list, name, ',');) {
          if (!kAlgorithms.count(name)) throw std::invalid_argument("unknown algorithm '" + name + "' in --algorithms");
          s.algorithms.insert(name);
        }
      } else if (a.rfind("--", 0) == 0) throw std::invalid_argument("unknown option " + a);
      else positional.push_back(a);
    }
  } catch (const std::exception& e) {
    return usage(e.what());
  }
  if (positional.empty() || positional.size() % 3 != 0) return usage("expected NAME PATH BASE triples");
  if (s.states < 1) return usage("--states must be at least 1");

  nlohmann::json out;
  out["pinocchio"] = PINOCCHIO_VERSION;
  out["flags"] = UNIDYN_BENCH_FLAGS;
  out["models"] = nlohmann::json::array();
  std::vector<std::shared_ptr<Case>> cases;
  int status = 0;
  for (size_t k = 0; k < positional.size(); k += 3) {
    auto c = std::make_shared<Case>();
    c->name = positional[k], c->urdf = positional[k + 1], c->base = positional[k + 2];
    try {
      if (c->base == "fixed") pinocchio::urdf::buildModel(c->urdf, c->model);
      else if (c->base == "free-floating") pinocchio::urdf::buildModel(c->urdf, pinocchio::JointModelFreeFlyer(), c->model);
      else throw std::invalid_argument("base '" + c->base + "' (expected fixed or free-floating)");
      drawStates(*c, s);
      cases.push_back(c);
    } catch (const std::exception& e) {
      out["models"].push_back({{"name", c->name}, {"urdf", c->urdf}, {"error", e.what()}});
      status = 1;
    }
  }
  int bargc = 1;
  char name[] = "unidyn_bench_pinocchio_urdf";
  char* bargv[] = {name, nullptr};
  benchmark::Initialize(&bargc, bargv);
  for (const auto& c : cases) registerCase(c, s);
  Collect collect;
  benchmark::RunSpecifiedBenchmarks(&collect);
  benchmark::Shutdown();

  for (const auto& c : cases) {
    const pinocchio::Model& m = c->model;
    pinocchio::Data data(m);
    const Eigen::VectorXd q0 = pinocchio::neutral(m);
    pinocchio::crba(m, data, q0);
    const double trace = data.M.trace();
    const double gravity = pinocchio::nonLinearEffects(m, data, q0, Eigen::VectorXd::Zero(m.nv)).norm();
    nlohmann::json joints = nlohmann::json::array();
    for (int j = 1; j < m.njoints; ++j) joints.push_back(m.names[static_cast<size_t>(j)]);
    const nlohmann::json ns = collect.figures(c->name);
    out["models"].push_back({{"name", c->name}, {"urdf", c->urdf}, {"base", c->base}, {"nq", m.nq}, {"nv", m.nv},
                             {"joints", joints}, {"trace_M_neutral", trace}, {"gravity_norm_neutral", gravity},
                             {"ns", ns}});
  }
  std::cout << out.dump() << "\n";
  return status;
}
