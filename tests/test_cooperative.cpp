// Cooperative manipulation: the closed-chain dynamics of grasping frames rigidly holding one object, against the
// dense KKT solve (reference/closed_chain.hpp), the reduced operators (Eq. 48) and physical invariants.
#include <catch2/catch.hpp>

#include "support/random_model.hpp"
#include "unidyn/algorithm/cooperative.hpp"
#include "unidyn/algorithm/energy.hpp"
#include "unidyn/algorithm/impact.hpp"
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

namespace {

// The 2-arm space robot (models/space_robot.hpp) holding a 20 kg object at both end-effectors.
struct SpaceSystem {
  Model<double> model;
  std::unique_ptr<CooperativeSystem<double>> sys;
  SpaceSystem(BaseMode mode, const Vector3<double>& g) {
    models::SpaceRobotOptions o;
    o.arms = 2;
    o.base = mode;
    o.gravity = g;
    if (mode == BaseMode::Flexible) {
      o.base_stiffness = 1e4 * Matrix6<double>::Identity();
      o.base_damping = 10 * Matrix6<double>::Identity();
    }
    model = models::spaceRobot<double>(o);
    const RigidObject<double> obj{20.0, Vector3<double>(0.01, -0.02, 0.03), Vector3<double>(0.5, 0.6, 0.7).asDiagonal()};
    std::vector<Grasp<double>> g2{{model.frameId("arm1_ee"), Transform<double>::translation(Vector3<double>(0, 0, 0.1))},
                                  {model.frameId("arm2_ee"),
                                   Transform<double>::fromPose(expSO3<double>(Vector3<double>(3.14159, 0, 0)),
                                                               Vector3<double>(0, 0, 0.1))}};
    sys = std::make_unique<CooperativeSystem<double>>(model, obj, g2);
  }
};

constexpr BaseMode kSpaceModes[] = {BaseMode::Fixed, BaseMode::Mobile, BaseMode::FreeFloating, BaseMode::FreeFlying,
                                    BaseMode::Flexible};

// Stacked Local Jacobians of the grasp frames (after forwardKinematics).
MatrixX<double> graspJacobian(const CooperativeSystem<double>& sys, const Data<double>& data) {
  const Model<double>& model = sys.robot();
  MatrixX<double> J(6 * sys.grasps(), model.nv());
  Matrix6X<double> Jf(6, model.nv());
  for (Index e = 0; e < sys.grasps(); ++e) {
    frameJacobian(model, data, sys.frames()[static_cast<size_t>(e)], ReferenceFrame::Local, Jf);
    J.middleRows(6 * e, 6) = Jf;
  }
  return J;
}

// The same system with grasps 1..m−1 re-placed so that every grasp puts the object where grasp 0 does at q: a
// closed state (the physics of internal wrenches and momentum needs coincident grasp points).
std::unique_ptr<CooperativeSystem<double>> closedAt(const CooperativeSystem<double>& s, const VectorX<double>& q) {
  const Model<double>& m = s.robot();
  Data<double> d(m);
  forwardKinematics(m, d, q);
  const Transform<double> X_o = s.objectPlacement(d, 0);
  std::vector<Grasp<double>> g{s.grasp(0)};
  for (Index e = 1; e < s.grasps(); ++e) {
    const Frame<double>& fr = m.frame(s.frames()[static_cast<size_t>(e)]);
    g.push_back({s.frames()[static_cast<size_t>(e)], X_o * (fr.placement * d.X_world[fr.body]).inverse()});
  }
  auto out = std::make_unique<CooperativeSystem<double>>(m, s.object(), g);
  for (Index e = 1; e < s.grasps(); ++e) {
    const Transform<double> X = out->objectPlacement(d, e) * X_o.inverse();
    REQUIRE(logSE3(X).norm() < 1e-12);
  }
  return out;
}

}  // namespace

TEST_CASE("the closed-chain solution keeps V̇e = W V̇o and the object's Newton-Euler equation, every base mode") {
  test::RandomTree<double> rt(21);
  for (const BaseMode mode : kSpaceModes)
    for (const double gz : {0.0, -9.81}) {
      CAPTURE(toString(mode), gz);
      SpaceSystem ss(mode, Vector3<double>(0, 0, gz));
      const Model<double>& model = ss.model;
      Data<double> data(model);
      ClosedChainWorkspace<double> ws(*ss.sys);
      const VectorX<double> q = rt.config(model), v = 0.3 * rt.velocity(model), tau = 10 * rt.velocity(model);
      closedChainForwardDynamics(*ss.sys, data, ws, q, v, tau);
      REQUIRE_FALSE(ws.singular);
      // the grasp frames' accelerations from the closed-chain q̈, by forward kinematics (not by the recursion)
      Data<double> fk(model);
      forwardKinematics(model, fk, q, v, ws.qdd);
      for (Index e = 0; e < ss.sys->grasps(); ++e) {
        const Motion<double> Ae = frameAcceleration(model, fk, ss.sys->frames()[static_cast<size_t>(e)], ReferenceFrame::Local);
        CHECK(relErr(Ae.data, ss.sys->objectToGrasp(e).apply(ws.Vdot_o).data) < 1e-9);
      }
      // Mo V̇o + Vo ×* Mo Vo − Mo (0, E_o g) = W^T fe
      const Matrix6<double>& Mo = ss.sys->objectInertia();
      const Motion<double> Vo = ss.sys->objectTwist(fk, 0);
      Vector6<double> g_o;
      g_o << Vector3<double>::Zero(), ss.sys->objectPlacement(fk, 0).E * model.gravity();
      const Vector6<double> lhs = Mo * ws.Vdot_o.data + Vo.crossForce(Force<double>(Vector6<double>(Mo * Vo.data))).data - Mo * g_o;
      CHECK(relErr(lhs, Vector6<double>(ss.sys->graspMatrix().transpose() * ws.fe)) < 1e-9);
      // and the dense KKT solve
      const auto ref = reference::closedChainKkt(*ss.sys, q, v, tau);
      CHECK(relErr(ws.qdd, ref.qdd) < 1e-9);
      CHECK(relErr(ws.fe, ref.fe) < 1e-9);
    }
}

