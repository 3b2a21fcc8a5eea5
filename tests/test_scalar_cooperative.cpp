// The cooperative (closed-chain) algorithms in long double and in Eigen's AutoDiffScalar against double: every
// public one, on the flexible dual-arm space robot holding an object, q a little off the closed chain. Apart from
// test_scalar.cpp (the tree algorithms) so that the two, the build's dearest files, compile in parallel.
#include <catch2/catch.hpp>

#include <string>
#include <utility>
#include <vector>

#include "support/scalar_test.hpp"
#include "unidyn/algorithm/cooperative.hpp"

using namespace unidyn;

namespace {

using test::AD;
using test::flexibleSpaceRobot;
using test::LD;
using test::MaxErr;
using test::randomState;
using test::State;
using test::values;

struct CooperativeCase {
  Model<double> model = flexibleSpaceRobot();
  RigidObject<double> object{20.0, Vector3<double>(0.05, -0.02, 0.03), Vector3<double>(0.5, 0.6, 0.7).asDiagonal()};
  std::vector<Grasp<double>> grasps;
  State st;                        // q (off the closed chain), v, τ (the command), q̈ (a desired one)
  VectorX<double> tau_p, c_int;    // passive command (np); coefficients of the internal-wrench basis
  Motion<double> Vdot_o = Motion<double>(Vector3<double>(0.3, -0.2, 0.5), Vector3<double>(-0.4, 0.1, 0.2));
  CooperativeCase() {
    st = randomState(model, 41);
    const std::vector<Index> frames{model.frameId("arm1_ee"), model.frameId("arm2_ee")};
    Data<double> data(model);
    forwardKinematics(model, data, st.q);
    const Transform<double> X_o =
        Transform<double>::fromPose(expSO3<double>(Vector3<double>(0.3, -0.2, 0.1)), Vector3<double>(0.02, 0.01, 0.1)) *
        framePlacement(model, data, frames[0]);
    for (const Index f : frames) grasps.push_back({f, X_o * framePlacement(model, data, f).inverse()});
    test::RandomTree<double> r(42);
    st.q = integrate(model, st.q, VectorX<double>(0.02 * r.velocity(model)));
    st.v *= 0.3;
    tau_p = 10.0 * r.velocity(model).head(Partition<double>(model).np());
    c_int = 20.0 * VectorX<double>::Random(6 * (static_cast<Index>(grasps.size()) - 1));
  }
};

// Every public cooperative algorithm's result at one state, in scalar S, named (as evaluate): the system itself,
// closed-chain forward dynamics (Baumgarte gains on), the grasp inverse inertia and wrench response, cooperative
// inverse dynamics (with and without a desired q̈) and the wrench split, the grasp errors and both projections.
template <typename S>
std::vector<std::pair<std::string, MatrixX<S>>> evaluateCooperative(const Model<S>& model, const CooperativeCase& c) {
  const RigidObject<S> object{S(c.object.mass), c.object.com.cast<S>(), c.object.inertia.cast<S>()};
  std::vector<Grasp<S>> grasps;
  for (const Grasp<double>& g : c.grasps) grasps.push_back({g.frame, g.placement.cast<S>()});
  const CooperativeSystem<S> sys(model, object, grasps);
  const VectorX<S> q = c.st.q.cast<S>(), v = c.st.v.cast<S>(), tau = c.st.tau.cast<S>();
  Data<S> data(model);
  std::vector<std::pair<std::string, MatrixX<S>>> out;
  auto put = [&](const char* name, const auto& x) { out.emplace_back(name, MatrixX<S>(x)); };
  auto put1 = [&](const char* name, const S& x) { out.emplace_back(name, MatrixX<S>::Constant(1, 1, x)); };
  put("grasp matrix W", sys.graspMatrix());
  put("W Mo^-1 W^T", sys.objectInverseInertiaAtGrasps());
  put("internal wrench basis", sys.internalWrenchBasis());

  ClosedChainWorkspace<S> ws(sys);
  ws.settings.kp = S(100);
  ws.settings.kd = S(20);
  put("closedChainForwardDynamics qdd", closedChainForwardDynamics(sys, data, ws, q, v, tau));
  put("closedChainForwardDynamics Vdot_o", ws.Vdot_o.data);
  put("closedChainForwardDynamics fe", ws.fe);
  put("closedChainForwardDynamics pose errors", ws.pos_error);
  put("closedChainForwardDynamics twist errors", ws.vel_error);
  put1("closedChainForwardDynamics condition", ws.condition);
  put("graspInverseInertia H", graspInverseInertia(sys, data, ws));
  put("graspInverseInertia G = M^-1 J^T", ws.G);
  put("graspWrenchResponse", graspWrenchResponse(sys, data, ws, ws.fe));

  CooperativeInverseWorkspace<S> iw(sys);
  const VectorX<S> f_int = sys.internalWrenchBasis() * c.c_int.cast<S>(), tau_p = c.tau_p.cast<S>();
  const Motion<S> Vdot_o = c.Vdot_o.cast<S>();
  cooperativeInverseDynamics(sys, data, iw, q, v, Vdot_o, f_int, tau_p);
  put("cooperativeInverseDynamics T", iw.T);
  put("cooperativeInverseDynamics T_hat", iw.T_hat);
  put("cooperativeInverseDynamics fe", iw.fe);
  put("cooperativeInverseDynamics fe_load", iw.fe_load);
  put("cooperativeInverseDynamics fo", iw.fo);
  put("cooperativeInverseDynamics qdd", iw.qdd);
  put("cooperativeInverseDynamics tau_cmd", iw.tau_cmd);
  VectorX<S> load(6 * sys.grasps()), internal(6 * sys.grasps());
  splitGraspWrenches(sys, iw, ws.fe, load, internal);
  put("splitGraspWrenches load", load);
  put("splitGraspWrenches internal", internal);
  const VectorX<S> qdd_des = c.st.qdd.tail(iw.na).template cast<S>();
  cooperativeInverseDynamics(sys, data, iw, q, v, Vdot_o, f_int, tau_p, qdd_des);
  put("cooperativeInverseDynamics with qdd_des: T", iw.T);
  put("cooperativeInverseDynamics with qdd_des: qdd", iw.qdd);

  GraspConstraintWorkspace<S> cw(sys);
  graspErrors(sys, data, cw, q, v);
  put("graspErrors pose", cw.pos_error);
  put("graspErrors twist", cw.vel_error);
  S position(0), rotation(0);
  put1("largestGraspPoseMismatch", largestGraspPoseMismatch(cw, &position, &rotation));
  put1("largestGraspPoseMismatch position", position);
  put1("largestGraspPoseMismatch rotation", rotation);
  VectorX<S> q_proj = q, v_proj = v;
  put1("projectConfiguration converged", S(projectConfiguration(sys, data, cw, q_proj).converged ? 1 : 0));
  put("projectConfiguration q", q_proj);
  projectVelocity(sys, data, cw, q_proj, v_proj);
  put("projectVelocity v", v_proj);
  put("projectVelocity constraint Jacobian G", cw.G);
  put("projectVelocity M + Jo^T Mo Jo", cw.M);
  return out;
}

}  // namespace

TEST_CASE("Cooperative algorithms in long double and AutoDiffScalar give double's values", "[scalar][cooperative]") {
  MaxErr e_ld("relative difference long double - double, cooperative");
  MaxErr e_ad("relative difference AutoDiff value - double, cooperative");
  const CooperativeCase c;
  const Model<LD> model_ld = c.model.cast<LD>();
  const Model<AD> model_ad = c.model.cast<AD>();
  const auto ref = evaluateCooperative(c.model, c);
  const auto ld = evaluateCooperative(model_ld, c);
  const auto ad = evaluateCooperative(model_ad, c);
  REQUIRE(ref.size() == ld.size());
  REQUIRE(ref.size() == ad.size());
  for (size_t k = 0; k < ref.size(); ++k) {
    INFO(ref[k].first);
    CHECK(e_ld(test::relErr(values(ld[k].second), ref[k].second)) < 1e-11);
    CHECK(e_ad(test::relErr(values(ad[k].second), ref[k].second)) < 1e-12);
  }
}
