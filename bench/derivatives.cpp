// `unidyn_bench_derivatives`: the forward dynamics' derivatives (∂q̈/∂q, ∂q̈/∂v, ∂q̈/∂τ) on the model set,
// unidyn's by forward-mode AD through the scalar template (abaDerivatives on a Model<AutoDiff>, 32 directions per
// pass) against Pinocchio's analytical computeABADerivatives on the mirror (header-only, the same flags), side by
// side; with each library's ABA for the scale. Before timing, the first state's derivatives are checked equal (1e-9
// relative, as in tests/pinocchio/test_pinocchio_derivatives.cpp): a benchmark of the wrong quantity is an error.
// A program of its own, built only with UNIDYN_BENCH_DERIVATIVES=ON: the 32-wide AD instantiation of aba and
// Pinocchio's derivatives are minutes of compile time that the suite and CI need not pay.
//
// Google Benchmark's flags work; ratios use medians when repetitions are asked for (--benchmark_repetitions=5).

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/aba-derivatives.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>

#include "median.hpp"
#include "suite.hpp"
#include "support/pinocchio/mirror.hpp"
#include "unidyn/algorithm/aba.hpp"
#include "unidyn/algorithm/derivatives.hpp"

using namespace unidyn;
using namespace unidyn::bench;

namespace {

struct Case {
  BenchModel bm;
  States states;
  pin::Mirror mirror;
  std::vector<Eigen::VectorXd> pq, pv, ptau;
  Model<AutoDiff> ad;
};

double relErr(const MatrixX<double>& a, const MatrixX<double>& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

// empty when unidyn's and Pinocchio's derivatives agree at the first state, else why not
std::string check(const Case& c) {
  const Model<double>& um = *c.bm.model;
  const Index nv = um.nv();
  DynamicsDerivativesWorkspace<AutoDiff> ws(c.ad);
  MatrixX<double> Dq(nv, nv), Dv(nv, nv), Dt(nv, nv);
  abaDerivatives(c.ad, ws, c.states.q[0], c.states.v[0], c.states.tau[0], Dq, Dv, Dt);
  pinocchio::Data pd(c.mirror.model);
  pinocchio::computeABADerivatives(c.mirror.model, pd, c.pq[0], c.pv[0], c.ptau[0]);
  MatrixX<double> Minv = pd.Minv;
  Minv.triangularView<Eigen::StrictlyLower>() = Minv.transpose();
  const double e = std::max({relErr(Dq, pin::fromPinM(c.mirror, pd.ddq_dq)),
                             relErr(Dv, pin::fromPinM(c.mirror, pd.ddq_dv)), relErr(Dt, pin::fromPinM(c.mirror, Minv))});
  if (!(e <= 1e-9)) return "derivatives differ from Pinocchio's by " + std::to_string(e) + " (relative)";
  return "";
}

void registerCase(const std::shared_ptr<Case>& c) {
  const std::string name = c->bm.name;
  const std::string why = check(*c);
  auto reg = [&](const std::string& what, auto fn) {
    benchmark::RegisterBenchmark((what + "/" + name).c_str(), [c, why, fn](benchmark::State& st) {
      if (!why.empty()) {
        st.SkipWithError(why.c_str());
        return;
      }
      fn(st);
    })->Unit(benchmark::kNanosecond);
  };
  const size_t n = c->states.q.size();
  reg("DERIV/unidyn", [c, n](benchmark::State& st) {
    const Index nv = c->bm.model->nv();
    DynamicsDerivativesWorkspace<AutoDiff> ws(c->ad);
    MatrixX<double> Dq(nv, nv), Dv(nv, nv), Dt(nv, nv);
    size_t k = 0;
    for (auto _ : st) {
      abaDerivatives(c->ad, ws, c->states.q[k], c->states.v[k], c->states.tau[k], Dq, Dv, Dt);
      benchmark::DoNotOptimize(Dq.data());
      k = (k + 1) % n;
    }
  });
  reg("DERIV/pinocchio", [c, n](benchmark::State& st) {
    pinocchio::Data pd(c->mirror.model);
    size_t k = 0;
    for (auto _ : st) {
      pinocchio::computeABADerivatives(c->mirror.model, pd, c->pq[k], c->pv[k], c->ptau[k]);
      benchmark::DoNotOptimize(pd.ddq_dq.data());
      k = (k + 1) % n;
    }
  });
  reg("ABA/unidyn", [c, n](benchmark::State& st) {
    Data<double> d(*c->bm.model);
    size_t k = 0;
    for (auto _ : st) {
      aba(*c->bm.model, d, c->states.q[k], c->states.v[k], c->states.tau[k]);
      benchmark::DoNotOptimize(d.qdd.data());
      k = (k + 1) % n;
    }
  });
  reg("ABA/pinocchio", [c, n](benchmark::State& st) {
    pinocchio::Data pd(c->mirror.model);
    size_t k = 0;
    for (auto _ : st) {
      pinocchio::aba(c->mirror.model, pd, c->pq[k], c->pv[k], c->ptau[k], pinocchio::Convention::WORLD);
      benchmark::DoNotOptimize(pd.ddq.data());
      k = (k + 1) % n;
    }
  });
}

// the median (or single run) of each benchmark's CPU time, ns
class Medians : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, std::pair<double, bool>> ns;  // name → (ns, is a median)
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      const std::string name = r.run_name.function_name;
      auto it = ns.find(name);
      if (replacesHeld(r, it != ns.end() && it->second.second)) ns[name] = {r.GetAdjustedCPUTime(), isMedian(r)};
    }
    ConsoleReporter::ReportRuns(runs);
  }
  double get(const std::string& name) const {
    auto it = ns.find(name);
    return it == ns.end() ? 0.0 : it->second.first;
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  std::vector<std::string> missing;
  std::vector<std::shared_ptr<Case>> cases;
  for (BenchModel& bm : standardModels(&missing)) {
    auto c = std::make_shared<Case>();
    c->bm = bm;
    c->states = randomStates(*bm.model, 20, 7);
    c->mirror = pin::mirror(*bm.model);
    for (size_t k = 0; k < c->states.q.size(); ++k) {
      c->pq.push_back(pin::toPinQ(*bm.model, c->mirror, c->states.q[k]));
      c->pv.push_back(pin::toPinV(c->mirror, c->states.v[k]));
      c->ptau.push_back(pin::toPinV(c->mirror, c->states.tau[k]));
    }
    c->ad = bm.model->cast<AutoDiff>();
    registerCase(c);
    cases.push_back(c);
  }
  for (const std::string& m : missing) std::cerr << "unidyn_bench_derivatives: left out: " << m << "\n";
  Medians rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  std::printf("\n| model | nv | derivatives ns: unidyn AD / Pinocchio (ratio) | ABA ns: unidyn / Pinocchio | "
              "derivatives / own ABA: unidyn, Pinocchio |\n|---|---|---|---|---|\n");
  for (const auto& c : cases) {
    const std::string n = c->bm.name;
    const double du = rep.get("DERIV/unidyn/" + n), dp = rep.get("DERIV/pinocchio/" + n);
    const double au = rep.get("ABA/unidyn/" + n), ap = rep.get("ABA/pinocchio/" + n);
    if (du <= 0 || dp <= 0 || au <= 0 || ap <= 0) continue;  // filtered out, or an error (reported above)
    std::printf("| %s | %d | %.0f / %.0f (%.2f) | %.0f / %.0f | %.1f, %.1f |\n", n.c_str(),
                static_cast<int>(c->bm.model->nv()), du, dp, du / dp, au, ap, du / au, dp / ap);
  }
  std::printf("AD directions per pass: %d; flags: %s; CPU: %s\n", static_cast<int>(kDerivativeBatch),
              buildFlags().c_str(), cpuName().c_str());
  benchmark::Shutdown();
  return 0;
}
