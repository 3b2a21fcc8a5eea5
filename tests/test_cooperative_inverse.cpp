// Cooperative inverse dynamics (cooperative/inverse_dynamics.hpp) and the grasp constraints for integration
// (cooperative/constraints.hpp): round trips through closedChainForwardDynamics, the internal wrench, unit
// invariance of the load distribution (and the Moore–Penrose split's lack of it), projection onto the constraint
// manifold and Baumgarte stabilisation.
#include <catch2/catch.hpp>

#include <memory>
#include <string>
#include <tuple>

#include <Eigen/LU>

#include "support/random_model.hpp"
#include "unidyn/algorithm/cooperative.hpp"
#include "unidyn/models/space_robot.hpp"

using namespace unidyn;
using unidyn::test::relErr;

namespace {

// Grasps that close at q: grasp 0 at placement0, every other one where grasp 0's object puts it
// (placement_e = X_object X_frame_e^{-1}, so that object pose = frame pose · placement for every grasp).
std::vector<Grasp<double>> closedGrasps(const Model<double>& model, const VectorX<double>& q,
                                        const std::vector<Index>& frames, const Transform<double>& placement0) {
  Data<double> data(model);
  forwardKinematics(model, data, q);
  const Transform<double> X_o = placement0 * framePlacement(model, data, frames[0]);
  std::vector<Grasp<double>> g{{frames[0], placement0}};
  for (size_t e = 1; e < frames.size(); ++e) g.push_back({frames[e], X_o * framePlacement(model, data, frames[e]).inverse()});
  return g;
}

// The same model in other length units: lengths × L, rotational inertias × L², gravity × L (masses, angles and
// time unchanged; so forces scale by L and moments by L² in the new units).
Transform<double> scaled(const Transform<double>& X, double L) { return Transform<double>(X.E, Vector3<double>(L * X.r)); }
RigidInertia<double> scaled(const RigidInertia<double>& I, double L) {
  return RigidInertia<double>::fromMassComInertia(I.mass, Vector3<double>(L * I.com()),
                                                  Matrix3<double>(L * L * I.inertiaAboutCom()));
}
// spring: a joint made passive, spring–damper (K = 50, D = 0.5), if not empty.
Model<double> scaledModel(const Model<double>& m, double L, const std::string& spring = "") {
  ModelBuilder<double> b;
  b.setBase(m.bodyName(0), scaled(m.inertia(0), L), m.baseMode(), Joint<double>::planar(), m.jointName(0));
  for (Index i = 1; i < m.bodies(); ++i) {
    REQUIRE(m.joint(i).nv <= 1);  // revolute joints only: their coordinates carry no length
    b.addBody(m.bodyName(i), m.bodyName(m.parent(i)), m.jointName(i), m.joint(i), scaled(m.jointPlacement(i), L),
              scaled(m.inertia(i), L));
  }
  for (Index f = m.bodies(); f < m.frames(); ++f) {
    bool ee = false;
    for (const Index e : m.endEffectors()) ee = ee || e == f;
    b.addFrame(m.frame(f).name, m.bodyName(m.frame(f).body), scaled(m.frame(f).placement, L), ee);
  }
  b.setGravity(Vector3<double>(L * m.gravity()));
  if (!spring.empty()) b.setForceLaw(spring, ForceLaw::SpringDamper, 50.0, 0.5);
  return b.build();
}
// Wrenches stacked 6 a grasp: moments × kn, forces × kf.
VectorX<double> scaleWrenches(const VectorX<double>& f, double kn, double kf) {
  VectorX<double> out = f;
  for (Index e = 0; 6 * e < f.size(); ++e) {
    out.segment<3>(6 * e) *= kn;
    out.segment<3>(6 * e + 3) *= kf;
  }
  return out;
}

// The 2-arm space robot with the object held at a closed configuration q (arm1_ee, arm2_ee).
struct SpaceSystem {
  Model<double> model;
  VectorX<double> q, v;
  std::unique_ptr<CooperativeSystem<double>> sys;
  RigidObject<double> object{20.0, Vector3<double>(0.05, -0.02, 0.03), Vector3<double>(0.5, 0.6, 0.7).asDiagonal()};
  Transform<double> placement0 =
      Transform<double>::fromPose(expSO3<double>(Vector3<double>(0.3, -0.2, 0.1)), Vector3<double>(0.02, 0.01, 0.1));
  SpaceSystem(test::RandomTree<double>& rt, BaseMode mode, const Vector3<double>& g) {
    models::SpaceRobotOptions o;
    o.arms = 2;
    o.base = mode;
    o.gravity = g;
    model = models::spaceRobot<double>(o);
    q = rt.config(model);
    v = 0.3 * rt.velocity(model);
    build();
  }
  // the same robot with one arm joint passive (spring–damper), closed at a new random q
  SpaceSystem(test::RandomTree<double>& rt, BaseMode mode, const std::string& spring) {
    models::SpaceRobotOptions o;
    o.arms = 2;
    o.base = mode;
    model = scaledModel(models::spaceRobot<double>(o), 1.0, spring);
    q = rt.config(model);
    v = 0.3 * rt.velocity(model);
    build();
  }
  void build() {
    sys = std::make_unique<CooperativeSystem<double>>(
        model, object, closedGrasps(model, q, {model.frameId("arm1_ee"), model.frameId("arm2_ee")}, placement0));
    // v onto the constraint's null space
    Data<double> data(model);
    GraspConstraintWorkspace<double> cw(*sys);
    projectVelocity(*sys, data, cw, q, v);
  }
  // the same system in units L times smaller (L = 1000: millimetres)
  SpaceSystem(const SpaceSystem& s, double L) : model(scaledModel(s.model, L)), q(s.q), v(s.v), object(s.object) {
    object.com *= L;
    object.inertia *= L * L;
    placement0 = scaled(s.placement0, L);
    if (model.baseDofs() == 6) {
      q.head<3>() *= L;
      v.segment<3>(3) *= L;
    }
    sys = std::make_unique<CooperativeSystem<double>>(
        model, object, closedGrasps(model, q, {model.frameId("arm1_ee"), model.frameId("arm2_ee")}, placement0));
  }
};

// A random tree holding a random object with `grasps` end-effectors; closed at q if `closed`, else random placements.
struct RandomSystem {
  Model<double> model;
  VectorX<double> q, v;
  std::unique_ptr<CooperativeSystem<double>> sys;
  RandomSystem(test::RandomTree<double>& rt, BaseMode mode, int grasps, bool gravity, bool closed) {
    do model = rt.tree(mode, 10 + 2 * grasps, grasps, gravity);
    while (static_cast<int>(model.endEffectors().size()) < grasps);
    const RigidInertia<double> I = rt.inertia(1.0, 20.0);
    const RigidObject<double> obj{I.mass, I.com(), I.inertiaAboutCom()};
    q = rt.config(model);
    v = rt.velocity(model);
    std::vector<Index> frames(model.endEffectors().begin(), model.endEffectors().begin() + grasps);
    std::vector<Grasp<double>> g;
    if (closed) {
      g = closedGrasps(model, q, frames, rt.transform());
    } else {
      for (const Index f : frames) g.push_back({f, rt.transform()});
    }
    sys = std::make_unique<CooperativeSystem<double>>(model, obj, g);
    if (closed) {
      Data<double> data(model);
      GraspConstraintWorkspace<double> cw(*sys);
      projectVelocity(*sys, data, cw, q, v);
    }
  }
};

// A random internal wrench: the basis of the null space of W^T times random coefficients.
VectorX<double> randomInternal(test::RandomTree<double>& rt, const CooperativeSystem<double>& sys, double size) {
  VectorX<double> c(6 * (sys.grasps() - 1));
  for (Index k = 0; k < c.size(); ++k) c[k] = rt.uniform(-size, size);
  return sys.internalWrenchBasis() * c;
}

VectorX<double> passivePart(const Partition<double>& P, const VectorX<double>& x) {
  VectorX<double> p(P.np()), a(P.na());
  P.split(x, p, a);
  return p;
}
VectorX<double> activePart(const Partition<double>& P, const VectorX<double>& x) {
  VectorX<double> p(P.np()), a(P.na());
  P.split(x, p, a);
  return a;
}

double maxAbs(const VectorX<double>& x) { return x.size() ? x.cwiseAbs().maxCoeff() : 0.0; }

}  // namespace

