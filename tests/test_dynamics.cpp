// Dynamics against our own independent computations: ABA ∘ RNEA = identity, CRBA = columns of RNEA, the paper's
// dense block form, power balance and momentum balance by finite differences, the heavy-base limit.
#include <catch2/catch.hpp>

#include "support/random_model.hpp"
#include "unidyn/reference/operators.hpp"

using namespace unidyn;
using S = double;
using test::relErr;

namespace {
std::vector<Force<S>> randomWrenches(test::RandomTree<S>& r, const Model<S>& m) {
  std::vector<Force<S>> f(m.bodies());
  for (auto& w : f) w = r.force();
  return f;
}
}  // namespace

TEST_CASE("ABA inverts RNEA and CRBA is RNEA's Jacobian in the accelerations", "[dynamics]") {
  for (BaseMode mode : test::kBaseModes) {
    for (bool gravity : {false, true}) {
      test::RandomTree<S> r(1000 + 2 * static_cast<int>(mode) + gravity);
      const Model<S> m = r.tree(mode, 16, 3, gravity);
      Data<S> d(m);
      INFO("base " << toString(mode) << (gravity ? ", gravity" : ""));
      for (int n = 0; n < 20; ++n) {
        const VectorX<S> q = r.config(m), v = r.velocity(m), a = r.velocity(m);
        const std::vector<Force<S>> fext = randomWrenches(r, m);
        const VectorX<S> tau = rnea(m, d, q, v, a, &fext);
        const VectorX<S> qdd = aba(m, d, q, v, tau, &fext);
        CHECK(relErr(qdd, a) < 1e-9);
        // M q̈ + nle = τ (no external wrench)
        const VectorX<S> tau0 = rnea(m, d, q, v, a);
        const MatrixX<S> M = crba(m, d, q);
        const VectorX<S> nle = nonLinearEffects(m, d, q, v);
        CHECK(relErr(VectorX<S>(M * a + nle), tau0) < 1e-10);
        // symmetric positive definite, and each column is RNEA with a unit acceleration and no velocity
        CHECK(relErr(M, MatrixX<S>(M.transpose())) == 0.0);
        CHECK(Eigen::LLT<MatrixX<S>>(M).info() == Eigen::Success);
        const VectorX<S> g = gravityVector(m, d, q);
        for (Index k = 0; k < m.nv(); ++k) {
          const VectorX<S> col = rnea(m, d, q, VectorX<S>::Zero(m.nv()), VectorX<S>::Unit(m.nv(), k)) - g;
          CHECK(relErr(col, VectorX<S>(M.col(k))) < 1e-12);
        }
        // ABA against the dense solve
        const VectorX<S> qdd_dense = M.llt().solve(tau0 - nle);
        CHECK(relErr(aba(m, d, q, v, tau0), qdd_dense) < 1e-9);
      }
    }
  }
}

TEST_CASE("CRBA equals the paper's block form [Mp Map; Map^T Ma]", "[dynamics][reference]") {
  test::RandomTree<S> r(1100);
  const Model<S> m = r.tree(BaseMode::FreeFloating, 14, 3);
  Data<S> d(m);
  for (int n = 0; n < 10; ++n) {
    const VectorX<S> q = r.config(m);
    const MatrixX<S> M = crba(m, d, q);
    const reference::DenseOperators<S> op = reference::denseOperators(m, q);
    const MatrixX<S> Mp = op.Mb + op.Xb.transpose() * op.Mq * op.Xb;             // Mp = Mb + Xb^T Mq Xb
    const MatrixX<S> Map = op.Xb.transpose() * op.Mq * op.X * op.Phi;            // Map = Xb^T Mq X Φ
    const MatrixX<S> Ma = op.Phi.transpose() * op.X.transpose() * op.Mq * op.X * op.Phi;  // Ma = Φ^T X^T Mq X Φ
    CHECK(relErr(MatrixX<S>(M.topLeftCorner(6, 6)), Mp) < 1e-12);
    CHECK(relErr(MatrixX<S>(M.topRightCorner(6, m.nv() - 6)), Map) < 1e-12);
    CHECK(relErr(MatrixX<S>(M.bottomRightCorner(m.nv() - 6, m.nv() - 6)), Ma) < 1e-12);
    CHECK(relErr(d.Ic_base[0].toMatrix(), Matrix6<S>(Mp)) < 1e-12);  // Mp is the composite inertia at the base
  }
}