TEST_CASE("robot + object conserve momentum under internal torques (free-floating, no gravity)") {
  test::RandomTree<double> rt(22);
  for (int trial = 0; trial < 4; ++trial) {
    CAPTURE(trial);
    std::unique_ptr<SpaceSystem> ss;
    std::unique_ptr<RandomSystem> rs;
    const CooperativeSystem<double>* sys;
    if (trial < 2) {
      ss = std::make_unique<SpaceSystem>(BaseMode::FreeFloating, Vector3<double>::Zero());
      sys = ss->sys.get();
    } else {
      rs = std::make_unique<RandomSystem>(rt, BaseMode::FreeFloating, trial, false);
      sys = rs->sys.get();
    }
    const Model<double>& model = sys->robot();
    const VectorX<double> q = rt.config(model), v = 0.5 * rt.velocity(model);
    const auto closed = closedAt(*sys, q);
    sys = closed.get();
    Data<double> data(model);
    ClosedChainWorkspace<double> ws(*sys);
    VectorX<double> tau = 20 * rt.velocity(model);
    tau.head(6).setZero();  // joint torques only: no external wrench on the system
    closedChainForwardDynamics(*sys, data, ws, q, v, tau);
    // the rate of the total momentum, Σ X^T (M A + V ×* M V) over the robot's bodies and the object (world
    // coordinates about the world origin), from forward kinematics with the closed-chain q̈
    Data<double> fk(model);
    forwardKinematics(model, fk, q, v, ws.qdd);
    Force<double> rate = Force<double>::Zero();
    double scale = 0;
    for (Index i = 0; i < model.bodies(); ++i) {
      const RigidInertia<double>& I = model.inertia(i);
      const Force<double> f = I * fk.A[i] + biasForce(I, fk.V[i]);
      rate += fk.X_world[i].applyTranspose(f);
      scale = std::max(scale, f.data.cwiseAbs().maxCoeff());
    }
    const RigidInertia<double> Mo = sys->object().spatialInertia();
    const Force<double> fo = Mo * ws.Vdot_o + biasForce(Mo, sys->objectTwist(fk, 0));
    rate += sys->objectPlacement(fk, 0).applyTranspose(fo);
    CHECK(rate.data.cwiseAbs().maxCoeff() < 1e-9 * std::max(1.0, scale));
  }
}