TEST_CASE("forward then inverse gives back the command, fe and q̈: random trees, 2-4 grasps, every base mode") {
  test::RandomTree<double> rt(31);
  for (const BaseMode mode : test::kBaseModes)
    for (int grasps = 2; grasps <= 4; ++grasps)
      for (int trial = 0; trial < 2; ++trial) {
        CAPTURE(toString(mode), grasps, trial);
        RandomSystem rs(rt, mode, grasps, trial == 0, /*closed=*/trial == 1);
        const Model<double>& model = rs.model;
        Data<double> data(model);
        ClosedChainWorkspace<double> cws(*rs.sys);
        const VectorX<double> tau = 5 * rt.velocity(model);
        closedChainForwardDynamics(*rs.sys, data, cws, rs.q, rs.v, tau);
        CooperativeInverseWorkspace<double> ws(*rs.sys);
        const Partition<double>& P = ws.reduced.partition;
        VectorX<double> load(6 * grasps), internal(6 * grasps);
        splitGraspWrenches(*rs.sys, ws, cws.fe, load, internal);
        CHECK(maxAbs(VectorX<double>(rs.sys->graspMatrix().transpose() * internal)) < 1e-9 * std::max(1.0, maxAbs(cws.fe)));
        cooperativeInverseDynamics(*rs.sys, data, ws, rs.q, rs.v, cws.Vdot_o, internal, passivePart(P, tau),
                                   activePart(P, cws.qdd));
        // where the grasps over-constrain the tree at a state that is not closed, the forward solution is the
        // least-squares one (cws.singular) and its V̇o is not exactly reachable: only then may the rows disagree
        CAPTURE(cws.singular, cws.rank, ws.residual, ws.rank);
        if (!cws.singular) CHECK(ws.consistent);
        CHECK(relErr(ws.fe, cws.fe) < 1e-9);
        CHECK(relErr(ws.qdd, cws.qdd) < 1e-9);
        CHECK(relErr(ws.T, activePart(P, tau)) < 1e-9);
        CHECK(relErr(ws.tau_cmd, tau) < 1e-9);
        // T̂ = T − Map^T Mp^{-1} τp
        if (ws.np > 0)
          CHECK(relErr(ws.T_hat, VectorX<double>(ws.T - ws.reduced.Map.transpose() *
                                                     ws.reduced.Mp.ldlt().solve(ws.tau_p))) < 1e-9);
      }
}