TEST_CASE("power balance: dE/dt equals the power of all applied forces", "[dynamics]") {
  for (BaseMode mode : test::kBaseModes) {
    test::RandomTree<S> r(1200 + static_cast<int>(mode));
    const Model<S> m = r.tree(mode, 12, 2, /*gravity=*/true);
    Data<S> d(m);
    INFO("base " << toString(mode));
    const auto energy = [&](const VectorX<S>& q, const VectorX<S>& v) {
      forwardKinematics(m, d, q, v);
      return kineticEnergy(m, d) + potentialEnergy(m, d);
    };
    for (int n = 0; n < 10; ++n) {
      const VectorX<S> q = r.config(m), v = r.velocity(m), tau = r.velocity(m);
      const std::vector<Force<S>> fext = randomWrenches(r, m);
      const VectorX<S> a = aba(m, d, q, v, tau, &fext);
      S power = tau.dot(v);
      for (Index i = 0; i < m.bodies(); ++i) power += fext[i].dot(d.V[i]);
      const S eps = 1e-6;
      const S dE = (energy(integrate(m, q, VectorX<S>(eps * v)), v + eps * a) -
                    energy(integrate(m, q, VectorX<S>(-eps * v)), v - eps * a)) / (2 * eps);
      CHECK(std::abs(dE - power) < 1e-6 * std::max<S>(1, std::abs(power)));
    }
  }
}

TEST_CASE("momentum balance: dh/dt equals the external wrenches, gravity and base wrench", "[dynamics]") {
  for (bool gravity : {false, true}) {
    test::RandomTree<S> r(1300 + gravity);
    const Model<S> m = r.tree(BaseMode::FreeFlying, 14, 3, gravity);
    Data<S> d(m);
    const auto momentum = [&](const VectorX<S>& q, const VectorX<S>& v) {
      forwardKinematics(m, d, q, v);
      return spatialMomentum(m, d).data;
    };
    for (int n = 0; n < 10; ++n) {
      const VectorX<S> q = r.config(m), v = r.velocity(m), tau = r.velocity(m);
      const std::vector<Force<S>> fext = randomWrenches(r, m);
      const VectorX<S> a = aba(m, d, q, v, tau, &fext);
      forwardKinematics(m, d, q, v);
      centerOfMass(m, d);
      // Σ external wrenches in world coordinates: body wrenches, the base wrench τ[0:6], gravity M g at the COM
      Force<S> total = d.X_world[0].applyTranspose(Force<S>(Vector6<S>(tau.head<6>())));
      for (Index i = 0; i < m.bodies(); ++i) total += d.X_world[i].applyTranspose(fext[i]);
      const Vector3<S> weight = m.totalMass() * m.gravity();
      total += Force<S>(Vector3<S>(d.com.cross(weight)), weight);
      const S eps = 1e-6;
      const Vector6<S> dh = (momentum(integrate(m, q, VectorX<S>(eps * v)), v + eps * a) -
                             momentum(integrate(m, q, VectorX<S>(-eps * v)), v - eps * a)) / (2 * eps);
      CHECK(relErr(dh, total.data) < 1e-6);
      // with no external wrench at all, momentum is conserved (free-floating, joint torques only)
      VectorX<S> tau_joints = tau;
      tau_joints.head<6>().setZero();
      if (!gravity) {
        const VectorX<S> a0 = aba(m, d, q, v, tau_joints);
        const Vector6<S> dh0 = (momentum(integrate(m, q, VectorX<S>(eps * v)), v + eps * a0) -
                                momentum(integrate(m, q, VectorX<S>(-eps * v)), v - eps * a0)) / (2 * eps);
        CHECK(dh0.norm() < 1e-6 * std::max<S>(1, total.data.norm()));
      }
      // the base-frame momentum is the paper's h = Mp Vb + Map q̇
      const MatrixX<S> M = crba(m, d, q);
      forwardKinematics(m, d, q, v);
      spatialMomentum(m, d);
      CHECK(relErr(momentumAboutBase(d).data, Vector6<S>(M.topRows(6) * v)) < 1e-12);
      // centroidal momentum: the linear part is M ċ, the angular part about the COM
      const Force<S> hg = centroidalMomentum(d);
      CHECK(relErr(hg.linear(), d.momentum_world.linear()) == 0.0);
      CHECK(relErr(Vector3<S>(hg.angular()), Vector3<S>(d.momentum_world.angular() - d.com.cross(d.momentum_world.linear()))) < 1e-12);
    }
  }
}

