// Kinematics and Jacobians against central finite differences of forward kinematics, on random trees with
// every joint type, multi-DoF joints and several arms, for every base mode.
#include <catch2/catch.hpp>

#include "support/random_model.hpp"

using namespace unidyn;
using S = double;
using test::relErr;

namespace {

// Every frame's world placement at q.
std::vector<Transform<S>> framePoses(const Model<S>& m, Data<S>& d, const VectorX<S>& q) {
  forwardKinematics(m, d, q);
  std::vector<Transform<S>> X(static_cast<size_t>(m.frames()));
  for (Index f = 0; f < m.frames(); ++f) X[static_cast<size_t>(f)] = framePlacement(m, d, f);
  return X;
}

// Central differences of a frame's pose along q ⊕ t v: the local twist and the world velocity of the origin.
struct FdTwist {
  Vector6<S> local, world;
};
FdTwist fdTwist(const Transform<S>& X0, const Transform<S>& Xp, const Transform<S>& Xm, S eps) {
  FdTwist t;
  t.local = (logSE3<S>(Xp * X0.inverse()) - logSE3<S>(Xm * X0.inverse())) / (2 * eps);
  t.world << X0.rotationMatrix() * t.local.head<3>(), (Xp.r - Xm.r) / (2 * eps);
  return t;
}
}  // namespace

TEST_CASE("frame Jacobians match finite differences of forward kinematics", "[kinematics]") {
  const S eps = 1e-6;
  for (BaseMode mode : test::kBaseModes) {
    test::RandomTree<S> r(100 + static_cast<int>(mode));
    const Model<S> m = r.tree(mode, 18, 3);
    Data<S> d(m);
    INFO("base mode " << toString(mode));
    for (int n = 0; n < 10; ++n) {
      const VectorX<S> q = r.config(m);
      // column by column (v = e_k), every frame from the same three placements
      const std::vector<Transform<S>> X0 = framePoses(m, d, q);
      std::vector<MatrixX<S>> fd_l(static_cast<size_t>(m.frames()), MatrixX<S>(6, m.nv())), fd_w = fd_l;
      for (Index k = 0; k < m.nv(); ++k) {
        const VectorX<S> ek = VectorX<S>::Unit(m.nv(), k);
        const std::vector<Transform<S>> Xp = framePoses(m, d, integrate(m, q, VectorX<S>(eps * ek)));
        const std::vector<Transform<S>> Xm = framePoses(m, d, integrate(m, q, VectorX<S>(-eps * ek)));
        for (size_t f = 0; f < X0.size(); ++f) {
          const FdTwist t = fdTwist(X0[f], Xp[f], Xm[f], eps);
          fd_l[f].col(k) = t.local;
          fd_w[f].col(k) = t.world;
        }
      }
      forwardKinematics(m, d, q);
      Matrix6X<S> Jl(6, m.nv()), Jw(6, m.nv());
      for (Index f = 0; f < m.frames(); ++f) {
        frameJacobian(m, d, f, ReferenceFrame::Local, Jl);
        frameJacobian(m, d, f, ReferenceFrame::WorldAligned, Jw);
        INFO("frame " << m.frame(f).name);
        CHECK(relErr(Jl, fd_l[static_cast<size_t>(f)]) < 1e-6);
        CHECK(relErr(Jw, fd_w[static_cast<size_t>(f)]) < 1e-6);
      }
    }
  }
}

TEST_CASE("twists, stacked end-effector Jacobians and accelerations are consistent", "[kinematics]") {
  for (BaseMode mode : test::kBaseModes) {
    test::RandomTree<S> r(200 + static_cast<int>(mode));
    const Model<S> m = r.tree(mode, 16, 4);
    Data<S> d(m);
    INFO("base mode " << toString(mode));
    REQUIRE(m.endEffectors().size() >= 2);
    for (int n = 0; n < 20; ++n) {
      const VectorX<S> q = r.config(m), v = r.velocity(m), qdd = r.velocity(m);
      forwardKinematics(m, d, q, v, qdd);
      updateFramePlacements(m, d);
      endEffectorJacobians(m, d, ReferenceFrame::Local);
      CHECK(relErr(d.V_ee, VectorX<S>(d.J_ee * v)) < 1e-12);
      Matrix6X<S> J(6, m.nv());
      for (Index f = 0; f < m.frames(); ++f) {
        INFO("frame " << m.frame(f).name);
        CHECK(relErr(framePlacement(m, d, f).toMatrix(), d.X_world_frame[f].toMatrix()) < 1e-15);
        for (ReferenceFrame rf : {ReferenceFrame::Local, ReferenceFrame::WorldAligned}) {
          frameJacobian(m, d, f, rf, J);
          // V = J v, and A = J q̈ + J̇ q̇
          CHECK(relErr(frameVelocity(m, d, f, rf).data, Vector6<S>(J * v)) < 1e-12);
          CHECK(relErr(frameAcceleration(m, d, f, rf).data,
                       Vector6<S>(J * qdd + frameJacobianDrift(m, d, f, rf).data)) < 1e-12);
        }
      }
      for (size_t e = 0; e < m.endEffectors().size(); ++e) {
        frameJacobian(m, d, m.endEffectors()[e], ReferenceFrame::Local, J);
        CHECK(relErr(d.J_ee.middleRows(6 * static_cast<Index>(e), 6), J) == 0.0);
      }
      // the base's own twist is its free modes times its velocity
      const Index db = m.baseDofs();
      CHECK(relErr(d.V[0].data, Vector6<S>(m.joint(0).Phi.leftCols(db) * v.head(db))) < 1e-15);
      CHECK(baseJacobian(d.J_ee, db).cols() == db);
      CHECK(linkJacobian(d.J_ee, db).cols() == m.nv() - db);
    }
  }
}