TEST_CASE("inverse then forward reproduces V̇o and the requested internal wrench: the space robot, closed states") {
  test::RandomTree<double> rt(32);
  for (const BaseMode mode : {BaseMode::FreeFloating, BaseMode::Fixed, BaseMode::FreeFlying})
    for (int trial = 0; trial < 3; ++trial) {
      CAPTURE(toString(mode), trial);
      SpaceSystem ss(rt, mode, Vector3<double>(0, 0, mode == BaseMode::Fixed ? -9.81 : 0.0));
      const CooperativeSystem<double>& sys = *ss.sys;
      Data<double> data(ss.model);
      CooperativeInverseWorkspace<double> ws(sys);
      const Motion<double> Vdot_o(rt.vec(), rt.vec());
      const VectorX<double> f_int = randomInternal(rt, sys, 50.0);
      VectorX<double> tau_p = VectorX<double>::Zero(ws.np);
      if (mode == BaseMode::FreeFlying)
        for (Index k = 0; k < 6; ++k) tau_p[k] = rt.uniform(-100, 100);  // thrust
      if (trial == 2) {  // a desired q̈ for the redundant arms (14 joints, 12 constraint rows)
        const VectorX<double> qdd_des = VectorX<double>::Random(ws.na);
        cooperativeInverseDynamics(sys, data, ws, ss.q, ss.v, Vdot_o, f_int, tau_p, qdd_des);
        // q̈ − q̈_des is in the row space of J: orthogonal to J's null space
        const Eigen::FullPivLU<MatrixX<double>> lu(ws.reduced.J);
        const MatrixX<double> N = lu.kernel();
        CHECK(N.cols() == 2);
        CHECK(maxAbs(VectorX<double>(N.transpose() * (ws.qdd_a - qdd_des))) < 1e-9);
      } else {
        cooperativeInverseDynamics(sys, data, ws, ss.q, ss.v, Vdot_o, f_int, tau_p);
      }
      CHECK(ws.consistent);
      CHECK(ws.residual < 1e-10);
      ClosedChainWorkspace<double> cws(sys);
      closedChainForwardDynamics(sys, data, cws, ss.q, ss.v, ws.tau_cmd);
      REQUIRE_FALSE(cws.singular);
      CHECK(relErr(cws.Vdot_o.data, Vdot_o.data) < 1e-9);
      CHECK(relErr(cws.qdd, ws.qdd) < 1e-9);
      CHECK(relErr(cws.fe, ws.fe) < 1e-9);
      VectorX<double> load(12), internal(12);
      splitGraspWrenches(sys, ws, cws.fe, load, internal);
      CHECK(maxAbs(VectorX<double>(internal - f_int)) < 1e-9 * std::max(1.0, maxAbs(cws.fe)));
      CHECK(maxAbs(VectorX<double>(load - ws.fe_load)) < 1e-9 * std::max(1.0, maxAbs(cws.fe)));
      // the default metric shares the object's wrench equally: W_e^T fe_load,e = fo / m
      for (Index e = 0; e < 2; ++e)
        CHECK(relErr(sys.objectToGrasp(e).applyTranspose(Force<double>(Vector6<double>(ws.fe_load.segment<6>(6 * e)))).data,
                     Vector6<double>(ws.fo / 2)) < 1e-12);
    }
}