TEST_CASE("a free-floating system with a very heavy base tends to the fixed-base result", "[dynamics]") {
  test::RandomTree<S> r(1400);
  const Model<S> fixed = r.tree(BaseMode::Fixed, 10, 2);
  // Build both from one description: the fixed model's bodies re-attached to a heavy floating base.
  Data<S> df(fixed);
  double previous = 1e300;
  for (S k : {1e2, 1e4, 1e6}) {
    ModelBuilder<S> b;
    const RigidInertia<S>& I0 = fixed.inertia(0);
    b.setBase(fixed.bodyName(0), RigidInertia<S>(I0.mass * k, I0.h * k, I0.I * k), BaseMode::FreeFloating);
    for (Index i = 1; i < fixed.bodies(); ++i)
      b.addBody(fixed.bodyName(i), fixed.bodyName(fixed.parent(i)), fixed.jointName(i), fixed.joint(i),
                fixed.jointPlacement(i), fixed.inertia(i));
    const Model<S> fl = b.build();
    Data<S> d(fl);
    test::RandomTree<S> rs(7);
    const VectorX<S> qf = rs.config(fixed), vf = rs.velocity(fixed), tf = rs.velocity(fixed);
    VectorX<S> q(fl.nq()), v = VectorX<S>::Zero(fl.nv()), tau = VectorX<S>::Zero(fl.nv());
    q << 0, 0, 0, 0, 0, 0, 1, qf;
    v.tail(fixed.nv()) = vf;
    tau.tail(fixed.nv()) = tf;
    const VectorX<S> a_fixed = aba(fixed, df, qf, vf, tf);
    const VectorX<S> a = aba(fl, d, q, v, tau);
    const double err = relErr(VectorX<S>(a.tail(fixed.nv())), a_fixed);
    CHECK(err < 20.0 / k);  // O(1/k)
    CHECK(err < previous);
    previous = err;
  }
}

TEST_CASE("joint reaction wrenches hold a fixed-base robot against gravity", "[dynamics]") {
  test::RandomTree<S> r(1500);
  const Model<S> m = r.tree(BaseMode::Fixed, 8, 2, /*gravity=*/true);
  Data<S> d(m);
  const VectorX<S> q = r.config(m);
  rnea(m, d, q, VectorX<S>::Zero(m.nv()), VectorX<S>::Zero(m.nv()));
  jointReactions(m, d);
  forwardKinematics(m, d, q);
  centerOfMass(m, d);
  // the weld of the base carries the whole weight: force −M g, moment c × (−M g), in base = world coordinates
  const Vector3<S> lift = -m.totalMass() * m.gravity();
  CHECK(relErr(Vector3<S>(d.reaction[0].tail<3>()), lift) < 1e-12);
  CHECK(relErr(Vector3<S>(d.reaction[0].head<3>()), Vector3<S>(d.com.cross(lift))) < 1e-12);
  // each joint's reaction is the constrained part of its wrench: Φ^T f = τ and Φᶜ^T f = reaction
  for (Index i = 1; i < m.bodies(); ++i) {
    const Joint<S>& j = m.joint(i);
    Matrix6<S> full;
    full << j.Phi.leftCols(j.nv), j.PhiC.leftCols(6 - j.nv);
    Vector6<S> proj;
    proj << d.tau.segment(m.vIndex(i), j.nv), d.reaction[i].head(6 - j.nv);
    CHECK(relErr(Vector6<S>(full.transpose() * d.f[i].data), proj) < 1e-14);
  }
}

