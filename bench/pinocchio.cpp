// Pinocchio's side of the suite: ABA, RNEA, CRBA and the Schur complement as a Pinocchio user writes it
// (pinocchio_schur.hpp) on the identical model, built by the mirror (support/pinocchio/mirror.hpp), header-only so
// they compile with the same flags as ours; and the closed chains: constraintDynamics and lcaba with the held object as a second free-flyer.

#include <Eigen/Cholesky>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/cholesky.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/constrained-dynamics.hpp>
#include <pinocchio/algorithm/loop-constrained-aba.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "pinocchio_schur.hpp"
#include "suite.hpp"
#include "support/pinocchio/mirror.hpp"
#include "unidyn/algorithm/cooperative.hpp"
#include "unidyn/algorithm/reduced.hpp"

namespace unidyn::bench {

bool pinocchioAvailable() { return true; }
std::string pinocchioVersion() { return PINOCCHIO_VERSION; }

namespace {

struct PinocchioCase {
  pin::Mirror mirror;
  std::vector<Eigen::VectorXd> q, v, qdd, tau;
};

// Pinocchio's Schur complement at the first state against unidyn's, in unidyn's joint order: empty when they agree,
// else why not (a benchmark of the wrong quantity is reported as an error rather than timed).
std::string checkSchur(const BenchModel& bm, const States& states, const PinocchioCase& c) {
  const Model<double>& um = *bm.model;
  const pinocchio::Model& pm = c.mirror.model;
  if (!(pm.njoints > 1 && pm.joints[1].nv() == 6 && pm.nv > 6))
    return "the Schur-complement benchmarks need a 6-DoF base carrying joints";
  std::unique_ptr<ReducedWorkspace<double>> ws;
  try {
    ws = std::make_unique<ReducedWorkspace<double>>(um, Partition<double>(um));
  } catch (const std::exception& e) {
    return e.what();
  }
  if (ws->np != 6) return "the model has passive joints, which Pinocchio's side does not eliminate";
  Data<double> ud(um);
  schurComplement(um, ud, *ws, states.q[0]);
  pinocchio::Data pd(pm);
  pinocchio::crba(pm, pd, c.q[0]);
  PinocchioUserSchur ps(ws->na);
  if (!ps.form(pd.M)) return "Pinocchio's Mp is not positive definite";
  double err = 0;
  for (Index j = 0; j < ws->na; ++j)
    for (Index i = 0; i < ws->na; ++i) {
      const Index pi = c.mirror.v_to_pin[static_cast<size_t>(ws->partition.active()[i])] - 6;
      const Index pj = c.mirror.v_to_pin[static_cast<size_t>(ws->partition.active()[j])] - 6;
      err = std::max(err, std::abs(ws->M(i, j) - ps.M(pi, pj)));
    }
  err /= ws->M.cwiseAbs().maxCoeff();
  if (!(err <= 1e-9))
    return "Pinocchio's Schur complement differs from unidyn's by " + std::to_string(err) + " (relative)";
  return "";
}

}  // namespace

void registerPinocchio(const BenchModel& bm, const States& states, Algorithm a, const Options& options) {
  auto c = std::make_shared<PinocchioCase>();
  c->mirror = pin::mirror(*bm.model);
  for (size_t k = 0; k < states.q.size(); ++k) {
    c->q.push_back(pin::toPinQ(*bm.model, c->mirror, states.q[k]));
    c->v.push_back(pin::toPinV(c->mirror, states.v[k]));
    c->qdd.push_back(pin::toPinV(c->mirror, states.qdd[k]));
    c->tau.push_back(pin::toPinV(c->mirror, states.tau[k]));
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
    case Algorithm::Schur:
    case Algorithm::FdReduced: {
      const std::string problem = checkSchur(bm, states, *c);
      const bool forward = a == Algorithm::FdReduced;
      for (Convention conv : {Convention::LOCAL, Convention::WORLD})
        add(conv == Convention::LOCAL ? "pinocchio" : "pinocchio_world", [c, nv, conv, problem, forward](benchmark::State& st) {
          if (!problem.empty()) {
            st.SkipWithError(problem.c_str());
            return;
          }
          pinocchio::Data data(c->mirror.model);
          PinocchioUserSchur ps(nv - 6);
          timeLoop(st, c->q.size(), nv, [&](size_t k) {
            pinocchio::crba(c->mirror.model, data, c->q[k], conv);
            ps.form(data.M);
            if (forward) {
              ps.forward(data.M, c->tau[k], pinocchio::nonLinearEffects(c->mirror.model, data, c->q[k], c->v[k]));
              benchmark::DoNotOptimize(ps.qdd_a.data());
              benchmark::DoNotOptimize(ps.vdot_p.data());
            } else {
              benchmark::DoNotOptimize(ps.M.data());
            }
          });
        });
      break;
    }
    case Algorithm::FdCrba:
      for (Convention conv : {Convention::LOCAL, Convention::WORLD})
        add(conv == Convention::LOCAL ? "pinocchio" : "pinocchio_world", [c, nv, conv](benchmark::State& st) {
          pinocchio::Data data(c->mirror.model);
          Eigen::VectorXd qdd(nv);
          timeLoop(st, c->q.size(), nv, [&](size_t k) {
            pinocchio::crba(c->mirror.model, data, c->q[k], conv);
            qdd = c->tau[k] - pinocchio::nonLinearEffects(c->mirror.model, data, c->q[k], c->v[k]);
            pinocchio::cholesky::decompose(c->mirror.model, data);  // the tree-sparse L D L^T of data.M
            pinocchio::cholesky::solve(c->mirror.model, data, qdd);
            benchmark::DoNotOptimize(qdd.data());
          });
        });
      break;
    case Algorithm::GenJacobian:
      add("pinocchio", [c, nv](benchmark::State& st) {
        pinocchio::Data data(c->mirror.model);
        timeLoop(st, c->q.size(), nv, [&](size_t k) {
          benchmark::DoNotOptimize(pinocchio::computeJointJacobians(c->mirror.model, data, c->q[k]).data());
        });
      });
      break;
    case Algorithm::SchurExplicit:
      break;  // unidyn's reference path; Pinocchio has no counterpart
    case Algorithm::AbaBatch:
    case Algorithm::RneaBatch:
    case Algorithm::CrbaBatch:
      break;  // unidyn's batch API, against its own single-state rows (Pinocchio has no batch of states)
  }
}

// constraintDynamics is marked deprecated in 4.1 ("The API will change towards more flexibility"), still the
// documented closed-chain solver: its warning is silenced for the closed-chain part only
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"

namespace {

// The mirror with the object as a free-flyer under the universe and one CONTACT_6D constraint (LOCAL) per grasp:
// joint 1 the arm frame's joint at the frame's placement, joint 2 the object's at the grasp frame's pose in the
// object frame (Grasp::placement⁻¹). The states in Pinocchio's layout, the object's from grasp 0.
struct PinocchioClosedChain {
  pin::Mirror mirror;
  pinocchio::JointIndex object = 0;
  std::vector<pinocchio::RigidConstraintModel> constraints;
  std::vector<Eigen::VectorXd> q, v, tau;
  std::vector<pinocchio::RigidConstraintData> makeDatas() const {
    std::vector<pinocchio::RigidConstraintData> d;
    for (const auto& cm : constraints) d.emplace_back(cm);
    return d;
  }
};

constexpr double kLcabaMu = 1e-4;
constexpr int kLcabaMaxIter = 10;

// q̈ of both Pinocchio solvers at the first state against unidyn's closedChainForwardDynamics: empty when they agree
// to 1e-6 relative, else why not.
std::string checkClosedChain(const ClosedChainCase& cc, const PinocchioClosedChain& c, bool lcaba_solver) {
  const CooperativeSystem<double>& sys = *cc.system;
  const Model<double>& um = sys.robot();
  Data<double> ud(um);
  ClosedChainWorkspace<double> ws(sys);
  closedChainForwardDynamics(sys, ud, ws, cc.states.q[0], cc.states.v[0], cc.states.tau[0]);
  const pinocchio::Model& pm = c.mirror.model;
  pinocchio::Data pd(pm);
  auto datas = c.makeDatas();
  if (lcaba_solver) {
    pinocchio::ProximalSettings settings(1e-10, kLcabaMu, kLcabaMaxIter);
    pinocchio::computeJointMinimalOrdering(pm, pd, c.constraints);
    pinocchio::lcaba(pm, pd, c.q[0], c.v[0], c.tau[0], c.constraints, datas, settings);
  } else {
    pinocchio::ProximalSettings settings(1e-12, 0.0, 1);
    pinocchio::initConstraintDynamics(pm, pd, c.constraints, datas);
    pinocchio::constraintDynamics(pm, pd, c.q[0], c.v[0], c.tau[0], c.constraints, datas, settings);
  }
  const Eigen::VectorXd qdd = pin::fromPinV(c.mirror, pd.ddq.head(um.nv()));
  const double err = (qdd - ws.qdd).cwiseAbs().maxCoeff() / std::max(1.0, ws.qdd.cwiseAbs().maxCoeff());
  if (!(err <= 1e-6))
    return std::string(lcaba_solver ? "lcaba" : "constraintDynamics") + "'s q̈ differs from unidyn's by " +
           std::to_string(err) + " (relative)";
  return "";
}

}  // namespace

void registerPinocchioClosedChain(const std::shared_ptr<const ClosedChainCase>& cc, const Options& options) {
  const CooperativeSystem<double>& sys = *cc->system;
  const Model<double>& um = sys.robot();
  auto c = std::make_shared<PinocchioClosedChain>();
  c->mirror = pin::mirror(um);
  pinocchio::Model& pm = c->mirror.model;
  const RigidObject<double>& obj = sys.object();
  c->object = pm.addJoint(0, pinocchio::JointModelFreeFlyer(), pinocchio::SE3::Identity(), "object_joint");
  pm.appendBodyToJoint(c->object, pinocchio::Inertia(obj.mass, obj.com, obj.inertia), pinocchio::SE3::Identity());
  for (Index e = 0; e < sys.grasps(); ++e) {
    const pinocchio::Frame& f = pm.frames[c->mirror.frame_id[static_cast<size_t>(sys.frames()[static_cast<size_t>(e)])]];
    c->constraints.emplace_back(pinocchio::CONTACT_6D, pm, f.parentJoint, f.placement, c->object,
                                pin::toSE3(sys.grasp(e).placement).inverse(), pinocchio::LOCAL);
  }
  const Index nv = um.nv();
  const auto& oj = pm.joints[c->object];
  const States& s = cc->states;
  for (size_t k = 0; k < s.q.size(); ++k) {
    Eigen::VectorXd q(pm.nq), v(pm.nv), tau = Eigen::VectorXd::Zero(pm.nv);
    q.head(oj.idx_q()) = pin::toPinQ(um, c->mirror, s.q[k]);
    q.segment<3>(oj.idx_q()) = cc->X_object[k].r;
    q.segment<4>(oj.idx_q() + 3) = Eigen::Quaterniond(cc->X_object[k].rotationMatrix()).normalized().coeffs();
    v.head(nv) = pin::toPinV(c->mirror, s.v[k]);
    v.segment<3>(oj.idx_v()) = cc->V_object[k].linear();
    v.segment<3>(oj.idx_v() + 3) = cc->V_object[k].angular();
    tau.head(nv) = pin::toPinV(c->mirror, s.tau[k]);
    c->q.push_back(q);
    c->v.push_back(v);
    c->tau.push_back(tau);
  }
  const std::string prefix = "CLOSED_CHAIN/" + cc->model.name + "/";
  const std::string problem_kkt = checkClosedChain(*cc, *c, false), problem_lcaba = checkClosedChain(*cc, *c, true);
  configure(benchmark::RegisterBenchmark((prefix + "pinocchio").c_str(),
                                         [c, nv, problem_kkt](benchmark::State& st) {
                                           if (!problem_kkt.empty()) {
                                             st.SkipWithError(problem_kkt.c_str());
                                             return;
                                           }
                                           const pinocchio::Model& model = c->mirror.model;
                                           pinocchio::Data data(model);
                                           auto datas = c->makeDatas();
                                           pinocchio::initConstraintDynamics(model, data, c->constraints, datas);
                                           pinocchio::ProximalSettings settings(1e-12, 0.0, 1);
                                           timeLoop(st, c->q.size(), nv, [&](size_t k) {
                                             benchmark::DoNotOptimize(pinocchio::constraintDynamics(
                                                 model, data, c->q[k], c->v[k], c->tau[k], c->constraints, datas,
                                                 settings).data());
                                           });
                                         }),
            options);
  configure(benchmark::RegisterBenchmark((prefix + "pinocchio_lcaba").c_str(),
                                         [c, nv, problem_lcaba](benchmark::State& st) {
                                           if (!problem_lcaba.empty()) {
                                             st.SkipWithError(problem_lcaba.c_str());
                                             return;
                                           }
                                           const pinocchio::Model& model = c->mirror.model;
                                           pinocchio::Data data(model);
                                           auto datas = c->makeDatas();
                                           pinocchio::computeJointMinimalOrdering(model, data, c->constraints);
                                           pinocchio::ProximalSettings settings(1e-10, kLcabaMu, kLcabaMaxIter);
                                           double iterations = 0;
                                           timeLoop(st, c->q.size(), nv, [&](size_t k) {
                                             benchmark::DoNotOptimize(pinocchio::lcaba(model, data, c->q[k], c->v[k],
                                                                                       c->tau[k], c->constraints,
                                                                                       datas, settings).data());
                                             iterations += settings.iter;
                                           });
                                           st.counters["iterations"] =
                                               iterations / static_cast<double>(std::max<std::int64_t>(st.iterations(), 1));
                                         }),
            options);
}

#pragma GCC diagnostic pop

}  // namespace unidyn::bench