TEST_CASE("inverse then forward on closed random trees where the grasps leave the arms free (J of full row rank)") {
  test::RandomTree<double> rt(33);
  int consistent = 0, inconsistent = 0;
  for (const BaseMode mode : test::kBaseModes)
    for (int trial = 0; trial < 4; ++trial) {
      CAPTURE(toString(mode), trial);
      RandomSystem rs(rt, mode, 2, trial % 2 == 0, /*closed=*/true);
      Data<double> data(rs.model);
      CooperativeInverseWorkspace<double> ws(*rs.sys);
      const Motion<double> Vdot_o(rt.vec(), rt.vec());
      const VectorX<double> f_int = randomInternal(rt, *rs.sys, 10.0);
      cooperativeInverseDynamics(*rs.sys, data, ws, rs.q, rs.v, Vdot_o, f_int, VectorX<double>::Zero(ws.np));
      if (!ws.consistent) {  // fewer free joint DoFs than constraint rows: V̇o is not reachable
        ++inconsistent;
        CHECK(ws.residual > 0);
        continue;
      }
      ++consistent;
      ClosedChainWorkspace<double> cws(*rs.sys);
      closedChainForwardDynamics(*rs.sys, data, cws, rs.q, rs.v, ws.tau_cmd);
      CHECK(relErr(cws.Vdot_o.data, Vdot_o.data) < 1e-9);
      CHECK(relErr(cws.qdd, ws.qdd) < 1e-9);
      if (!cws.singular) {
        VectorX<double> load(12), internal(12);
        splitGraspWrenches(*rs.sys, ws, cws.fe, load, internal);
        CHECK(maxAbs(VectorX<double>(internal - f_int)) < 1e-9 * std::max(1.0, maxAbs(cws.fe)));
      }
    }
  CHECK(consistent > 0);
  WARN("closed random trees: consistent " << consistent << ", inconsistent " << inconsistent);
}

TEST_CASE("inverse then forward with a passive elastic arm joint: its spring-damper law is part of τp") {
  test::RandomTree<double> rt(39);
  for (const BaseMode mode : {BaseMode::FreeFloating, BaseMode::Fixed}) {
    CAPTURE(toString(mode));
    SpaceSystem ss(rt, mode, "arm1_joint4");
    const CooperativeSystem<double>& sys = *ss.sys;
    Data<double> data(ss.model);
    CooperativeInverseWorkspace<double> ws(sys);
    REQUIRE(ws.np == ss.model.baseDofs() + 1);  // the base and arm1_joint4
    REQUIRE(ws.na == 13);                        // J: 12 × 13, one redundant DoF
    const Motion<double> Vdot_o(rt.vec(), rt.vec());
    const VectorX<double> f_int = randomInternal(rt, sys, 30.0);
    cooperativeInverseDynamics(sys, data, ws, ss.q, ss.v, Vdot_o, f_int, VectorX<double>::Zero(ws.np));
    CHECK(ws.consistent);
    // the joint's law: τ = −D q̇ − K (q − q₀), q₀ = 0
    const Index dof = ss.model.vIndex(ss.model.jointId("arm1_joint4"));
    const Index qi = ss.model.qIndex(ss.model.jointId("arm1_joint4"));
    CHECK(std::abs(ws.tau_p[ws.np - 1] - (-0.5 * ss.v[dof] - 50.0 * ss.q[qi])) < 1e-12);
    ClosedChainWorkspace<double> cws(sys);
    closedChainForwardDynamics(sys, data, cws, ss.q, ss.v, ws.tau_cmd);
    CHECK(relErr(cws.Vdot_o.data, Vdot_o.data) < 1e-9);
    CHECK(relErr(cws.qdd, ws.qdd) < 1e-9);
    VectorX<double> load(12), internal(12);
    splitGraspWrenches(sys, ws, cws.fe, load, internal);
    CHECK(maxAbs(VectorX<double>(internal - f_int)) < 1e-9 * std::max(1.0, maxAbs(cws.fe)));
  }
}

