// Cooperative manipulation: the closed-chain dynamics of grasping frames rigidly holding one object, against the
// dense KKT solve (reference/closed_chain.hpp), the reduced operators (Eq. 48) and physical invariants.
#include <catch2/catch.hpp>

#include "support/random_model.hpp"
#include "unidyn/algorithm/cooperative.hpp"
#include "unidyn/algorithm/reduced.hpp"
#include "unidyn/models/space_robot.hpp"
#include "unidyn/reference/closed_chain.hpp"

using namespace unidyn;
using unidyn::test::relErr;

namespace {

RigidObject<double> randomObject(test::RandomTree<double>& rt) {
  const RigidInertia<double> I = rt.inertia(1.0, 20.0);
  return RigidObject<double>{I.mass, I.com(), I.inertiaAboutCom()};
}

// A random tree with `grasps` grasping leaves (the first end-effectors), random placements.
struct RandomSystem {
  Model<double> model;
  std::unique_ptr<CooperativeSystem<double>> sys;
  RandomSystem(test::RandomTree<double>& rt, BaseMode mode, int grasps, bool gravity) {
    for (int attempt = 0;; ++attempt) {
      model = rt.tree(mode, 10 + 2 * grasps, grasps, gravity);
      if (static_cast<int>(model.endEffectors().size()) >= grasps) break;
    }
    std::vector<Grasp<double>> g;
    for (int e = 0; e < grasps; ++e) g.push_back({model.endEffectors()[static_cast<size_t>(e)], rt.transform()});
    sys = std::make_unique<CooperativeSystem<double>>(model, randomObject(rt), g);
  }
};

}  // namespace

TEST_CASE("closed-chain forward dynamics equals the dense KKT solve: random trees, 2-4 grasps, every base mode") {
  test::RandomTree<double> rt(11);
  int singular = 0, regular = 0;
  for (const BaseMode mode : test::kBaseModes)
    for (int grasps = 2; grasps <= 4; ++grasps)
      for (int trial = 0; trial < 3; ++trial) {
        CAPTURE(toString(mode), grasps, trial);
        RandomSystem rs(rt, mode, grasps, trial != 1);
        const Model<double>& model = rs.model;
        Data<double> data(model);
        ClosedChainWorkspace<double> ws(*rs.sys);
        const VectorX<double> q = rt.config(model), v = rt.velocity(model), tau = rt.velocity(model);
        closedChainForwardDynamics(*rs.sys, data, ws, q, v, tau);
        const auto ref = reference::closedChainKkt(*rs.sys, q, v, tau);
        REQUIRE(ws.qdd.allFinite());
        CHECK(relErr(ws.qdd, ref.qdd) < 1e-9);
        CHECK(relErr(ws.Vdot_o.data, ref.Vdot_o) < 1e-9);
        if (ws.singular) {
          ++singular;
        } else {
          ++regular;
          CHECK(relErr(ws.fe, ref.fe) < 1e-8);
        }
      }
  CHECK(regular > 0);
  WARN("singular " << singular << ", regular " << regular);
}

TEST_CASE("H by recursion is J M^{-1} J^T + Jb Mp^{-1} Jb^T of the reduced operators (Eq. 48)") {
  test::RandomTree<double> rt(5);
  for (const BaseMode mode : test::kBaseModes) {
    CAPTURE(toString(mode));
    RandomSystem rs(rt, mode, 3, true);
    const Model<double>& model = rs.model;
    Data<double> data(model);
    ClosedChainWorkspace<double> ws(*rs.sys);
    const VectorX<double> q = rt.config(model), v = rt.velocity(model), tau = rt.velocity(model);
    closedChainForwardDynamics(*rs.sys, data, ws, q, v, tau);
    Data<double> data2(model);
    ReducedWorkspace<double> rw(model, Partition<double>(model), rs.sys->frames());
    reducedInertia(model, data2, rw, q, ReferenceFrame::Local);
    operationalSpaceInverseInertia(rw);
    CHECK(relErr(ws.H, rw.H) < 1e-9);
  }
}