TEST_CASE("the drift J-dot q-dot matches finite differences of J(q) q-dot", "[kinematics]") {
  for (BaseMode mode : test::kBaseModes) {
    test::RandomTree<S> r(300 + static_cast<int>(mode));
    const Model<S> m = r.tree(mode, 15, 3);
    Data<S> d(m);
    INFO("base mode " << toString(mode));
    for (int n = 0; n < 10; ++n) {
      const VectorX<S> q = r.config(m), v = r.velocity(m);
      const S eps = 1e-6;
      const VectorX<S> qp = integrate(m, q, VectorX<S>(eps * v)), qm = integrate(m, q, VectorX<S>(-eps * v));
      Matrix6X<S> Jp(6, m.nv()), Jm(6, m.nv());
      for (Index f = 0; f < m.frames(); ++f) {
        for (ReferenceFrame rf : {ReferenceFrame::Local, ReferenceFrame::WorldAligned}) {
          // along q(t) = q ⊕ t v with v constant, d/dt (J(q(t)) v) = J̇ v
          forwardKinematics(m, d, qp);
          frameJacobian(m, d, f, rf, Jp);
          forwardKinematics(m, d, qm);
          frameJacobian(m, d, f, rf, Jm);
          const Vector6<S> fd = (Jp - Jm) * v / (2 * eps);
          forwardKinematics(m, d, q, v);
          INFO("frame " << m.frame(f).name << (rf == ReferenceFrame::Local ? " local" : " world-aligned"));
          CHECK(relErr(frameJacobianDrift(m, d, f, rf).data, fd) < 1e-6);
        }
      }
    }
  }
}

TEST_CASE("body twists match finite differences of body placements", "[kinematics]") {
  test::RandomTree<S> r(400);
  const Model<S> m = r.tree(BaseMode::FreeFloating, 20, 2);
  Data<S> d(m);
  for (int n = 0; n < 10; ++n) {
    const VectorX<S> q = r.config(m), v = r.velocity(m);
    const S eps = 1e-6;
    const std::vector<Transform<S>> X0 = framePoses(m, d, q);
    const std::vector<Transform<S>> Xp = framePoses(m, d, integrate(m, q, VectorX<S>(eps * v)));
    const std::vector<Transform<S>> Xm = framePoses(m, d, integrate(m, q, VectorX<S>(-eps * v)));
    forwardKinematics(m, d, q, v);
    for (Index i = 0; i < m.bodies(); ++i) {
      const size_t f = static_cast<size_t>(m.frameId(m.bodyName(i)));
      CHECK(relErr(d.V[i].data, fdTwist(X0[f], Xp[f], Xm[f], eps).local) < 1e-6);
    }
  }
}

TEST_CASE("centre of mass", "[kinematics]") {
  test::RandomTree<S> r(500);
  const Model<S> m = r.tree(BaseMode::FreeFloating, 12, 3);
  Data<S> d(m);
  for (int n = 0; n < 20; ++n) {
    const VectorX<S> q = r.config(m);
    forwardKinematics(m, d, q);
    centerOfMass(m, d);
    // independently: sum the bodies' inertias in world coordinates; the COM is h / m
    RigidInertia<S> world;
    for (Index i = 0; i < m.bodies(); ++i) world += m.inertia(i).transformedBack(d.X_world[i]);
    CHECK(relErr(d.com, world.com()) < 1e-12);
    CHECK(d.mass == Approx(world.mass).epsilon(1e-14));
    // rigidly moving the whole system by a base displacement moves the COM with it
    VectorX<S> q2 = q;
    q2.head<3>() += Vector3<S>(1, -2, 3);
    forwardKinematics(m, d, q2);
    CHECK(relErr(centerOfMass(m, d), Vector3<S>(world.com() + Vector3<S>(1, -2, 3))) < 1e-12);
  }
}

TEST_CASE("frame Jacobians from the CRBA's base-coordinate free modes equal the world-recursion ones",
          "[kinematics]") {
  for (BaseMode mode : test::kBaseModes) {
    test::RandomTree<S> r(300 + static_cast<int>(mode));
    const Model<S> m = r.tree(mode, 18, 3);
    Data<S> d(m), d_base(m);
    INFO("base mode " << toString(mode));
    for (int n = 0; n < 10; ++n) {
      const VectorX<S> q = r.config(m);
      forwardKinematics(m, d, q);
      compositeInertiasInBase(m, d_base, q);
      Matrix6X<S> J(6, m.nv()), J_base(6, m.nv());
      for (Index f = 0; f < m.frames(); ++f) {
        INFO("frame " << m.frame(f).name);
        for (ReferenceFrame rf : {ReferenceFrame::Local, ReferenceFrame::WorldAligned}) {
          frameJacobian(m, d, f, rf, J);
          frameJacobianInBase(m, d_base, f, rf, J_base);
          // the two differ only by rounding: one composes placements from the world, the other from the base
          CHECK(relErr(J_base, J) < 1e-13);
        }
      }
    }
  }
}