TEST_CASE("one grasp: the open chain carrying the object; no internal wrench exists") {
  test::RandomTree<double> rt(40);
  for (const BaseMode mode : {BaseMode::FreeFloating, BaseMode::Fixed}) {
    CAPTURE(toString(mode));
    models::SpaceRobotOptions o;
    o.base = mode;
    const Model<double> model = models::spaceRobot<double>(o);
    const CooperativeSystem<double> sys(model, RigidObject<double>{5.0, Vector3<double>(0, 0, 0.05), Matrix3<double>::Identity() * 0.1},
                                        {{model.frameId("arm1_ee"), Transform<double>::translation(Vector3<double>(0, 0, 0.1))}});
    const VectorX<double> q = rt.config(model), v = 0.3 * rt.velocity(model);
    Data<double> data(model);
    CooperativeInverseWorkspace<double> ws(sys);
    const Motion<double> Vdot_o(rt.vec(), rt.vec());
    cooperativeInverseDynamics(sys, data, ws, q, v, Vdot_o, VectorX<double>::Zero(6), VectorX<double>::Zero(ws.np));
    CHECK(ws.consistent);
    CHECK(relErr(ws.fe, VectorX<double>(sys.objectToGrasp(0).applyForce(Force<double>(ws.fo)).data)) < 1e-12);
    ClosedChainWorkspace<double> cws(sys);
    closedChainForwardDynamics(sys, data, cws, q, v, ws.tau_cmd);
    CHECK(relErr(cws.Vdot_o.data, Vdot_o.data) < 1e-9);
    CHECK(relErr(cws.qdd, ws.qdd) < 1e-9);
    CHECK_THROWS_WITH(cooperativeInverseDynamics(sys, data, ws, q, v, Vdot_o, VectorX<double>::Ones(6),
                                                 VectorX<double>::Zero(ws.np)),
                      Catch::Contains("not an internal wrench"));
    GraspConstraintWorkspace<double> cw(sys);
    VectorX<double> qp = q;
    CHECK(projectConfiguration(sys, data, cw, qp).converged);
    CHECK(qp == q);
  }
}

TEST_CASE("an internal wrench changes T but not the motion") {
  test::RandomTree<double> rt(34);
  for (const BaseMode mode : {BaseMode::FreeFloating, BaseMode::Fixed}) {
    CAPTURE(toString(mode));
    SpaceSystem ss(rt, mode, Vector3<double>::Zero());
    const CooperativeSystem<double>& sys = *ss.sys;
    Data<double> data(ss.model);
    CooperativeInverseWorkspace<double> a(sys), b(sys);
    const Motion<double> Vdot_o(rt.vec(), rt.vec());
    const VectorX<double> tau_p = VectorX<double>::Zero(a.np);
    cooperativeInverseDynamics(sys, data, a, ss.q, ss.v, Vdot_o, VectorX<double>::Zero(12), tau_p);
    const VectorX<double> f_int = randomInternal(rt, sys, 100.0);
    cooperativeInverseDynamics(sys, data, b, ss.q, ss.v, Vdot_o, f_int, tau_p);
    CHECK(relErr(b.qdd, a.qdd) < 1e-12);
    CHECK(relErr(b.fe - a.fe, f_int) < 1e-12);
    CHECK(maxAbs(VectorX<double>(b.T - a.T)) > 1.0);
    // T changes by exactly J^T f_int (= Ja^T f_int: Jp^T f_int = 0 at a closed state)
    CHECK(relErr(VectorX<double>(b.T - a.T), VectorX<double>(b.reduced.J.transpose() * f_int)) < 1e-9);
    // and the forward dynamics of both commands move alike
    ClosedChainWorkspace<double> fa(sys), fb(sys);
    closedChainForwardDynamics(sys, data, fa, ss.q, ss.v, a.tau_cmd);
    closedChainForwardDynamics(sys, data, fb, ss.q, ss.v, b.tau_cmd);
    CHECK(relErr(fb.qdd, fa.qdd) < 1e-9);
    CHECK(relErr(fb.Vdot_o.data, fa.Vdot_o.data) < 1e-9);
  }
}

TEST_CASE("a squeeze along the line through both grasps and the object's origin is internal (zero moments)") {
  // every moment of this f_int is zero, so only its rounding is left: the check must scale it by force × lever
  test::RandomTree<double> rt(35);
  SpaceSystem ss(rt, BaseMode::FreeFloating, Vector3<double>::Zero());
  Data<double> data(ss.model);
  forwardKinematics(ss.model, data, ss.q, VectorX<double>::Zero(ss.model.nv()));
  const auto worldToFrame = [&](const char* name) {
    const Frame<double>& fr = ss.model.frame(ss.model.frameId(name));
    return fr.placement * data.X_world[fr.body];
  };
  const Transform<double> X1 = worldToFrame("arm1_ee"), X2 = worldToFrame("arm2_ee");
  const Transform<double> X_object(Matrix3<double>::Identity(), 0.5 * (X1.r + X2.r));  // world axes, midway
  ss.placement0 = X_object * X1.inverse();
  ss.build();
  const CooperativeSystem<double>& sys = *ss.sys;
  const Vector3<double> r0 = sys.objectToGrasp(0).r, r1 = sys.objectToGrasp(1).r;  // grasp origins, object coords
  const Vector3<double> d = (r1 - r0).normalized();
  REQUIRE(r0.cross(d).norm() < 1e-12 * r0.norm());  // the object's origin is on the line
  VectorX<double> f_int(12);
  for (Index e = 0; e < 2; ++e) {  // 100 N pushing the grasps apart, as wrenches on the object at its origin
    Vector6<double> fo;
    fo << Vector3<double>::Zero(), (e == 0 ? -100.0 : 100.0) * d;
    f_int.segment<6>(6 * e) = sys.objectToGrasp(e).applyForce(Force<double>(fo)).data;  // into grasp e's coordinates
  }
  CooperativeInverseWorkspace<double> a(sys), b(sys);
  const Motion<double> Vdot_o(rt.vec(), rt.vec());
  const VectorX<double> tau_p = VectorX<double>::Zero(a.np);
  cooperativeInverseDynamics(sys, data, a, ss.q, ss.v, Vdot_o, VectorX<double>::Zero(12), tau_p);
  REQUIRE_NOTHROW(cooperativeInverseDynamics(sys, data, b, ss.q, ss.v, Vdot_o, f_int, tau_p));
  CHECK(relErr(b.fe - a.fe, f_int) < 1e-12);
  CHECK(relErr(b.qdd, a.qdd) < 1e-12);
  // a moment of 1e-3 of force × lever is still rejected
  VectorX<double> bad = f_int;
  bad.segment<3>(0) += 1e-3 * 100.0 * r0.norm() * Vector3<double>::UnitX();
  CHECK_THROWS_WITH(cooperativeInverseDynamics(sys, data, b, ss.q, ss.v, Vdot_o, bad, tau_p),
                    Catch::Contains("f_int is not an internal wrench"));
}