TEST_CASE("passive force laws", "[dynamics]") {
  test::RandomTree<S> r(1600);
  ModelBuilder<S> b;
  b.setBase("base", r.inertia(), BaseMode::Flexible);
  b.addBody("l1", "base", "j1", Joint<S>::revolute(Vector3<S>::UnitZ()), r.transform(), r.inertia());
  b.addBody("l2", "l1", "j2", Joint<S>::prismatic(Vector3<S>::UnitX()), r.transform(), r.inertia());
  b.addBody("l3", "l2", "j3", Joint<S>::revolute(Vector3<S>::UnitY()), r.transform(), r.inertia());
  Matrix6<S> Kb = Matrix6<S>::Identity() * 100, Db = Matrix6<S>::Identity() * 3;
  Kb(0, 1) = Kb(1, 0) = 10;
  b.setBaseSpring(Kb, Db, Transform<S>::translation(Vector3<S>(0, 0, 1)));
  b.setForceLaw("j1", ForceLaw::SpringDamper, 50.0, 0.5);
  b.setRestConfiguration("j1", VectorX<S>::Constant(1, 0.2));
  b.setForceLaw("j2", ForceLaw::Prescribed);
  const Model<S> m = b.build();
  Data<S> d(m);
  const VectorX<S> q = r.config(m), v = r.velocity(m), pres = r.velocity(m);
  passiveForces(m, d, q, v, pres);
  CHECK(d.tau_passive[6] == Approx(-0.5 * v[6] - 50.0 * (q[7] - 0.2)).epsilon(1e-14));
  CHECK(d.tau_passive[7] == pres[7]);
  CHECK(d.tau_passive[8] == 0.0);  // active
  // the base spring acts on the proper SE(3) error from the rest pose, through J_r⁻ᵀ (the gradient of ½ Δxᵀ Kb Δx)
  const Vector6<S> dx = difference(m, m.restConfiguration(), q).head<6>();
  const Vector6<S> fb = -Db * v.head<6>() - rightJacobianInverseSE3<S>(dx).transpose() * (Kb * dx);
  CHECK(relErr(Vector6<S>(d.tau_passive.head<6>()), fb) < 1e-14);
  // at the rest pose with no velocity the springs are relaxed
  passiveForces(m, d, m.restConfiguration(), VectorX<S>::Zero(m.nv()), VectorX<S>::Zero(m.nv()));
  CHECK(d.tau_passive.norm() == 0.0);
}