TEST_CASE("an internal wrench J^T f_int leaves q̈ unchanged and shifts fe by exactly f_int") {
  test::RandomTree<double> rt(23);
  for (const BaseMode mode : {BaseMode::Fixed, BaseMode::FreeFloating, BaseMode::Flexible}) {
    CAPTURE(toString(mode));
    SpaceSystem ss(mode, Vector3<double>(0, 0, -9.81));
    const Model<double>& model = ss.model;
    const VectorX<double> q = rt.config(model), v = 0.3 * rt.velocity(model), tau = 10 * rt.velocity(model);
    const auto closed = closedAt(*ss.sys, q);
    const CooperativeSystem<double>& sys = *closed;
    const MatrixX<double>& E = sys.internalWrenchBasis();
    REQUIRE(E.cols() == 6);
    CHECK((sys.graspMatrix().transpose() * E).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(Eigen::FullPivLU<MatrixX<double>>(E).rank() == 6);
    Data<double> data(model), fk(model);
    ClosedChainWorkspace<double> ws(sys), ws2(sys);
    const VectorX<double> f_int = E * (50 * VectorX<double>::Random(6));
    forwardKinematics(model, fk, q);
    const VectorX<double> Jt_f = graspJacobian(sys, fk).transpose() * f_int;
    if (model.baseDofs() == 6) CHECK(Jt_f.head(6).cwiseAbs().maxCoeff() < 1e-10 * f_int.cwiseAbs().maxCoeff());
    closedChainForwardDynamics(sys, data, ws, q, v, tau);
    closedChainForwardDynamics(sys, data, ws2, q, v, VectorX<double>(tau + Jt_f));
    CHECK(relErr(ws2.qdd, ws.qdd) < 1e-12);
    CHECK(relErr(ws2.Vdot_o.data, ws.Vdot_o.data) < 1e-12);
    CHECK(relErr(VectorX<double>(ws2.fe - ws.fe), f_int) < 1e-10);
  }
}

TEST_CASE("closed form: a rigid dumbbell (two bodies welded), pushed and spinning") {
  const double mA = 3, mB = 2, L = 0.5;  // A at x = 0, B at x = L; the centre of mass at x = c
  const double c = mB * L / (mA + mB);
  ModelBuilder<double> b;
  b.setBase("A", RigidInertia<double>::fromMassComInertia(mA, Vector3<double>::Zero(), Vector3<double>(0.1, 0.2, 0.3).asDiagonal()),
            BaseMode::FreeFlying);
  b.addFrame("grip", "A", Transform<double>::Identity(), true);
  const Model<double> model = b.build();
  const CooperativeSystem<double> sys(model, RigidObject<double>{mB, Vector3<double>::Zero(), Vector3<double>(0.05, 0.07, 0.09).asDiagonal()},
                                      {{model.frameId("grip"), Transform<double>::translation(Vector3<double>(L, 0, 0))}});
  Data<double> data(model);
  ClosedChainWorkspace<double> ws(sys);
  const VectorX<double> q = neutral(model);
  SECTION("pushed along the axis through both centres: a = F / (mA + mB), the weld force on B is mB a") {
    const double F = 7;
    VectorX<double> v = VectorX<double>::Zero(6), tau = VectorX<double>::Zero(6);
    tau[3] = F;
    closedChainForwardDynamics(sys, data, ws, q, v, tau);
    const double a = F / (mA + mB);
    Vector6<double> qdd_expected, fe_expected;
    qdd_expected << 0, 0, 0, a, 0, 0;
    fe_expected << 0, 0, 0, mB * a, 0, 0;
    CHECK(relErr(ws.qdd, qdd_expected) < 1e-14);
    CHECK(relErr(ws.fe, fe_expected) < 1e-14);
  }
  SECTION("spinning at ω about the centre of mass: the weld force on B is mB ω² rB, towards the centre") {
    const double w = 3;
    VectorX<double> v(6), tau = VectorX<double>::Zero(6);
    v << 0, 0, w, 0, -c * w, 0;  // A's origin moves at ω × (0 − c)
    closedChainForwardDynamics(sys, data, ws, q, v, tau);
    Vector6<double> fe_expected;
    fe_expected << 0, 0, 0, -mB * w * w * (L - c), 0, 0;
    CHECK(relErr(ws.fe, fe_expected) < 1e-13);
    CHECK(ws.qdd.head(3).norm() < 1e-13);  // ω stays constant
  }
}

namespace {
// A fixed-base 3-link spatial arm with gravity; with a payload, the object welded to the tool frame as a body.
Model<double> chain(const RigidObject<double>* payload, const Transform<double>& grasp) {
  ModelBuilder<double> b;
  const auto I = [](double m) {
    return RigidInertia<double>::fromMassComInertia(m, Vector3<double>(0.05, 0.02, 0.2), Vector3<double>(0.05, 0.06, 0.02).asDiagonal());
  };
  b.setBase("base", I(10), BaseMode::Fixed);
  b.addBody("l1", "base", "j1", Joint<double>::revolute(Vector3<double>::UnitZ()), Transform<double>::Identity(), I(4));
  b.addBody("l2", "l1", "j2", Joint<double>::revolute(Vector3<double>::UnitY()), Transform<double>::translation(Vector3<double>(0, 0, 0.4)), I(3));
  b.addBody("l3", "l2", "j3", Joint<double>::revolute(Vector3<double>(1, 0, 1).normalized()),
            Transform<double>::translation(Vector3<double>(0.1, 0, 0.4)), I(2));
  const Transform<double> tool = Transform<double>::fromPose(expSO3<double>(Vector3<double>(0.3, -0.2, 0.1)), Vector3<double>(0, 0.05, 0.3));
  b.addFrame("tool", "l3", tool, true);
  if (payload)
    b.addBody("payload", "l3", "weld", Joint<double>::fixed(), grasp * tool, payload->spatialInertia());
  b.setGravity(Vector3<double>(0, 0, -9.81));
  return b.build();
}
}  // namespace

TEST_CASE("closed form: one arm grasping is the open chain carrying the object as a payload") {
  const RigidObject<double> obj{2.5, Vector3<double>(0.1, 0.0, -0.05), Vector3<double>(0.02, 0.03, 0.04).asDiagonal()};
  const Transform<double> grasp = Transform<double>::fromPose(expSO3<double>(Vector3<double>(-0.4, 0.5, 0.2)), Vector3<double>(0.0, 0.1, 0.15));
  const Model<double> arm = chain(nullptr, grasp), loaded = chain(&obj, grasp);
  const CooperativeSystem<double> sys(arm, obj, {{arm.frameId("tool"), grasp}});
  Data<double> data(arm), dl(loaded);
  ClosedChainWorkspace<double> ws(sys);
  test::RandomTree<double> rt(24);
  for (int trial = 0; trial < 5; ++trial) {
    const VectorX<double> q = rt.config(arm), v = rt.velocity(arm), tau = 10 * rt.velocity(arm);
    closedChainForwardDynamics(sys, data, ws, q, v, tau);
    aba(loaded, dl, q, v, tau);
    CHECK(relErr(ws.qdd, dl.qdd) < 1e-10);
    forwardKinematics(loaded, dl, q, v, dl.qdd);
    CHECK(relErr(ws.Vdot_o.data, dl.A[loaded.bodyId("payload")].data) < 1e-10);
  }
}

TEST_CASE("singular grasps: a stretched arm and redundant planar grasps give a finite q̈, the flag, no NaN") {
  SECTION("the space robot with both arms stretched (q = 0), fixed base") {
    SpaceSystem ss(BaseMode::Fixed, Vector3<double>(0, 0, -9.81));
    Data<double> data(ss.model);
    ClosedChainWorkspace<double> ws(*ss.sys);
    const VectorX<double> q = neutral(ss.model), v = VectorX<double>::Zero(ss.model.nv());
    VectorX<double> tau = VectorX<double>::LinSpaced(ss.model.nv(), -5, 5);
    closedChainForwardDynamics(*ss.sys, data, ws, q, v, tau);
    CHECK(ws.singular);
    CHECK(ws.rank < 12);
    REQUIRE(ws.qdd.allFinite());
    REQUIRE(ws.fe.allFinite());
    const auto ref = reference::closedChainKkt(*ss.sys, q, v, tau);
    CHECK(relErr(ws.qdd, ref.qdd) < 1e-8);
    CHECK(relErr(ws.fe, ref.fe) < 1e-8);  // both the minimum-norm solution
    ws.settings.on_singular = SingularGrasp::Throw;
    CHECK_THROWS_AS(closedChainForwardDynamics(*ss.sys, data, ws, q, v, tau), ModelError);
  }
  SECTION("two planar 3R arms holding a 6D object: more constraint rows than the arms can move") {
    ModelBuilder<double> b;
    const RigidInertia<double> I = RigidInertia<double>::fromMassComInertia(1, Vector3<double>(0.2, 0, 0), Vector3<double>(0.01, 0.02, 0.02).asDiagonal());
    b.setBase("base", I, BaseMode::Fixed);
    for (int arm = 0; arm < 2; ++arm) {
      const std::string a = "a" + std::to_string(arm);
      b.addBody(a + "l1", "base", a + "j1", Joint<double>::revolute(Vector3<double>::UnitZ()),
                Transform<double>::translation(Vector3<double>(0, arm ? -0.5 : 0.5, 0)), I);
      b.addBody(a + "l2", a + "l1", a + "j2", Joint<double>::revolute(Vector3<double>::UnitZ()),
                Transform<double>::translation(Vector3<double>(0.4, 0, 0)), I);
      b.addBody(a + "l3", a + "l2", a + "j3", Joint<double>::revolute(Vector3<double>::UnitZ()),
                Transform<double>::translation(Vector3<double>(0.4, 0, 0)), I);
      b.addFrame(a + "ee", a + "l3", Transform<double>::translation(Vector3<double>(0.3, 0, 0)), true);
    }
    b.setGravity(Vector3<double>(0, -9.81, 0));  // in the plane of motion
    const Model<double> model = b.build();
    const CooperativeSystem<double> sys(model, RigidObject<double>{2, Vector3<double>::Zero(), Matrix3<double>::Identity() * 0.1},
                                        {{model.frameId("a0ee"), Transform<double>::translation(Vector3<double>(0.1, 0, 0))},
                                         {model.frameId("a1ee"), Transform<double>::translation(Vector3<double>(0.1, 0, 0))}});
    Data<double> data(model);
    ClosedChainWorkspace<double> ws(sys);
    test::RandomTree<double> rt(25);
    const VectorX<double> q = rt.config(model), v = rt.velocity(model), tau = rt.velocity(model);
    closedChainForwardDynamics(sys, data, ws, q, v, tau);
    CHECK(ws.singular);
    REQUIRE(ws.qdd.allFinite());
    REQUIRE(ws.fe.allFinite());
    const auto ref = reference::closedChainKkt(sys, q, v, tau);
    CHECK(relErr(ws.qdd, ref.qdd) < 1e-8);
    CHECK(relErr(ws.Vdot_o.data, ref.Vdot_o) < 1e-8);
    // the out-of-plane rows carry no wrench the minimum-norm solution would need: fe stays in the plane
    for (Index e = 0; e < 2; ++e) {
      CHECK(std::abs(ws.fe[6 * e + 0]) + std::abs(ws.fe[6 * e + 1]) + std::abs(ws.fe[6 * e + 5]) < 1e-9);
    }
  }
}

TEST_CASE("paper 8.1, fixed base: T − Jq^T fe = Ma q̈ + Ca, and V̇e = Jq q̈ + J̇q q̇") {
  SpaceSystem ss(BaseMode::Fixed, Vector3<double>(0, 0, -9.81));
  const Model<double>& model = ss.model;
  Data<double> data(model), d2(model);
  ClosedChainWorkspace<double> ws(*ss.sys);
  test::RandomTree<double> rt(26);
  const VectorX<double> q = rt.config(model), v = 0.3 * rt.velocity(model), tau = 10 * rt.velocity(model);
  closedChainForwardDynamics(*ss.sys, data, ws, q, v, tau);
  const MatrixX<double> Ma = crba(model, d2, q);
  const VectorX<double> Ca = nonLinearEffects(model, d2, q, v);
  forwardKinematics(model, d2, q, v);
  const MatrixX<double> Jq = graspJacobian(*ss.sys, d2);
  CHECK(relErr(VectorX<double>(tau - Jq.transpose() * ws.fe), VectorX<double>(Ma * ws.qdd + Ca)) < 1e-9);
}

TEST_CASE("paper 8.2, free-floating: T − J^T fe = M q̈ + C with the generalized operators, and V̇b by Eq. 26") {
  SpaceSystem ss(BaseMode::FreeFloating, Vector3<double>::Zero());
  const Model<double>& model = ss.model;
  Data<double> data(model), d2(model);
  ClosedChainWorkspace<double> ws(*ss.sys);
  test::RandomTree<double> rt(27);
  const VectorX<double> q = rt.config(model), v = 0.3 * rt.velocity(model);
  VectorX<double> tau = 10 * rt.velocity(model);
  tau.head(6).setZero();  // fb = 0
  closedChainForwardDynamics(*ss.sys, data, ws, q, v, tau);
  ReducedWorkspace<double> rw(model, Partition<double>(model), ss.sys->frames());
  reducedOperators(model, d2, rw, q, v, ReferenceFrame::Local);
  const VectorX<double> T = tau.tail(model.nv() - 6), qdd_a = ws.qdd.tail(model.nv() - 6);
  CHECK(relErr(VectorX<double>(T - rw.J.transpose() * ws.fe), VectorX<double>(rw.M * qdd_a + rw.C)) < 1e-9);
  // V̇b = Mp^{-1}(−Jb^T fe − Cp) − JD q̈, against the closed chain's base rows
  reducedForwardDynamics(rw, T, VectorX<double>::Zero(6), ws.fe);
  CHECK(relErr(rw.qdd_a, qdd_a) < 1e-9);
  CHECK(relErr(rw.vdot_p, VectorX<double>(ws.qdd.head(6))) < 1e-9);
}

TEST_CASE("notes erratum 7: the free-floating closed chain tends to the fixed-base one as the base mass grows") {
  const auto build = [](BaseMode mode, double base_mass) {
    ModelBuilder<double> b;
    b.setBase("base", RigidInertia<double>::fromMassComInertia(base_mass, Vector3<double>::Zero(), base_mass * Matrix3<double>::Identity()), mode);
    const Vector3<double> axes[] = {Vector3<double>::UnitZ(), Vector3<double>::UnitY(), Vector3<double>::UnitX()};
    for (int arm = 0; arm < 2; ++arm) {
      std::string parent = "base";
      for (int k = 0; k < 6; ++k) {
        const std::string name = "a" + std::to_string(arm) + "l" + std::to_string(k);
        b.addBody(name, parent, name + "j", Joint<double>::revolute(axes[k % 3]),
                  Transform<double>::translation(k == 0 ? Vector3<double>(0, arm ? -0.5 : 0.5, 0) : Vector3<double>(0.05, 0.02, 0.3)),
                  RigidInertia<double>::fromMassComInertia(2, Vector3<double>(0.01, 0, 0.15), Vector3<double>(0.02, 0.021, 0.005).asDiagonal()));
        parent = name;
      }
      b.addFrame("ee" + std::to_string(arm), parent, Transform<double>::translation(Vector3<double>(0, 0, 0.1)), true);
    }
    return b.build();
  };
  const RigidObject<double> obj{3, Vector3<double>::Zero(), 0.1 * Matrix3<double>::Identity()};
  const Model<double> fixed = build(BaseMode::Fixed, 1);
  const CooperativeSystem<double> sf(fixed, obj, {{fixed.frameId("ee0"), Transform<double>()}, {fixed.frameId("ee1"), Transform<double>()}});
  test::RandomTree<double> rt(28);
  const VectorX<double> q = rt.config(fixed), v = 0.3 * rt.velocity(fixed), tau = rt.velocity(fixed);
  Data<double> df(fixed);
  ClosedChainWorkspace<double> wf(sf);
  closedChainForwardDynamics(sf, df, wf, q, v, tau);
  double previous = 1;
  for (const double mass : {1e4, 1e6, 1e8}) {
    CAPTURE(mass);
    const Model<double> free = build(BaseMode::FreeFloating, mass);
    const CooperativeSystem<double> s(free, obj, {{free.frameId("ee0"), Transform<double>()}, {free.frameId("ee1"), Transform<double>()}});
    VectorX<double> qf = neutral(free), vf = VectorX<double>::Zero(free.nv()), tf = VectorX<double>::Zero(free.nv());
    qf.tail(fixed.nq()) = q;
    vf.tail(fixed.nv()) = v;
    tf.tail(fixed.nv()) = tau;
    Data<double> d(free);
    ClosedChainWorkspace<double> w(s);
    closedChainForwardDynamics(s, d, w, qf, vf, tf);
    const double err = std::max(relErr(VectorX<double>(w.qdd.tail(fixed.nv())), wf.qdd), relErr(w.fe, wf.fe));
    CHECK(err < 1e3 / mass);
    CHECK(err < previous);
    previous = err;
  }
}

TEST_CASE("passive elastic and free joints (flexible and underactuated arms) in the closed chain; G = M^{-1} J^T") {
  ModelBuilder<double> b;
  b.setBase("base", RigidInertia<double>::fromMassComInertia(40, Vector3<double>::Zero(), 5 * Matrix3<double>::Identity()),
            BaseMode::FreeFloating);
  const Vector3<double> axes[] = {Vector3<double>::UnitZ(), Vector3<double>::UnitY(), Vector3<double>::UnitX()};
  for (int arm = 0; arm < 2; ++arm) {
    std::string parent = "base";
    for (int k = 0; k < 7; ++k) {
      const std::string name = "a" + std::to_string(arm) + "l" + std::to_string(k);
      b.addBody(name, parent, name + "j", Joint<double>::revolute(axes[k % 3]),
                Transform<double>::translation(k == 0 ? Vector3<double>(0, arm ? -0.5 : 0.5, 0) : Vector3<double>(0.03, 0.02, 0.3)),
                RigidInertia<double>::fromMassComInertia(2, Vector3<double>(0.01, 0, 0.15), Vector3<double>(0.02, 0.021, 0.005).asDiagonal()));
      parent = name;
    }
    b.addFrame("ee" + std::to_string(arm), parent, Transform<double>::translation(Vector3<double>(0, 0, 0.1)), true);
  }
  b.setForceLaw("a0l3j", ForceLaw::SpringDamper, 50.0, 0.5);  // a flexible link: an elastic passive joint
  b.setForceLaw("a1l5j", ForceLaw::Free);                      // an underactuated arm: a free passive joint
  b.setGravity(Vector3<double>(0, 0, -9.81));
  const Model<double> model = b.build();
  const CooperativeSystem<double> sys(model, RigidObject<double>{3, Vector3<double>(0.02, 0, 0), 0.1 * Matrix3<double>::Identity()},
                                      {{model.frameId("ee0"), Transform<double>::translation(Vector3<double>(0, 0, 0.05))},
                                       {model.frameId("ee1"), Transform<double>()}});
  test::RandomTree<double> rt(29);
  Data<double> data(model), d2(model);
  ClosedChainWorkspace<double> ws(sys);
  for (int trial = 0; trial < 3; ++trial) {
    const VectorX<double> q = rt.config(model), v = rt.velocity(model), tau = 5 * rt.velocity(model);
    closedChainForwardDynamics(sys, data, ws, q, v, tau);
    REQUIRE_FALSE(ws.singular);
    const auto ref = reference::closedChainKkt(sys, q, v, tau);
    CHECK(relErr(ws.qdd, ref.qdd) < 1e-9);
    CHECK(relErr(ws.fe, ref.fe) < 1e-9);
    // G from the H sweep against the dense M^{-1} J^T, and the one-sweep response against G fe
    const MatrixX<double> M = crba(model, d2, q);
    forwardKinematics(model, d2, q);
    const MatrixX<double> MinvJt = M.llt().solve(graspJacobian(sys, d2).transpose());
    CHECK(relErr(ws.G, MinvJt) < 1e-9);
    const VectorX<double> G_fe = ws.G * ws.fe;
    CHECK(relErr(VectorX<double>(-graspWrenchResponse(sys, data, ws, ws.fe)), G_fe) < 1e-9);
  }
}

// ---- the plastic weld impact between two frames of one model (algorithm/impact.hpp) ---------------------------

namespace {

// The capture scene: a free-floating base, a 7R arm from it ending in the frame "hand", and an object on a free
// joint from the base (so it moves freely until the weld) with the frame "handle". Parameters from the seed, so two
// calls with one seed differ only in gravity.
Model<double> captureScene(unsigned seed, bool gravity) {
  test::RandomTree<double> rt(seed);
  ModelBuilder<double> b;
  b.setBase("base", rt.inertia(50, 200), BaseMode::FreeFloating);
  std::string parent = "base";
  for (int k = 1; k <= 7; ++k) {
    const std::string name = "link" + std::to_string(k);
    b.addBody(name, parent, "joint" + std::to_string(k),
              Joint<double>::revolute(k % 2 ? Vector3<double>::UnitZ() : Vector3<double>::UnitY()), rt.transform(0.4),
              rt.inertia(1, 10));
    parent = name;
  }
  b.addFrame("hand", "link7", rt.transform(0.1), true);
  b.addBody("object", "base", "object_joint", Joint<double>::free(), rt.transform(1.5), rt.inertia(5, 30));
  b.addFrame("handle", "object", rt.transform(0.2));
  if (gravity) b.setGravity(Vector3<double>(0, 0, -9.81));
  return b.build();
}

// World → frame f (after forwardKinematics).
Transform<double> framePose(const Model<double>& model, const Data<double>& data, Index f) {
  return model.frame(f).placement * data.X_world[model.frame(f).body];
}

// The ModelError message of call(), or a marker that none was thrown.
template <typename F>
std::string modelErrorOf(F&& call) {
  try {
    call();
  } catch (const ModelError& e) {
    return e.what();
  }
  return "(no ModelError)";
}

}  // namespace

TEST_CASE("weld impact, closed form: two free bodies welded at one point move with the momentum-conserving twist") {
  test::RandomTree<double> rt(41);
  double worst_twist = 0, worst_energy = 0, worst_impulse = 0, worst_residual = 0;
  for (int trial = 0; trial < 4; ++trial) {
    CAPTURE(trial);
    const RigidInertia<double> I1 = rt.inertia(5, 20), I2 = rt.inertia(1, 5);
    const Transform<double> X_T = rt.transform(1.0), Pa = rt.transform(0.3);
    const Transform<double> turn = Transform<double>::rotation(rt.rotation());
    const auto build = [&](const Transform<double>& Pb) {
      ModelBuilder<double> b;
      b.setBase("one", I1, BaseMode::FreeFloating);
      b.addBody("two", "one", "two_joint", Joint<double>::free(), X_T, I2);
      b.addFrame("a", "one", Pa);
      b.addFrame("b", "two", Pb);
      return b.build();
    };
    const Model<double> probe = build(Transform<double>());
    const VectorX<double> q = rt.config(probe);
    Data<double> d0(probe);
    forwardKinematics(probe, d0, q);
    // frame b at frame a's origin, its axes turned: X_wb = turn X_wa, so Pb = turn Pa X_w1 X_w2⁻¹
    const Model<double> model = build(turn * (Pa * d0.X_world[0]) * d0.X_world[1].inverse());
    const Index a = model.frameId("a"), b = model.frameId("b");
    Data<double> data(model);
    WeldImpactWorkspace<double> ws(model);
    forwardKinematics(model, data, q);
    REQUIRE((framePose(model, data, b).r - framePose(model, data, a).r).norm() < 1e-14);

    VectorX<double> v = 2 * rt.velocity(model);
    forwardKinematics(model, data, q, v);
    // world coordinates about the world origin: twists X⁻¹ V, inertias Xᵀ I X; V = (I1 + I2)⁻¹ (I1 V1 + I2 V2)
    const Transform<double> X1 = data.X_world[0], X2 = data.X_world[1];
    const Matrix6<double> I1w = I1.transformedBack(X1).toMatrix(), I2w = I2.transformedBack(X2).toMatrix();
    const Vector6<double> V1 = X1.applyInverse(data.V[0]).data, V2 = X2.applyInverse(data.V[1]).data;
    const Vector6<double> V = (I1w + I2w).ldlt().solve(I1w * V1 + I2w * V2);
    const double T_before = 0.5 * (V1.dot(I1w * V1) + V2.dot(I2w * V2)), T_after = 0.5 * V.dot((I1w + I2w) * V);
    const Motion<double> body1_before = data.V[0], body2_before = data.V[1];

    weldImpact(model, data, ws, q, v, a, b);
    forwardKinematics(model, data, q, v);
    const double e1 = relErr(X1.applyInverse(data.V[0]).data, V), e2 = relErr(X2.applyInverse(data.V[1]).data, V);
    CHECK(e1 < 1e-12);
    CHECK(e2 < 1e-12);
    const double e_energy = std::abs(ws.energy_lost - (T_before - T_after)) / T_before;
    CHECK(ws.energy_lost > 0);
    CHECK(e_energy < 1e-12);
    // the impulse: λ on body two at frame b, −X_abᵀ λ on body one at frame a (the free joint carries nothing)
    const Force<double> lambda(ws.impulse);
    const Vector6<double> dp2 = (I2 * (data.V[1] - body2_before)).data, dp1 = (I1 * (data.V[0] - body1_before)).data;
    const double e_imp2 = relErr(dp2, model.frame(b).placement.applyTranspose(lambda).data);
    const double e_imp1 = relErr(dp1, model.frame(a).placement.applyTranspose(-ws.X_ab.applyTranspose(lambda)).data);
    CHECK(e_imp1 < 1e-12);
    CHECK(e_imp2 < 1e-12);
    CHECK(ws.residual < 1e-12 * std::max(1.0, V.cwiseAbs().maxCoeff()));
    worst_twist = std::max({worst_twist, e1, e2});
    worst_energy = std::max(worst_energy, e_energy);
    worst_impulse = std::max({worst_impulse, e_imp1, e_imp2});
    worst_residual = std::max(worst_residual, ws.residual);
  }
  WARN("closed form: twist " << worst_twist << ", energy lost " << worst_energy << " (relative to T-), impulse "
                             << worst_impulse << ", |G v+| " << worst_residual);
}

TEST_CASE("weld impact, capture: a free-floating 7R arm's hand welds to a free object; momentum kept, G v+ = 0") {
  const Model<double> model = captureScene(43, false), heavy = captureScene(43, true);
  REQUIRE(heavy.gravity().norm() > 0);
  const Index hand = model.frameId("hand"), handle = model.frameId("handle");
  const Index nv = model.nv();
  REQUIRE(nv == 6 + 7 + 6);
  Data<double> data(model), dg(heavy), fk(model);
  WeldImpactWorkspace<double> ws(model), wg(heavy);
  test::RandomTree<double> rt(44);
  double worst_momentum = 0, worst_residual = 0, worst_gap = 0, worst_energy = 0, worst_ortho = 0, worst_repeat = 0,
         worst_gravity = 0, least_loss = 1;
  for (int trial = 0; trial < 6; ++trial) {
    CAPTURE(trial);
    const VectorX<double> q = rt.config(model), v0 = 2 * rt.velocity(model);
    forwardKinematics(model, fk, q, v0);
    const Vector6<double> h0 = spatialMomentum(model, fk).data;
    const double T0 = kineticEnergy(model, fk);
    const Transform<double> X_ab = framePose(model, fk, handle) * framePose(model, fk, hand).inverse();
    const auto gapOf = [&](const Data<double>& d) {  // twist of b minus a's carried rigidly to b
      return Vector6<double>((frameVelocity(model, d, handle, ReferenceFrame::Local) -
                              X_ab.apply(frameVelocity(model, d, hand, ReferenceFrame::Local))).data);
    };
    const double gap0 = gapOf(fk).cwiseAbs().maxCoeff();

    VectorX<double> v = v0;
    weldImpact(model, data, ws, q, v, hand, handle);
    forwardKinematics(model, fk, q, v);
    const Vector6<double> h1 = spatialMomentum(model, fk).data;
    const double T1 = kineticEnergy(model, fk);

    // total spatial momentum (world): the weld impulse is internal
    const double e_mom = relErr(h1, h0);
    CHECK(e_mom < 1e-12);
    // G v+ = 0, by the workspace's G and independently by the frame twists, relative to the gap before
    const double e_res = ws.residual / gap0, e_gap = gapOf(fk).cwiseAbs().maxCoeff() / gap0;
    CHECK(e_res < 1e-12);
    CHECK(e_gap < 1e-12);
    // the kinetic energy drops, by energy_lost
    CHECK(T1 < T0);
    const double e_energy = std::abs((T0 - T1) - ws.energy_lost) / T0;
    CHECK(e_energy < 1e-12);
    // M-orthogonality: M (v+ − v−) is orthogonal to every velocity the weld allows (the null space of G, here built
    // from the frame Jacobians anew); per kernel vector n the cosine |nᵀ M Δv| / (|n| |M Δv|)
    const MatrixX<double> M = crba(model, fk, q);
    forwardKinematics(model, fk, q);
    Matrix6X<double> Ja(6, nv), Jb(6, nv);
    frameJacobian(model, fk, hand, ReferenceFrame::Local, Ja);
    frameJacobian(model, fk, handle, ReferenceFrame::Local, Jb);
    const MatrixX<double> G = Jb - X_ab.toMatrix() * Ja;
    const MatrixX<double> N = Eigen::FullPivLU<MatrixX<double>>(G).kernel();
    REQUIRE(N.cols() == nv - 6);
    const VectorX<double> Mdv = M * (v - v0);
    double e_ortho = 0;
    for (Index k = 0; k < N.cols(); ++k)
      e_ortho = std::max(e_ortho, std::abs(N.col(k).dot(Mdv)) / (N.col(k).norm() * Mdv.norm()));
    CHECK(e_ortho < 1e-12);
    // welding again changes nothing
    VectorX<double> v2 = v;
    weldImpact(model, data, ws, q, v2, hand, handle);
    const double e_repeat = relErr(v2, v);
    CHECK(e_repeat < 1e-12);
    CHECK(ws.energy_lost < 1e-12 * T0);
    // gravity plays no part in an impulse
    VectorX<double> vg = v0;
    weldImpact(heavy, dg, wg, q, vg, hand, handle);
    const double e_gravity = relErr(vg, v);
    CHECK(e_gravity <= 1e-15);
    worst_momentum = std::max(worst_momentum, e_mom);
    worst_residual = std::max(worst_residual, e_res);
    worst_gap = std::max(worst_gap, e_gap);
    worst_energy = std::max(worst_energy, e_energy);
    worst_ortho = std::max(worst_ortho, e_ortho);
    worst_repeat = std::max(worst_repeat, e_repeat);
    worst_gravity = std::max(worst_gravity, e_gravity);
    least_loss = std::min(least_loss, (T0 - T1) / T0);
  }
  WARN("capture: momentum " << worst_momentum << ", |G v+|/|G v-| " << worst_residual << " (twists " << worst_gap
                            << "), energy " << worst_energy << ", M-orthogonality " << worst_ortho << ", repeat "
                            << worst_repeat << ", gravity " << worst_gravity << "; least relative loss " << least_loss);
}

TEST_CASE("weld impact, errors: one body, frame out of range, wrong sizes, another model's workspace, no relative motion") {
  using Catch::Matchers::Contains;
  const Model<double> model = captureScene(43, false);
  Data<double> data(model);
  WeldImpactWorkspace<double> ws(model);
  test::RandomTree<double> rt(45);
  const VectorX<double> q = rt.config(model), v0 = rt.velocity(model);
  VectorX<double> v = v0;
  const Index hand = model.frameId("hand"), handle = model.frameId("handle"), link7 = model.frameId("link7");
  CHECK_THAT(modelErrorOf([&] { weldImpact(model, data, ws, q, v, link7, hand); }),
             Contains("frames 'link7' and 'hand' are on the same body 'link7'"));
  CHECK_THAT(modelErrorOf([&] { weldImpact(model, data, ws, q, v, hand, model.frames()); }),
             Contains("frame index " + std::to_string(model.frames()) + " is out of range (the model has " +
                      std::to_string(model.frames()) + " frames)"));
  CHECK_THAT(modelErrorOf([&] { weldImpact(model, data, ws, q, v, Index(-1), handle); }),
             Contains("frame index -1 is out of range"));
  CHECK_THAT(modelErrorOf([&] { weldImpact(model, data, ws, VectorX<double>(q.head(model.nq() - 1)), v, hand, handle); }),
             Contains("q has " + std::to_string(model.nq() - 1) + " entries") &&
                 Contains("nq = " + std::to_string(model.nq())));
  VectorX<double> v_long(model.nv() + 1);
  v_long.setZero();
  CHECK_THAT(modelErrorOf([&] { weldImpact(model, data, ws, q, v_long, hand, handle); }),
             Contains("v " + std::to_string(model.nv() + 1)) && Contains("nv = " + std::to_string(model.nv())));
  const Model<double> other = rt.tree(BaseMode::FreeFloating, 3);
  WeldImpactWorkspace<double> ws_other(other);
  CHECK_THAT(modelErrorOf([&] { weldImpact(model, data, ws_other, q, v, hand, handle); }),
             Contains("workspace was made for nv = " + std::to_string(other.nv())));
  CHECK(v == v0);  // refused calls leave v alone

  // a fixed base and one revolute link: the link can only turn about its axis relative to the base, so no weld
  // impulse is determined in the other five directions
  ModelBuilder<double> b;
  b.setBase("ground", rt.inertia(), BaseMode::Fixed);
  b.addBody("wheel", "ground", "axle", Joint<double>::revolute(Vector3<double>::UnitZ()), rt.transform(), rt.inertia());
  b.addFrame("rim", "wheel", rt.transform(0.2));
  const Model<double> wheel = b.build();
  Data<double> dw(wheel);
  WeldImpactWorkspace<double> ww(wheel);
  VectorX<double> qw = neutral(wheel), vw = VectorX<double>::Ones(1);
  CHECK_THAT(modelErrorOf([&] { weldImpact(wheel, dw, ww, qw, vw, wheel.frameId("ground"), wheel.frameId("rim")); }),
             Contains("frames 'ground' and 'rim' cannot move relative to each other"));
}