TEST_CASE("the load distribution does not depend on the length unit; the Moore-Penrose split does") {
  test::RandomTree<double> rt(35);
  const double L = 1000.0;  // metres → millimetres: forces × L, moments × L², rotational inertias × L²
  for (const BaseMode mode : {BaseMode::FreeFloating, BaseMode::Fixed}) {
    CAPTURE(toString(mode));
    const SpaceSystem m(rt, mode, Vector3<double>(0, 0, mode == BaseMode::Fixed ? -9.81 : 0.0));
    const SpaceSystem mm(m, L);
    Data<double> dm(m.model), dmm(mm.model);
    CooperativeInverseWorkspace<double> wm(*m.sys), wmm(*mm.sys);
    const Motion<double> Vdot_o(rt.vec(), rt.vec());
    const Motion<double> Vdot_o_mm(Vector3<double>(Vdot_o.angular()), Vector3<double>(L * Vdot_o.linear()));
    const VectorX<double> f_int = randomInternal(rt, *m.sys, 50.0);
    const VectorX<double> tau_p = VectorX<double>::Zero(wm.np);
    cooperativeInverseDynamics(*m.sys, dm, wm, m.q, m.v, Vdot_o, f_int, tau_p);
    cooperativeInverseDynamics(*mm.sys, dmm, wmm, mm.q, mm.v, Vdot_o_mm, scaleWrenches(f_int, L * L, L), tau_p);
    // in N and N·m: the same
    const VectorX<double> fe_si = scaleWrenches(wmm.fe, 1 / (L * L), 1 / L);
    CHECK(relErr(fe_si, wm.fe) < 1e-9);
    CHECK(relErr(VectorX<double>(wmm.T / (L * L)), wm.T) < 1e-9);  // revolute joints: moments
    VectorX<double> qdd_si = wmm.qdd;
    if (m.model.baseDofs() == 6) qdd_si.segment<3>(3) /= L;
    CHECK(relErr(qdd_si, wm.qdd) < 1e-9);
    // forces equal in N, moments × 1000 in N·mm (the unit change of the brief)
    const VectorX<double> fe_n_nmm = scaleWrenches(wmm.fe, 1 / L, 1 / L);
    WARN(toString(mode) << ": fe (m, N, N·m) = " << wm.fe.transpose() << "\nfe (mm, in N and N·mm) = "
                        << fe_n_nmm.transpose() << "\nmax |difference| of the SI values "
                        << maxAbs(VectorX<double>(fe_si - wm.fe)) << ", relative " << relErr(fe_si, wm.fe));

    // the Moore–Penrose split (K = 1) of the object's wrench: not invariant
    for (Index e = 0; e < 2; ++e) {
      wm.metric[static_cast<size_t>(e)].setIdentity();
      wmm.metric[static_cast<size_t>(e)].setIdentity();
    }
    cooperativeInverseDynamics(*m.sys, dm, wm, m.q, m.v, Vdot_o, VectorX<double>::Zero(12), tau_p);
    cooperativeInverseDynamics(*mm.sys, dmm, wmm, mm.q, mm.v, Vdot_o_mm, VectorX<double>::Zero(12), tau_p);
    CHECK(relErr(Vector3<double>(wmm.fo.head<3>() / (L * L)), Vector3<double>(wm.fo.head<3>())) < 1e-9);
    const VectorX<double> mp_si = scaleWrenches(wmm.fe_load, 1 / (L * L), 1 / L);
    const double mp_rel = maxAbs(VectorX<double>(mp_si - wm.fe_load)) / maxAbs(wm.fe_load);
    CHECK(mp_rel > 1e-3);
    WARN(toString(mode) << ": Moore-Penrose fe (m) = " << wm.fe_load.transpose() << "\nMoore-Penrose fe (mm, in SI) = "
                        << mp_si.transpose() << "\nlargest difference / largest entry = " << mp_rel);
  }
}

