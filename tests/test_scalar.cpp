// The scalar template: Model::cast, every algorithm in long double and in Eigen's AutoDiffScalar against double, and
// the forward-mode derivatives of the forward dynamics (algorithm/derivatives.hpp) against central finite differences
// of the double code and against M⁻¹, for every base mode, the space robot and the reduced dynamics. (The cooperative
// algorithms: test_scalar_cooperative.cpp, a translation unit of its own so that the two build in parallel.)
#include <catch2/catch.hpp>

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "support/random_model.hpp"
#include "support/scalar_test.hpp"
#include "unidyn/algorithm/derivatives.hpp"
#include "unidyn/models/space_robot.hpp"

using namespace unidyn;

namespace {

using test::AD;
using test::flexibleSpaceRobot;
using test::LD;
using test::MaxErr;
using test::randomState;
using test::State;
using test::value;
using test::values;

// A copy of a model with force laws on some joints (a spring–damper and a free one, with a rest configuration off
// neutral), and for a flexible base its spring Kb, Db and rest pose: every member Model::cast converts is set.
Model<double> withLaws(const Model<double>& src, test::RandomTree<double>& r) {
  ModelBuilder<double> b;
  b.setBase(src.bodyName(0), src.inertia(0), src.baseMode(), src.joint(0), src.jointName(0));
  for (Index i = 1; i < src.bodies(); ++i)
    b.addBody(src.bodyName(i), src.bodyName(src.parent(i)), src.jointName(i), src.joint(i), src.jointPlacement(i),
              src.inertia(i));
  for (Index f = 0; f < src.frames(); ++f) {
    const Frame<double>& fr = src.frame(f);
    if (fr.name != src.bodyName(fr.body)) b.addFrame(fr.name, src.bodyName(fr.body), fr.placement);
  }
  for (Index f : src.endEffectors()) b.addEndEffector(src.frame(f).name);
  b.setGravity(src.gravity());
  if (src.baseMode() == BaseMode::Flexible) {
    Matrix6<double> A = Matrix6<double>::Random();
    const Matrix6<double> K = A * A.transpose() * 50.0 + 100.0 * Matrix6<double>::Identity();
    A = Matrix6<double>::Random();
    const Matrix6<double> D = A * A.transpose() * 2.0 + Matrix6<double>::Identity();
    b.setBaseSpring(K, D, r.transform(0.1));
  }
  // joints 1 and 4 (revolute and spherical in RandomTree::tree) on springs, joint 2 free; limits on joint 1
  const Index j1 = 1, j2 = 2, j4 = 4;
  b.setForceLaw(src.jointName(j1), ForceLaw::SpringDamper, 20.0, 0.7);
  b.setForceLaw(src.jointName(j4), ForceLaw::SpringDamper, 15.0, 0.3);
  b.setForceLaw(src.jointName(j2), ForceLaw::Free);
  b.setRestConfiguration(src.jointName(j1), VectorX<double>::Constant(1, 0.4));
  b.setLimits(src.jointName(j1), VectorX<double>::Constant(1, -2.0), VectorX<double>::Constant(1, 2.5),
              VectorX<double>::Constant(1, 3.0), VectorX<double>::Constant(1, 50.0));
  return b.build();
}

// The models of every test below: a random tree of every joint type per base mode (26 DoF for a 6-DoF base, so the
// derivatives take two AD batches), with force laws, gravity on; the dual-arm space robot, free-floating and
// flexible.
std::vector<std::pair<std::string, Model<double>>> testModels() {
  std::vector<std::pair<std::string, Model<double>>> out;
  unsigned seed = 11;
  for (BaseMode mode : test::kBaseModes) {
    test::RandomTree<double> r(seed++);
    out.emplace_back(std::string("random tree, ") + toString(mode), withLaws(r.tree(mode, 9, 2, true), r));
  }
  out.emplace_back("space robot, 2 arms, free-floating", models::spaceRobot<double>({2}));
  out.emplace_back("space robot, 2 arms, flexible", flexibleSpaceRobot());
  return out;
}

// Every algorithm's result at one state, in scalar S, named: what the tests compare across scalar types.
template <typename S>
std::vector<std::pair<std::string, MatrixX<S>>> evaluate(const Model<S>& model, const State& st) {
  const VectorX<S> q = st.q.cast<S>(), v = st.v.cast<S>(), tau = st.tau.cast<S>(), qdd = st.qdd.cast<S>();
  std::vector<Force<S>> fext;
  for (const Force<double>& f : st.fext) fext.push_back(f.cast<S>());
  Data<S> data(model);
  std::vector<std::pair<std::string, MatrixX<S>>> out;
  auto put = [&](const char* name, const auto& x) { out.emplace_back(name, MatrixX<S>(x)); };
  auto put1 = [&](const char* name, const S& x) { out.emplace_back(name, MatrixX<S>::Constant(1, 1, x)); };
  put("aba", aba(model, data, q, v, tau));
  put("aba with fext", aba(model, data, q, v, tau, &fext));
  put("rnea", rnea(model, data, q, v, qdd));
  put("rnea with fext", rnea(model, data, q, v, qdd, &fext));
  put("nonLinearEffects", nonLinearEffects(model, data, q, v));
  put("gravityVector", gravityVector(model, data, q));
  put("crba", crba(model, data, q));
  put("forwardDynamics", forwardDynamics(model, data, q, v, tau));
  put("forwardDynamicsCrba (L^T D L)", forwardDynamicsCrba(model, data, q, v, tau));
  put("inverseDynamics", inverseDynamics(model, data, q, v, qdd));
  put("passiveForces", passiveForces(model, data, q, v, tau));
  forwardKinematics(model, data, q, v, qdd);
  updateFramePlacements(model, data);
  put("frame rotation", data.X_world_frame.back().E);
  put("frame position", data.X_world_frame.back().r);
  endEffectorJacobians(model, data, ReferenceFrame::WorldAligned);
  put("end-effector Jacobians", data.J_ee);
  put("end-effector twists", data.V_ee);
  put("end-effector drifts", data.drift_ee);
  put("frame acceleration", frameAcceleration(model, data, model.endEffectors()[0], ReferenceFrame::Local).data);
  put("centre of mass", centerOfMass(model, data));
  put1("kinetic energy", kineticEnergy(model, data));
  put1("potential energy", potentialEnergy(model, data, q));
  put("spatial momentum", spatialMomentum(model, data).data);
  put("centroidal momentum", centroidalMomentum(data).data);
  // the reduced operators and dynamics, default partition
  const Partition<S> P(model);
  ReducedWorkspace<S> ws(model, P);
  VectorX<S> ta(P.na()), tp(P.np()), qa(P.na()), qp(P.np());
  P.split(tau, tp, ta);
  P.split(qdd, qp, qa);
  reducedOperators(model, data, ws, q, v);
  put("schurComplement M", ws.M);
  put("disturbance Jacobian JD", ws.JD);
  put("generalizedJacobians J", ws.J);
  put("reduced bias C", ws.C);
  reducedForwardDynamics(ws, ta, tp);
  put("reducedForwardDynamics qdd_a", ws.qdd_a);
  put("reducedForwardDynamics vdot_p", ws.vdot_p);
  reducedInverseDynamics(ws, qa, tp);
  put("reducedInverseDynamics tau_a", ws.tau_a);
  put("reducedInverseDynamics vdot_p", ws.vdot_p);
  put("inverseReducedInertia", inverseReducedInertia(ws));
  put("operationalSpaceInverseInertia", operationalSpaceInverseInertia(ws));
  return out;
}

// ‖ABA(RNEA(q̈)) − q̈‖: the round trip's rounding error in scalar S.
template <typename S>
double roundTrip(const Model<S>& model, const State& st) {
  Data<S> data(model);
  const VectorX<S> q = st.q.cast<S>(), v = st.v.cast<S>(), qdd = st.qdd.cast<S>();
  const VectorX<S> tau = rnea(model, data, q, v, qdd);
  const VectorX<S> back = aba(model, data, q, v, tau);
  return double((back - qdd).cwiseAbs().maxCoeff() / (S(1) + qdd.cwiseAbs().maxCoeff()));
}

// A cooperative system in double and the inputs of its algorithms: the flexible 2-arm space robot holding a 20 kg
// object at both end-effectors, the grasps closed at q0 (every grasp puts the object where grasp 0 does), the state
// q = q0 ⊕ δ a little off the closed chain (so that the grasp errors and projections have work to do), v random.
template <typename A, typename B>
bool sameMatrix(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

// Every member of two Model<double>s, exactly.
void requireSameModel(const Model<double>& a, const Model<double>& b) {
  REQUIRE(a.bodies() == b.bodies());
  REQUIRE(a.nq() == b.nq());
  REQUIRE(a.nv() == b.nv());
  for (Index i = 0; i < a.bodies(); ++i) {
    CHECK(a.parent(i) == b.parent(i));
    CHECK(a.children(i) == b.children(i));
    CHECK(a.subtreeEnd(i) == b.subtreeEnd(i));
    CHECK(a.bodyName(i) == b.bodyName(i));
    CHECK(a.jointName(i) == b.jointName(i));
    CHECK(a.qIndex(i) == b.qIndex(i));
    CHECK(a.vIndex(i) == b.vIndex(i));
    const Joint<double>&ja = a.joint(i), &jb = b.joint(i);
    CHECK(ja.type == jb.type);
    CHECK(ja.nq == jb.nq);
    CHECK(ja.nv == jb.nv);
    CHECK(sameMatrix(ja.axis, jb.axis));
    CHECK(ja.pitch == jb.pitch);
    CHECK(sameMatrix(ja.Phi, jb.Phi));
    CHECK(sameMatrix(ja.PhiC, jb.PhiC));
    CHECK(ja.axis_index == jb.axis_index);
    CHECK(ja.axis_sign == jb.axis_sign);
    CHECK(ja.mode_index == jb.mode_index);
    CHECK(sameMatrix(a.jointPlacement(i).E, b.jointPlacement(i).E));
    CHECK(sameMatrix(a.jointPlacement(i).r, b.jointPlacement(i).r));
    CHECK(a.inertia(i).mass == b.inertia(i).mass);
    CHECK(sameMatrix(a.inertia(i).h, b.inertia(i).h));
    CHECK(sameMatrix(a.inertia(i).I, b.inertia(i).I));
  }
  for (Index k = 0; k < a.nv(); ++k) {
    CHECK(a.jointOfDof(k) == b.jointOfDof(k));
    CHECK(a.dofParent(k) == b.dofParent(k));
    CHECK(a.forceLaw(k) == b.forceLaw(k));
  }
  CHECK(sameMatrix(a.stiffness(), b.stiffness()));
  CHECK(sameMatrix(a.damping(), b.damping()));
  CHECK(sameMatrix(a.restConfiguration(), b.restConfiguration()));
  CHECK(sameMatrix(a.lowerLimits(), b.lowerLimits()));
  CHECK(sameMatrix(a.upperLimits(), b.upperLimits()));
  CHECK(sameMatrix(a.velocityLimits(), b.velocityLimits()));
  CHECK(sameMatrix(a.effortLimits(), b.effortLimits()));
  CHECK(a.baseMode() == b.baseMode());
  CHECK(sameMatrix(a.baseStiffness(), b.baseStiffness()));
  CHECK(sameMatrix(a.baseDamping(), b.baseDamping()));
  REQUIRE(a.frames() == b.frames());
  for (Index f = 0; f < a.frames(); ++f) {
    CHECK(a.frame(f).name == b.frame(f).name);
    CHECK(a.frame(f).body == b.frame(f).body);
    CHECK(sameMatrix(a.frame(f).placement.E, b.frame(f).placement.E));
    CHECK(sameMatrix(a.frame(f).placement.r, b.frame(f).placement.r));
  }
  CHECK(a.endEffectors() == b.endEffectors());
  CHECK(sameMatrix(a.gravity(), b.gravity()));
  CHECK(a.totalMass() == b.totalMass());
}

// q̈ of the double code at (q ⊕ δ, v, τ): aba, or forwardDynamics with the force laws.
VectorX<double> qddAt(const Model<double>& model, Data<double>& data, const State& st, const VectorX<double>& dq,
                      const VectorX<double>& dv, const VectorX<double>& dtau, bool force_laws) {
  const VectorX<double> q = integrate(model, st.q, dq), v = st.v + dv, tau = st.tau + dtau;
  return force_laws ? forwardDynamics(model, data, q, v, tau) : aba(model, data, q, v, tau);
}

// Central differences of qddAt along each tangent, velocity and force direction: nv × nv each.
void finiteDifferences(const Model<double>& model, const State& st, bool force_laws, MatrixX<double>& Dq,
                       MatrixX<double>& Dv, MatrixX<double>& Dt) {
  const Index nv = model.nv();
  const double h = 1e-6;
  Data<double> data(model);
  const VectorX<double> z = VectorX<double>::Zero(nv);
  Dq.resize(nv, nv);
  Dv.resize(nv, nv);
  Dt.resize(nv, nv);
  for (Index k = 0; k < nv; ++k) {
    const VectorX<double> e = VectorX<double>::Unit(nv, k) * h;
    Dq.col(k) = (qddAt(model, data, st, e, z, z, force_laws) - qddAt(model, data, st, -e, z, z, force_laws)) / (2 * h);
    Dv.col(k) = (qddAt(model, data, st, z, e, z, force_laws) - qddAt(model, data, st, z, -e, z, force_laws)) / (2 * h);
    Dt.col(k) = (qddAt(model, data, st, z, z, e, force_laws) - qddAt(model, data, st, z, z, -e, force_laws)) / (2 * h);
  }
}

}  // namespace

TEST_CASE("Model::cast: to double an exact copy, double -> long double -> double exact", "[scalar]") {
  for (const auto& [name, model] : testModels()) {
    INFO(name);
    requireSameModel(model.cast<double>(), model);
    requireSameModel(model.cast<LD>().cast<double>(), model);
    // the long double model holds the same numbers
    const Model<LD> ld = model.cast<LD>();
    CHECK(sameMatrix(values(ld.joint(1).Phi), model.joint(1).Phi));
    CHECK(sameMatrix(values(ld.baseStiffness()), model.baseStiffness()));
    CHECK(sameMatrix(values(ld.restConfiguration()), model.restConfiguration()));
    CHECK(value(ld.totalMass()) == model.totalMass());
  }
}

TEST_CASE("Every algorithm: a model cast to double gives bit-identical results", "[scalar]") {
  for (const auto& [name, model] : testModels()) {
    INFO(name);
    const State st = randomState(model, 3);
    const auto ref = evaluate(model, st);
    const auto same = evaluate(model.cast<double>(), st);
    const auto back = evaluate(model.cast<LD>().cast<double>(), st);
    REQUIRE(ref.size() == same.size());
    for (size_t k = 0; k < ref.size(); ++k) {
      INFO(ref[k].first);
      CHECK(sameMatrix(same[k].second, ref[k].second));
      CHECK(sameMatrix(back[k].second, ref[k].second));
    }
  }
}

TEST_CASE("Every algorithm in long double agrees with double and is more accurate", "[scalar]") {
  MaxErr err("relative difference long double - double, any algorithm");
  MaxErr rt_d("ABA(RNEA(qdd)) - qdd, double"), rt_ld("ABA(RNEA(qdd)) - qdd, long double");
  for (const auto& [name, model] : testModels()) {
    INFO(name);
    const Model<LD> ld = model.cast<LD>();
    for (unsigned seed = 1; seed <= 3; ++seed) {
      const State st = randomState(model, seed);
      const auto ref = evaluate(model, st);
      const auto res = evaluate(ld, st);
      REQUIRE(ref.size() == res.size());
      for (size_t k = 0; k < ref.size(); ++k) {
        INFO(ref[k].first);
        CHECK(err(test::relErr(values(res[k].second), ref[k].second)) < 1e-11);
      }
      // the round trip is a test of rounding alone: long double's is far below double's
      const double e_d = rt_d(roundTrip(model, st)), e_ld = rt_ld(roundTrip(ld, st));
      CHECK(e_ld < 1e-15);
      CHECK(e_ld < e_d / 16);
    }
  }
}

TEST_CASE("Every algorithm in AutoDiffScalar gives double's values", "[scalar]") {
  MaxErr err("relative difference AutoDiff value - double, any algorithm");
  for (const auto& [name, model] : testModels()) {
    INFO(name);
    const State st = randomState(model, 5);
    const auto ref = evaluate(model, st);
    const auto res = evaluate(model.cast<AD>(), st);
    REQUIRE(ref.size() == res.size());
    for (size_t k = 0; k < ref.size(); ++k) {
      INFO(ref[k].first);
      CHECK(err(test::relErr(values(res[k].second), ref[k].second)) < 1e-12);
    }
  }
}

TEST_CASE("abaDerivatives and forwardDynamicsDerivatives: finite differences, M^-1, every base mode", "[scalar]") {
  MaxErr e_q("d qdd/dq, AD - central differences"), e_v("d qdd/dv, AD - central differences");
  MaxErr e_t("d qdd/dtau, AD - central differences"), e_m("d qdd/dtau - M^-1 (crba)"), e_f("qdd - aba");
  for (const auto& [name, model] : testModels()) {
    INFO(name);
    const Model<AD> model_ad = model.cast<AD>();
    DynamicsDerivativesWorkspace<AD> ws(model_ad);
    const Index nv = model.nv();
    MatrixX<double> Dq(nv, nv), Dv(nv, nv), Dt(nv, nv), Fq, Fv, Ft;
    Data<double> data(model);
    for (unsigned seed = 1; seed <= 2; ++seed) {
      const State st = randomState(model, 20 + seed);
      for (bool laws : {false, true}) {
        INFO((laws ? "forwardDynamicsDerivatives" : "abaDerivatives"));
        if (laws) forwardDynamicsDerivatives(model_ad, ws, st.q, st.v, st.tau, Dq, Dv, Dt);
        else abaDerivatives(model_ad, ws, st.q, st.v, st.tau, Dq, Dv, Dt);
        const VectorX<double> qdd =
            laws ? forwardDynamics(model, data, st.q, st.v, st.tau) : aba(model, data, st.q, st.v, st.tau);
        CHECK(e_f(test::relErr(ws.qdd, qdd)) < 1e-12);
        finiteDifferences(model, st, laws, Fq, Fv, Ft);
        CHECK(e_q(test::relErr(Dq, Fq)) < 1e-6);
        CHECK(e_v(test::relErr(Dv, Fv)) < 1e-6);
        CHECK(e_t(test::relErr(Dt, Ft)) < 1e-6);
        const MatrixX<double> Minv = crba(model, data, st.q).inverse();
        CHECK(e_m(test::relErr(Dt, Minv)) < 1e-9);
      }
    }
  }
}

TEST_CASE("reducedForwardDynamicsDerivatives: finite differences and the full dynamics' derivatives", "[scalar]") {
  MaxErr e_fd("reduced derivatives, AD - central differences");
  MaxErr e_aba("reduced d qdd_a, d vdot_p - rows of abaDerivatives");
  for (const auto& [name, model] : testModels()) {
    INFO(name);
    const Model<AD> model_ad = model.cast<AD>();
    const Partition<double> P(model);
    ReducedDerivativesWorkspace<AD> ws(model_ad, Partition<AD>(model_ad, P.passive()));
    const State st = randomState(model, 31);
    const Index nv = model.nv(), na = P.na(), np = P.np();
    VectorX<double> ta(na), tp(np);
    P.split(st.tau, tp, ta);
    reducedForwardDynamicsDerivatives(model_ad, ws, st.q, st.v, ta, tp);

    // the reduced dynamics are the full ones (aba, no force laws) with τ = [τp; T] merged: the same derivatives, rows
    // and columns partitioned
    DynamicsDerivativesWorkspace<AD> full(model_ad);
    MatrixX<double> Dq(nv, nv), Dv(nv, nv), Dt(nv, nv);
    abaDerivatives(model_ad, full, st.q, st.v, st.tau, Dq, Dv, Dt);
    auto rows = [&](const MatrixX<double>& D, const std::vector<Index>& r, const std::vector<Index>& c) {
      MatrixX<double> out(r.size(), c.size());
      for (size_t i = 0; i < r.size(); ++i)
        for (size_t j = 0; j < c.size(); ++j) out(i, j) = D(r[i], c[j]);
      return out;
    };
    std::vector<Index> all(static_cast<size_t>(nv));
    for (Index k = 0; k < nv; ++k) all[static_cast<size_t>(k)] = k;
    CHECK(e_aba(test::relErr(ws.dqdd_a_dq, rows(Dq, P.active(), all))) < 1e-9);
    CHECK(e_aba(test::relErr(ws.dqdd_a_dv, rows(Dv, P.active(), all))) < 1e-9);
    CHECK(e_aba(test::relErr(ws.dqdd_a_dtau_a, rows(Dt, P.active(), P.active()))) < 1e-9);
    if (np > 0) {
      CHECK(e_aba(test::relErr(ws.dqdd_a_dtau_p, rows(Dt, P.active(), P.passive()))) < 1e-9);
      CHECK(e_aba(test::relErr(ws.dvdot_p_dq, rows(Dq, P.passive(), all))) < 1e-9);
      CHECK(e_aba(test::relErr(ws.dvdot_p_dv, rows(Dv, P.passive(), all))) < 1e-9);
      CHECK(e_aba(test::relErr(ws.dvdot_p_dtau_a, rows(Dt, P.passive(), P.active()))) < 1e-9);
      CHECK(e_aba(test::relErr(ws.dvdot_p_dtau_p, rows(Dt, P.passive(), P.passive()))) < 1e-9);
    }

    // central differences of the double reduced dynamics along q (tangent), v and T
    Data<double> data(model);
    ReducedWorkspace<double> rw(model, P);
    const double h = 1e-6;
    auto at = [&](const VectorX<double>& dq, const VectorX<double>& dv, const VectorX<double>& dt) {
      const VectorX<double> q = integrate(model, st.q, dq), v = st.v + dv;
      reducedOperators(model, data, rw, q, v);
      reducedForwardDynamics(rw, VectorX<double>(ta + dt), tp);
      VectorX<double> x(na + np);
      x << rw.qdd_a, rw.vdot_p;
      return x;
    };
    const VectorX<double> z = VectorX<double>::Zero(nv), za = VectorX<double>::Zero(na);
    MatrixX<double> Fq(na + np, nv), Fv(na + np, nv), Ft(na + np, na), Aq(na + np, nv), Av(na + np, nv), At(na + np, na);
    for (Index k = 0; k < nv; ++k) {
      const VectorX<double> e = VectorX<double>::Unit(nv, k) * h;
      Fq.col(k) = (at(e, z, za) - at(-e, z, za)) / (2 * h);
      Fv.col(k) = (at(z, e, za) - at(z, -e, za)) / (2 * h);
    }
    for (Index k = 0; k < na; ++k) {
      const VectorX<double> e = VectorX<double>::Unit(na, k) * h;
      Ft.col(k) = (at(z, z, e) - at(z, z, -e)) / (2 * h);
    }
    Aq << ws.dqdd_a_dq, ws.dvdot_p_dq;
    Av << ws.dqdd_a_dv, ws.dvdot_p_dv;
    At << ws.dqdd_a_dtau_a, ws.dvdot_p_dtau_a;
    CHECK(e_fd(test::relErr(Aq, Fq)) < 1e-6);
    CHECK(e_fd(test::relErr(Av, Fv)) < 1e-6);
    CHECK(e_fd(test::relErr(At, Ft)) < 1e-6);
    VectorX<double> values_now(na + np);
    values_now << ws.qdd_a, ws.vdot_p;
    CHECK(test::relErr(values_now, at(z, z, za)) < 1e-12);
  }
}

TEST_CASE("derivatives: sizes are checked and named", "[scalar]") {
  const Model<double> model = models::spaceRobot<double>({1});
  const Model<AD> model_ad = model.cast<AD>();
  DynamicsDerivativesWorkspace<AD> ws(model_ad);
  const Index nv = model.nv();
  MatrixX<double> D(nv, nv), bad(nv, nv + 1);
  const VectorX<double> q = neutral(model), v = VectorX<double>::Zero(nv);
  CHECK_THROWS_WITH(abaDerivatives(model_ad, ws, v, v, v, D, D, D), Catch::Contains("nq = " + std::to_string(model.nq())));
  CHECK_THROWS_WITH(abaDerivatives(model_ad, ws, q, v, v, D, bad, D), Catch::Contains("nv × nv"));
  CHECK_NOTHROW(abaDerivatives(model_ad, ws, q, v, v, D, D, D));
}
