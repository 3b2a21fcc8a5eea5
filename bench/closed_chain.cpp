// unidyn's side of the closed-chain set (suite.hpp: `unidyn_benchmarks --closed`): the cases (every end-effector
// grasping one object), closedChainForwardDynamics, graspInverseInertia alone and the open chain's aba, and the
// table. Its own translation unit because GCC 12 at -O3 -march=native (AVX-512) reports Eigen's 4-wide loads of
// 3-vectors inside the library's headers as out of bounds (exp_log.hpp logSE3, joint_configuration.hpp
// jointDifference via passive.hpp): -Wno-array-bounds here only (bench/CMakeLists.txt), suite.cpp keeps the warning.

#include <Eigen/Cholesky>

#include <cstdio>
#include <random>
#include <sstream>
#include <stdexcept>

#include "suite.hpp"
#include "unidyn/algorithm/aba.hpp"
#include "unidyn/algorithm/jacobian.hpp"
#include "unidyn/algorithm/cooperative.hpp"
#include "unidyn/algorithm/kinematics.hpp"

namespace unidyn::bench {

// ---- the cases ---------------------------------------------------------------------------------------------

std::shared_ptr<const ClosedChainCase> makeClosedChainCase(const BenchModel& bm, const Options& options) {
  const Model<double>& m = *bm.model;
  if (m.endEffectors().empty()) throw std::invalid_argument(bm.name + ": no end-effector to grasp with");
  auto c = std::make_shared<ClosedChainCase>();
  c->model = bm;
  RigidObject<double> object;
  object.mass = 20.0;
  object.com.setZero();
  object.inertia = 0.5 * Matrix3<double>::Identity();
  std::mt19937 rng(options.seed + 7u);
  std::uniform_real_distribution<double> U(-0.3, 0.3);
  c->states = randomStates(m, options.states, options.seed);
  // grasp 0 at a random placement; the others where the object through grasp 0 is at state 0, and v[0] projected
  // onto the velocity constraints (J_e − W_e P_0 J_0) v = 0: the loops are closed at state 0 (Pinocchio's check)
  Data<double> data(m);
  forwardKinematics(m, data, c->states.q[0]);
  const auto frameInWorld = [&](Index f) {
    const Frame<double>& fr = m.frame(f);
    return Transform<double>(fr.placement * data.X_world[fr.body]);
  };
  const std::vector<Index>& ee = m.endEffectors();
  std::vector<Grasp<double>> grasps;
  const Vector3<double> p0(U(rng), U(rng), U(rng));
  grasps.push_back({ee[0], Transform<double>::fromPose(randomQuaternion<double>(rng).toRotationMatrix(), p0)});
  const Transform<double> X_wo = grasps[0].placement * frameInWorld(ee[0]);
  for (size_t e = 1; e < ee.size(); ++e) grasps.push_back({ee[e], X_wo * frameInWorld(ee[e]).inverse()});
  const Index nc = 6 * static_cast<Index>(ee.size() - 1);
  if (nc > 0) {
    MatrixX<double> C(nc, m.nv()), J0 = MatrixX<double>::Zero(6, m.nv()), Je = MatrixX<double>::Zero(6, m.nv());
    frameJacobian(m, data, ee[0], ReferenceFrame::Local, J0);
    for (size_t e = 1; e < ee.size(); ++e) {
      Je.setZero();
      frameJacobian(m, data, ee[e], ReferenceFrame::Local, Je);
      C.middleRows(6 * static_cast<Index>(e - 1), 6) =
          Je - grasps[e].placement.inverse().toMatrix() * grasps[0].placement.toMatrix() * J0;
    }
    VectorX<double>& v0 = c->states.v[0];
    v0 -= C.transpose() * (C * C.transpose()).ldlt().solve(C * v0);
  }
  c->system = std::make_shared<const CooperativeSystem<double>>(m, object, grasps);
  for (size_t k = 0; k < c->states.q.size(); ++k) {
    forwardKinematics(m, data, c->states.q[k], c->states.v[k]);
    c->X_object.push_back(c->system->objectPlacement(data, 0));
    c->V_object.push_back(c->system->objectTwist(data, 0));
  }
  return c;
}

void registerClosedChainBenchmarks(const std::vector<BenchModel>& models, const Options& options) {
  const bool with_pinocchio = options.pinocchio && pinocchioAvailable();
  for (const BenchModel& bm : models) {
    const std::shared_ptr<const ClosedChainCase> c = makeClosedChainCase(bm, options);
    const std::string suffix = "/" + bm.name + "/unidyn";
    configure(benchmark::RegisterBenchmark(("CLOSED_CHAIN" + suffix).c_str(), [c](benchmark::State& st) {
                const CooperativeSystem<double>& sys = *c->system;
                const Model<double>& m = sys.robot();
                const States& s = c->states;
                Data<double> data(m);
                ClosedChainWorkspace<double> ws(sys);
                timeLoop(st, s.q.size(), m.nv(), [&](size_t k) {
                  benchmark::DoNotOptimize(closedChainForwardDynamics(sys, data, ws, s.q[k], s.v[k], s.tau[k]).data());
                  benchmark::DoNotOptimize(ws.fe.data());
                });
                st.counters["grasps"] = static_cast<double>(sys.grasps());
              }),
              options);
    configure(benchmark::RegisterBenchmark(("GRASP_H" + suffix).c_str(), [c](benchmark::State& st) {
                const CooperativeSystem<double>& sys = *c->system;
                const Model<double>& m = sys.robot();
                const States& s = c->states;
                Data<double> data(m);
                ClosedChainWorkspace<double> ws(sys);
                aba(m, data, s.q[0], s.v[0], s.tau[0]);  // H reads the articulated inertias of one aba pass
                timeLoop(st, 1, m.nv(), [&](size_t) { benchmark::DoNotOptimize(graspInverseInertia(sys, data, ws).data()); });
                st.counters["grasps"] = static_cast<double>(sys.grasps());
              }),
              options);
    configure(benchmark::RegisterBenchmark(("ABA" + suffix).c_str(), [c](benchmark::State& st) {
                const Model<double>& m = c->system->robot();
                const States& s = c->states;
                Data<double> data(m);
                timeLoop(st, s.q.size(), m.nv(), [&](size_t k) {
                  benchmark::DoNotOptimize(aba(m, data, s.q[k], s.v[k], s.tau[k]).data());
                });
              }),
              options);
    if (with_pinocchio) registerPinocchioClosedChain(c, options);
  }
}

std::string formatClosedChainTable(const std::vector<ClosedChainRow>& rows) {
  std::ostringstream os;
  char line[320];
  const auto ns = [](double x) {
    char b[24] = "-";
    if (x > 0) std::snprintf(b, sizeof b, "%.0f", x);
    return std::string(b);
  };
  const auto ratio = [](double a, double b) {
    char r[24] = "-";
    if (a > 0 && b > 0) std::snprintf(r, sizeof r, "%.2f", a / b);
    return std::string(r);
  };
  std::snprintf(line, sizeof line, "%-20s %4s %3s %10s %9s %8s %8s %9s %9s %11s %11s\n", "model", "nv", "m",
                "closed ns", "H ns", "H share", "ABA ns", "pin ns", "lcaba ns", "ratio(pin)", "ratio(lcaba)");
  os << line;
  for (const ClosedChainRow& r : rows) {
    std::snprintf(line, sizeof line, "%-20s %4ld %3ld %10s %9s %8s %8s %9s %9s %11s %11s\n", r.model.c_str(),
                  static_cast<long>(r.nv), static_cast<long>(r.grasps), ns(r.unidyn_ns).c_str(), ns(r.grasp_h_ns).c_str(),
                  ratio(r.grasp_h_ns, r.unidyn_ns).c_str(), ns(r.aba_ns).c_str(), ns(r.pinocchio_ns).c_str(),
                  ns(r.lcaba_ns).c_str(), ratio(r.unidyn_ns, r.pinocchio_ns).c_str(), ratio(r.unidyn_ns, r.lcaba_ns).c_str());
    os << line;
  }
  os << "ratios: unidyn closed-chain ns / Pinocchio's (constraintDynamics, lcaba); H share: GRASP_H / CLOSED_CHAIN\n";
  return os.str();
}

}  // namespace unidyn::bench