TEST_CASE("staged entry points: the passive laws and the tree recursions in one call", "[dynamics][staged]") {
  test::RandomTree<S> r(1700);
  ModelBuilder<S> b;
  b.setBase("base", r.inertia(), BaseMode::Flexible);
  b.addBody("l1", "base", "j1", Joint<S>::revolute(Vector3<S>::UnitZ()), r.transform(), r.inertia());
  b.addBody("l2", "l1", "j2", Joint<S>::prismatic(Vector3<S>::UnitX()), r.transform(), r.inertia());
  b.addBody("l3", "l2", "j3", Joint<S>::revolute(Vector3<S>::UnitY()), r.transform(), r.inertia());
  b.addBody("l4", "l3", "j4", Joint<S>::spherical(), r.transform(), r.inertia());
  b.addBody("l5", "base", "j5", Joint<S>::revolute(r.unit()), r.transform(), r.inertia());
  Matrix6<S> Kb = Matrix6<S>::Identity() * 100, Db = Matrix6<S>::Identity() * 3;
  b.setBaseSpring(Kb, Db, Transform<S>::translation(Vector3<S>(0, 0, 1)));
  b.setForceLaw("j1", ForceLaw::SpringDamper, 50.0, 0.5);
  b.setRestConfiguration("j1", VectorX<S>::Constant(1, 0.2));
  b.setForceLaw("j2", ForceLaw::Prescribed);
  b.setForceLaw("j4", ForceLaw::SpringDamper, 20.0, 0.1);
  b.setForceLaw("j5", ForceLaw::Free);
  b.setGravity(Vector3<S>(0, 0, -9.81));
  const Model<S> m = b.build();
  Data<S> d(m), d2(m);
  for (int n = 0; n < 10; ++n) {
    const VectorX<S> q = r.config(m), v = r.velocity(m);
    VectorX<S> cmd = r.velocity(m);
    const std::vector<Force<S>> fext = randomWrenches(r, m);
    // forward: the laws' forces (prescribed ones come with the command) added to the command, then ABA
    const VectorX<S> qdd = forwardDynamics(m, d, q, v, cmd, &fext);
    passiveForces(m, d2, q, v, VectorX<S>::Zero(m.nv()));  // the spring–damper part alone
    const VectorX<S> by_hand = aba(m, d2, q, v, VectorX<S>(cmd + d2.tau_passive), &fext);
    CHECK(relErr(qdd, by_hand) < 1e-14);
    CHECK(relErr(d.tau_passive, d2.tau_passive) == 0.0);
    CHECK(d.tau_passive[m.vIndex(5)] == 0.0);  // the free joint's law gives nothing
    // inverse: the same command back from the motion it produced
    const VectorX<S> cmd_back = inverseDynamics(m, d, q, v, qdd, &fext);
    CHECK(relErr(cmd_back, cmd) < 1e-9);
    CHECK(relErr(VectorX<S>(d.tau - d.tau_passive), cmd_back) == 0.0);
    // an unactuated free joint: the motion it makes on its own needs no force there
    cmd[m.vIndex(5)] = 0.0;
    const VectorX<S> qdd0 = forwardDynamics(m, d, q, v, cmd);
    CHECK(std::abs(inverseDynamics(m, d, q, v, qdd0)[m.vIndex(5)]) < 1e-9 * (1 + cmd.norm()));
  }
}