TEST_CASE("a caller metric: the load still balances the object, the split gives f_int back; bad inputs are named") {
  test::RandomTree<double> rt(36);
  SpaceSystem ss(rt, BaseMode::FreeFloating, Vector3<double>::Zero());
  const CooperativeSystem<double>& sys = *ss.sys;
  Data<double> data(ss.model);
  CooperativeInverseWorkspace<double> ws(sys);
  for (Index e = 0; e < 2; ++e) {
    const Matrix6<double> A = Matrix6<double>::Random();
    ws.metric[static_cast<size_t>(e)] = A * A.transpose() + Matrix6<double>::Identity();
  }
  const Motion<double> Vdot_o(rt.vec(), rt.vec());
  const VectorX<double> f_int = randomInternal(rt, sys, 20.0);
  cooperativeInverseDynamics(sys, data, ws, ss.q, ss.v, Vdot_o, f_int, VectorX<double>::Zero(6));
  CHECK(relErr(Vector6<double>(sys.graspMatrix().transpose() * ws.fe_load), ws.fo) < 1e-10);
  CHECK(relErr(Vector6<double>(sys.graspMatrix().transpose() * ws.fe), ws.fo) < 1e-10);
  VectorX<double> load(12), internal(12);
  splitGraspWrenches(sys, ws, ws.fe, load, internal);
  CHECK(relErr(internal, f_int) < 1e-10);
  CHECK(relErr(load, ws.fe_load) < 1e-10);
  // a wrench with a resultant is not internal
  VectorX<double> bad = f_int;
  bad[3] += 1e-3 * maxAbs(f_int);
  CHECK_THROWS_WITH(cooperativeInverseDynamics(sys, data, ws, ss.q, ss.v, Vdot_o, bad, VectorX<double>::Zero(6)),
                    Catch::Contains("f_int is not an internal wrench"));
  CHECK_THROWS_WITH(cooperativeInverseDynamics(sys, data, ws, ss.q, ss.v, Vdot_o, VectorX<double>::Zero(6),
                                               VectorX<double>::Zero(6)),
                    Catch::Contains("f_int has 6 entries"));
  CHECK_THROWS_WITH(cooperativeInverseDynamics(sys, data, ws, ss.q, ss.v, Vdot_o, f_int, VectorX<double>::Zero(3)),
                    Catch::Contains("tau_p has 3 entries"));
  ws.metric[1] = -Matrix6<double>::Identity();
  CHECK_THROWS_WITH(cooperativeInverseDynamics(sys, data, ws, ss.q, ss.v, Vdot_o, f_int, VectorX<double>::Zero(6)),
                    Catch::Contains("ws.metric[1]"));
}

