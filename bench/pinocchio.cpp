// Pinocchio's side of the suite: ABA, RNEA and CRBA on the identical model, built by the mirror
// (tests/pinocchio/mirror.hpp), header-only so they compile with the same flags as ours.

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include "pinocchio/mirror.hpp"
#include "suite.hpp"

namespace unidyn::bench {

bool pinocchioAvailable() { return true; }
std::string pinocchioVersion() { return PINOCCHIO_VERSION; }

namespace {

struct PinocchioCase {
  test::Mirror mirror;
  std::vector<Eigen::VectorXd> q, v, qdd, tau;
};

}  // namespace

void registerPinocchio(const BenchModel& bm, const States& states, Algorithm a, const Options& options) {
  auto c = std::make_shared<PinocchioCase>();
  c->mirror = test::mirror(*bm.model);
  for (size_t k = 0; k < states.q.size(); ++k) {
    c->q.push_back(test::toPinQ(*bm.model, c->mirror, states.q[k]));
    c->v.push_back(test::toPinV(c->mirror, states.v[k]));
    c->qdd.push_back(test::toPinV(c->mirror, states.qdd[k]));
    c->tau.push_back(test::toPinV(c->mirror, states.tau[k]));
  }
  const Index nv = bm.model->nv();
  const std::string prefix = std::string(toString(a)) + "/" + bm.name + "/";
  auto add = [&](const std::string& library, auto&& body) {
    configure(benchmark::RegisterBenchmark((prefix + library).c_str(), body), options);
  };
  using pinocchio::Convention;
  switch (a) {
    case Algorithm::ABA:
      for (Convention conv : {Convention::LOCAL, Convention::WORLD})
        add(conv == Convention::LOCAL ? "pinocchio" : "pinocchio_world", [c, nv, conv](benchmark::State& st) {
          pinocchio::Data data(c->mirror.model);
          timeLoop(st, c->q.size(), nv, [&](size_t k) {
            benchmark::DoNotOptimize(pinocchio::aba(c->mirror.model, data, c->q[k], c->v[k], c->tau[k], conv).data());
          });
        });
      break;
    case Algorithm::RNEA:
      add("pinocchio", [c, nv](benchmark::State& st) {
        pinocchio::Data data(c->mirror.model);
        timeLoop(st, c->q.size(), nv, [&](size_t k) {
          benchmark::DoNotOptimize(pinocchio::rnea(c->mirror.model, data, c->q[k], c->v[k], c->qdd[k]).data());
        });
      });
      break;
    case Algorithm::CRBA:
      for (Convention conv : {Convention::LOCAL, Convention::WORLD})
        add(conv == Convention::LOCAL ? "pinocchio" : "pinocchio_world", [c, nv, conv](benchmark::State& st) {
          pinocchio::Data data(c->mirror.model);
          timeLoop(st, c->q.size(), nv, [&](size_t k) {
            benchmark::DoNotOptimize(pinocchio::crba(c->mirror.model, data, c->q[k], conv).data());
          });
        });
      break;
  }
}

}  // namespace unidyn::bench