TEST_CASE("spring forces are the exact gradient of the spring potential: coupled Kb, spherical, free, planar", "[dynamics]") {
  test::RandomTree<S> r(1800);
  ModelBuilder<S> b;
  b.setBase("base", r.inertia(), BaseMode::Flexible);
  b.addBody("l1", "base", "j1", Joint<S>::spherical(), r.transform(), r.inertia());
  b.addBody("l2", "l1", "j2", Joint<S>::free(), r.transform(), r.inertia());
  b.addBody("l3", "l2", "j3", Joint<S>::planar(), r.transform(), r.inertia());
  b.addBody("l4", "l3", "j4", Joint<S>::revolute(r.unit()), r.transform(), r.inertia());
  Matrix6<S> A = Matrix6<S>::NullaryExpr([&] { return r.uniform(-1, 1); });
  const Matrix6<S> Kb = 100 * (A * A.transpose() + 0.5 * Matrix6<S>::Identity());  // SPD, coupled, not isotropic
  b.setBaseSpring(Kb, Matrix6<S>::Identity(), Transform<S>::fromPose(r.rotation(), r.vec()));
  const std::vector<std::vector<S>> K = {{20, 50, 90}, {10, 30, 60, 200, 400, 700}, {150, 300, 40}, {25}};
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < static_cast<int>(K[i].size()); ++k)
      b.setForceLaw("j" + std::to_string(i + 1), ForceLaw::SpringDamper, K[i][k], 0.3, k);
  const Model<S> m = b.build();
  Data<S> d(m);
  const VectorX<S> zero = VectorX<S>::Zero(m.nv());
  double e_new = 0, e_old[5] = {1e9, 1e9, 1e9, 1e9, 1e9};  // worst new mismatch; the old law's smallest per joint
  for (int n = 0; n < 5; ++n) {
    // random and small displacements from the rest configuration
    const VectorX<S> q = n < 3 ? r.config(m) : integrate(m, m.restConfiguration(), VectorX<S>(0.2 * r.velocity(m)));
    passiveForces(m, d, q, zero, zero);  // v = 0: the springs alone
    VectorX<S> g(m.nv());  // −∂U/∂v_k along q ⊕ h e_k, 4th-order central differences
    const S h = 1e-3;
    for (Index k = 0; k < m.nv(); ++k) {
      const auto U = [&](S e) { return springPotentialEnergy(m, integrate(m, q, VectorX<S>(e * VectorX<S>::Unit(m.nv(), k)))); };
      g[k] = -(-U(2 * h) + 8 * U(h) - 8 * U(-h) + U(-2 * h)) / (12 * h);
    }
    e_new = std::max(e_new, relErr(d.tau_passive, g));
    // the old law −K Δx, joint by joint
    const VectorX<S> dx = difference(m, m.restConfiguration(), q);
    VectorX<S> old = -(m.stiffness().array() * dx.array()).matrix();
    old.head<6>() = -Kb * dx.head<6>();
    const Index at[6] = {0, 6, 9, 15, 18, 19};
    for (int i = 0; i < 5; ++i) {
      const Index a = at[i], len = at[i + 1] - a;
      const double e = relErr(VectorX<S>(old.segment(a, len)), VectorX<S>(g.segment(a, len)));
      e_old[i] = std::min(e_old[i], e);
    }
    CHECK(d.tau_passive[18] == old[18]);  // revolute: exact already, unchanged
  }
  WARN("spring force vs −∂U/∂q: " << e_new << "; the old −K Δx's smallest mismatch: base " << e_old[0] << ", spherical "
                                  << e_old[1] << ", free " << e_old[2] << ", planar " << e_old[3] << ", revolute " << e_old[4]);
  CHECK(e_new < 1e-10);
  for (int i = 0; i < 4; ++i) CHECK(e_old[i] > 1e-3);
  CHECK(e_old[4] < 1e-10);
  // even an isotropic base stiffness diag(kr 1, kt 1) needs the Jacobian on SE(3) (its ω × v coupling)
  const Vector6<S> dx = (Vector6<S>() << 0.3, -0.2, 0.5, 0.4, 0.1, -0.3).finished();
  Vector6<S> Kiso;
  Kiso << 100, 100, 100, 1000, 1000, 1000;
  Vector6<S> grad;
  const Transform<S> X = expSE3<S>(dx);
  for (int k = 0; k < 6; ++k) {
    const auto U = [&](S e) {
      const Vector6<S> x = logSE3<S>(expSE3<S>(Vector6<S>(e * Vector6<S>::Unit(k))) * X);
      return x.dot(Kiso.asDiagonal() * x) / 2;
    };
    grad[k] = (-U(2e-3) + 8 * U(1e-3) - 8 * U(-1e-3) + U(-2e-3)) / 12e-3;
  }
  CHECK(relErr(Vector6<S>(rightJacobianInverseSE3<S>(dx).transpose() * Kiso.asDiagonal() * dx), grad) < 1e-10);
  CHECK(relErr(Vector6<S>(Kiso.asDiagonal() * dx), grad) > 1e-2);
}