TEST_CASE("projection onto the constraint manifold: Gauss-Newton on the loop closure, velocity by least kinetic energy") {
  test::RandomTree<double> rt(37);
  std::vector<std::unique_ptr<SpaceSystem>> spaces;
  std::vector<std::unique_ptr<RandomSystem>> randoms;
  for (const BaseMode mode : {BaseMode::FreeFloating, BaseMode::Fixed})
    spaces.push_back(std::make_unique<SpaceSystem>(rt, mode, Vector3<double>::Zero()));
  for (const BaseMode mode : test::kBaseModes)
    for (int grasps = 2; grasps <= 3; ++grasps) randoms.push_back(std::make_unique<RandomSystem>(rt, mode, grasps, false, true));
  std::vector<std::tuple<const CooperativeSystem<double>*, VectorX<double>, VectorX<double>>> cases;
  for (const auto& s : spaces) cases.emplace_back(s->sys.get(), s->q, s->v);
  for (const auto& r : randoms) cases.emplace_back(r->sys.get(), r->q, r->v);
  int worst_iterations = 0;
  for (size_t c = 0; c < cases.size(); ++c) {
    CAPTURE(c);
    const CooperativeSystem<double>& sys = *std::get<0>(cases[c]);
    const Model<double>& model = sys.robot();
    const VectorX<double>& q0 = std::get<1>(cases[c]);
    Data<double> data(model);
    GraspConstraintWorkspace<double> cw(sys);
    // the closed state is closed
    graspErrors(sys, data, cw, q0, std::get<2>(cases[c]));
    CHECK(largestGraspPoseMismatch(cw) < 1e-12);
    CHECK(maxAbs(cw.vel_error) < 1e-12);
    // perturbed, then projected back
    VectorX<double> q = integrate(model, q0, VectorX<double>(0.02 * rt.velocity(model)));
    graspErrors(sys, data, cw, q, VectorX<double>::Zero(model.nv()));
    double pos = 0, rot = 0;
    const double before = largestGraspPoseMismatch(cw, &pos, &rot);
    CHECK(before > 1e-4);
    CHECK(before == std::max(pos, rot));
    const GraspProjectionResult<double> res = projectConfiguration(sys, data, cw, q);
    CHECK(res.converged);
    CHECK(res.error <= 1e-12);
    CHECK(res.iterations <= 8);
    worst_iterations = std::max(worst_iterations, res.iterations);
    graspErrors(sys, data, cw, q, VectorX<double>::Zero(model.nv()));
    CHECK(largestGraspPoseMismatch(cw) <= 1e-12);
    // the velocity: G v = 0 after, and the change M-orthogonal to every admissible velocity (least kinetic energy)
    VectorX<double> v = rt.velocity(model);
    const VectorX<double> v_before = v;
    projectVelocity(sys, data, cw, q, v);
    CHECK(cw.velocity_residual < 1e-12 * std::max(1.0, maxAbs(v_before)));
    graspErrors(sys, data, cw, q, v);
    CHECK(maxAbs(cw.vel_error) < 1e-11);
    VectorX<double> u = rt.velocity(model);
    projectVelocity(sys, data, cw, q, u);
    const VectorX<double> Mu = cw.M * u;
    // the impulse is internal: for a 6-DoF base the first rows of M v, the momentum of robot and object about the
    // base (base coordinates), are kept
    if (model.baseDofs() == 6)
      CHECK(relErr(Vector6<double>((cw.M * v).head<6>()), Vector6<double>((cw.M * v_before).head<6>())) < 1e-9);
    CHECK(std::abs((v_before - v).dot(Mu)) < 1e-9 * std::max(1.0, v_before.norm() * Mu.norm()));
  }
  // too few iterations: the status says so, no exception
  const CooperativeSystem<double>& sys = *spaces[0]->sys;
  Data<double> data(sys.robot());
  GraspConstraintWorkspace<double> cw(sys);
  cw.settings.max_iterations = 1;
  VectorX<double> q = integrate(sys.robot(), spaces[0]->q, VectorX<double>(0.1 * rt.velocity(sys.robot())));
  const GraspProjectionResult<double> res = projectConfiguration(sys, data, cw, q);
  CHECK_FALSE(res.converged);
  CHECK(res.iterations == 1);
  CHECK(res.error > 1e-12);
  WARN("projection: at most " << worst_iterations << " Gauss-Newton iterations to 1e-12");
}

TEST_CASE("Baumgarte gains make the grasp error decay in an explicit integration") {
  test::RandomTree<double> rt(38);
  for (const BaseMode mode : {BaseMode::FreeFloating, BaseMode::Fixed}) {
    CAPTURE(toString(mode));
    const SpaceSystem ss(rt, mode, Vector3<double>::Zero());
    const CooperativeSystem<double>& sys = *ss.sys;
    const Model<double>& model = ss.model;
    const VectorX<double> q0 = integrate(model, ss.q, VectorX<double>(0.002 * rt.velocity(model)));
    const VectorX<double> tau = VectorX<double>::Zero(model.nv());
    double e0 = 0, finals[2] = {0, 0};
    for (int gains = 0; gains < 2; ++gains) {
      Data<double> data(model);
      ClosedChainWorkspace<double> ws(sys);
      GraspConstraintWorkspace<double> cw(sys);
      if (gains) {
        ws.settings.kp = 400;  // ωn = 20 /s, critically damped
        ws.settings.kd = 40;
      }
      VectorX<double> q = q0, v = ss.v;
      graspErrors(sys, data, cw, q, v);
      e0 = largestGraspPoseMismatch(cw);
      const double dt = 1e-3;
      for (int step = 0; step < 500; ++step) {  // semi-implicit Euler, 0.5 s
        closedChainForwardDynamics(sys, data, ws, q, v, tau);
        v += dt * ws.qdd;
        integrate(model, q, VectorX<double>(dt * v), q);
      }
      graspErrors(sys, data, cw, q, v);
      finals[gains] = largestGraspPoseMismatch(cw);
    }
    CHECK(e0 > 1e-4);
    CHECK(finals[1] < 0.02 * e0);
    CHECK(finals[1] < 0.05 * finals[0]);
    WARN(toString(mode) << ": grasp pose error " << e0 << " at t = 0; after 0.5 s without gains " << finals[0]
                        << ", with kp = 400, kd = 40 " << finals[1]);
  }
}
