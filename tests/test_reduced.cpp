// The reduced (Schur-complement) operators of Eq. 28: the recursive fast path, the paper's explicit dense products and
// the partitioned form of Appendix A agree; Lemmas B1 and B2; each erratum of the notes that touches these operators
// gets a first-principles test (ABA, RNEA, momentum, a numerically integrated free-floating motion, the heavy-base
// limit).
#include <catch2/catch.hpp>

#include <cstdio>

#include "support/random_model.hpp"
#include "unidyn/algorithm/reduced.hpp"
#include "unidyn/reference/partitioned.hpp"
#include "unidyn/reference/reduced.hpp"

using namespace unidyn;
using S = double;

namespace {

// test::relErr, with empty operands (no passive DoF) agreeing trivially.
template <typename A, typename B>
double rel(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return b.size() == 0 && a.size() == 0 ? 0.0 : test::relErr(a, b);
}

// The largest error seen per quantity, printed at the end of a test case (for the record, not the verdict).
struct MaxErr {
  const char* what;
  double worst = 0.0;
  explicit MaxErr(const char* w) : what(w) {}
  double operator()(double e) {
    worst = std::max(worst, e);
    return e;
  }
  ~MaxErr() { std::printf("  max error %-58s %.3e\n", what, worst); }
};

// A copy of `src` with some joint DoFs made passive (free or spring–damper), one DoF of a multi-DoF joint at a time,
// so that joints mix active and passive DoFs.
Model<S> withPassiveDofs(const Model<S>& src, test::RandomTree<S>& r, double fraction) {
  ModelBuilder<S> b;
  b.setBase(src.bodyName(0), src.inertia(0), src.baseMode(), src.joint(0), src.jointName(0));
  for (Index i = 1; i < src.bodies(); ++i)
    b.addBody(src.bodyName(i), src.bodyName(src.parent(i)), src.jointName(i), src.joint(i), src.jointPlacement(i),
              src.inertia(i));
  for (Index f = 0; f < src.frames(); ++f) {
    const Frame<S>& fr = src.frame(f);
    if (fr.name == src.bodyName(fr.body)) continue;  // a body's own frame
    b.addFrame(fr.name, src.bodyName(fr.body), fr.placement);
  }
  for (Index f : src.endEffectors()) b.addEndEffector(src.frame(f).name);
  b.setGravity(src.gravity());
  int marked = 0;
  for (Index i = 1; i < src.bodies(); ++i)
    for (int k = 0; k < src.joint(i).nv; ++k)
      if (r.uniform(0, 1) < fraction && marked + 2 < src.nv() - src.baseDofs()) {
        ++marked;
        if (r.integer(0, 1)) b.setForceLaw(src.jointName(i), ForceLaw::Free, 0.0, 0.0, k);
        else b.setForceLaw(src.jointName(i), ForceLaw::SpringDamper, 10.0, 0.5, k);
      }
  return b.build();
}

// A random passive set: each DoF with probability `fraction`, at least one DoF left active.
std::vector<Index> randomPassiveSet(const Model<S>& m, test::RandomTree<S>& r, double fraction) {
  std::vector<Index> p;
  for (Index k = 0; k < m.nv() - 1; ++k)
    if (r.uniform(0, 1) < fraction) p.push_back(k);
  return p;
}

// The frames' wrenches fe (exerted by the robot on the environment, frame coordinates) as body wrenches acting on
// the robot, for rnea and aba.
std::vector<Force<S>> frameWrenchesOnRobot(const Model<S>& m, const std::vector<Index>& frames, const VectorX<S>& fe) {
  std::vector<Force<S>> f(m.bodies(), Force<S>::Zero());
  for (size_t e = 0; e < frames.size(); ++e) {
    const Force<S> w(Vector6<S>(-fe.segment<6>(6 * static_cast<Index>(e))));
    f[m.frame(frames[e]).body] += frameWrenchToBody(m, frames[e], w);
  }
  return f;
}

VectorX<S> randomVector(test::RandomTree<S>& r, Index n) {
  VectorX<S> x(n);
  for (Index k = 0; k < n; ++k) x[k] = r.uniform(-1, 1);
  return x;
}

}  // namespace

TEST_CASE("partitions: the default, base-only and chosen sets; clear errors", "[reduced]") {
  test::RandomTree<S> r(3000);
  const Model<S> m0 = r.tree(BaseMode::FreeFloating, 9, 2);
  const Model<S> m = withPassiveDofs(m0, r, 0.3);
  const Partition<S> P(m);
  for (Index k = 0; k < m.nv(); ++k) CHECK(P.isPassive(k) == (k < 6 || !m.isActive(k)));
  CHECK(P.np() + P.na() == m.nv());
  CHECK(P.np() > 6);
  CHECK(Partition<S>::baseOnly(m).isBaseOnly(6));
  CHECK_FALSE(P.isBaseOnly(6));
  const Partition<S> Q(m, {9, 2, 4});
  CHECK(Q.passive() == std::vector<Index>{2, 4, 9});
  CHECK(Q.slot(4) == 1);
  CHECK(Q.slot(3) == 2);  // 0, 1, 3: the third active DoF
  // a mobile base's DoFs are passive by default even though its force law is active
  const Model<S> mob = r.tree(BaseMode::Mobile, 5, 2);
  CHECK(Partition<S>(mob).np() == 3);
  CHECK(Partition<S>(r.tree(BaseMode::Fixed, 5, 2)).np() == 0);

  const auto message = [&](const std::vector<Index>& p) {
    try {
      Partition<S> bad(m, p);
    } catch (const ModelError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(message({3, 7, 3}), Catch::Contains("passive index 3 is listed twice"));
  CHECK_THAT(message({m.nv()}), Catch::Contains("out of range"));
  CHECK_THAT(message({-1}), Catch::Contains("passive index -1"));
  std::vector<Index> all;
  for (Index k = 0; k < m.nv(); ++k) all.push_back(k);
  CHECK_THAT(message(all), Catch::Contains("active set is empty"));
  // workspace checks
  CHECK_THROWS_WITH(ReducedWorkspace<S>(mob, P), Catch::Contains("partition is for nv"));
  CHECK_THROWS_WITH(ReducedWorkspace<S>(m, P, {m.frames()}), Catch::Contains("frame id"));
  ReducedWorkspace<S> ws(m, P);
  Data<S> d(m);
  reducedOperators(m, d, ws, r.config(m), r.velocity(m));
  CHECK_THROWS_WITH(reducedForwardDynamics(ws, VectorX<S>::Zero(ws.na), VectorX<S>::Zero(ws.np), VectorX<S>::Zero(5)),
                    Catch::Contains("fe has 5 entries"));
}

TEST_CASE("a passive set whose Mp is singular is reported", "[reduced]") {
  // two massless passive sliders along one axis carry the same body: their columns of M coincide
  ModelBuilder<S> b;
  test::RandomTree<S> r(3001);
  b.allowDegenerateInertias();
  b.setBase("base", r.inertia(), BaseMode::Fixed);
  b.addBody("s1", "base", "slide1", Joint<S>::prismatic(Vector3<S>::UnitX()), Transform<S>(), RigidInertia<S>::Zero());
  b.addBody("s2", "s1", "slide2", Joint<S>::prismatic(Vector3<S>::UnitX()), Transform<S>(), RigidInertia<S>::Zero());
  b.addBody("arm", "s2", "hinge", Joint<S>::revolute(Vector3<S>::UnitZ()), r.transform(), r.inertia());
  b.setForceLaw("slide1", ForceLaw::Free);
  b.setForceLaw("slide2", ForceLaw::Free);
  const Model<S> m = b.build();
  ReducedWorkspace<S> ws(m, Partition<S>(m));
  Data<S> d(m);
  CHECK_THROWS_WITH(reducedInertia(m, d, ws, r.config(m)), Catch::Contains("Mp (2 × 2") && Catch::Contains("not positive definite"));
}

TEST_CASE("a free base's Mp factor through the centre of mass: G^T G = Mp^{-1}; a singular Mp is reported", "[reduced]") {
  test::RandomTree<S> r(3002);
  for (int k = 0; k < 50; ++k) {
    // a rigid inertia seen from a random origin: c far from it, so I about the origin differs much from I_c
    const RigidInertia<S> I = r.inertia().transformedBack(r.transform());
    const Matrix6<S> Mp = I.toMatrix();
    FreeBaseFactor<S> F;
    REQUIRE(freeBaseFactor(I.I, I.h, I.mass, F) == -1);
    Matrix6<S> G = Matrix6<S>::Zero(), X = Matrix6<S>::Zero();  // G and Mp^{-1} column by column
    Vector3<S> y1, y2, x1, x2;
    for (int c = 0; c < 6; ++c) {
      const Vector6<S> e = Vector6<S>::Unit(c);
      F.apply(e.head<3>(), e.tail<3>(), y1, y2, x1, x2);
      G.col(c) << y1, y2;
      X.col(c) << x1, x2;
    }
    CHECK(test::relErr(Matrix6<S>(G.transpose() * G * Mp), Matrix6<S>::Identity()) < 1e-12);
    CHECK(test::relErr(Matrix6<S>(X * Mp), Matrix6<S>::Identity()) < 1e-12);
    FreeBaseFactor<S> F6;  // the same from the 6 × 6 matrix
    REQUIRE(freeBaseFactor(Mp, F6) == -1);
    CHECK(test::relErr(F6.Lc_inv, F.Lc_inv) < 1e-14);
  }
  FreeBaseFactor<S> F;
  CHECK(freeBaseFactor(Matrix3<S>::Identity().eval(), Vector3<S>::Zero().eval(), S(0), F) == 3);  // no mass
  // a point mass: no rotational inertia about its centre of mass
  const Vector3<S> c(0.3, -0.2, 0.5);
  const RigidInertia<S> point = RigidInertia<S>::fromMassComInertia(2.0, c, Matrix3<S>::Zero());
  CHECK(freeBaseFactor(point.I, point.h, point.mass, F) >= 0);
}

TEST_CASE("recursive, explicit and partitioned reduced operators agree", "[reduced][reference]") {
  MaxErr e_dense("recursive vs explicit (Eq. 28, dense), base-only partition");
  MaxErr e_part("recursive vs partitioned (Appendix A), every partition");
  MaxErr e_sec10("Eq. 28 vs Appendix A (A2 as printed, A9) (section 10's claim)");
  int mixed = 0;
  for (BaseMode mode : test::kBaseModes) {
    for (bool gravity : {false, true}) {
      test::RandomTree<S> r(3100 + 2 * static_cast<int>(mode) + gravity);
      const Model<S> m0 = r.tree(mode, 12, 3, gravity);
      const Model<S> mp = withPassiveDofs(m0, r, 0.25);
      INFO("base " << toString(mode) << (gravity ? ", gravity" : ""));
      for (int n = 0; n < 2; ++n) {
        // the paper's partition, the model's default (passive joint DoFs), and an arbitrary one
        const std::vector<std::pair<const Model<S>*, Partition<S>>> cases{
            {&m0, Partition<S>::baseOnly(m0)}, {&mp, Partition<S>(mp)}, {&m0, Partition<S>(m0, randomPassiveSet(m0, r, 0.3))}};
        for (const auto& [mptr, P] : cases) {
          const Model<S>& m = *mptr;
          for (Index i = 1; i < m.bodies(); ++i) {  // count the multi-DoF joints that mix active and passive DoFs
            int passive = 0;
            for (int k = 0; k < m.joint(i).nv; ++k) passive += P.isPassive(m.vIndex(i) + k);
            mixed += passive > 0 && passive < m.joint(i).nv;
          }
          Data<S> d(m);
          ReducedWorkspace<S> ws(m, P);
          const VectorX<S> q = r.config(m), v = r.velocity(m);
          reducedOperators(m, d, ws, q, v);
          operationalSpaceInverseInertia(ws);
          const reference::PartitionedReduced<S> pr = reference::partitionedReduced(m, P, q, v);
          INFO("np = " << P.np() << ", na = " << P.na());
          CHECK(e_part(rel(ws.Mp, pr.Mp)) < 1e-10);
          CHECK(e_part(rel(ws.Map, pr.Map)) < 1e-10);
          CHECK(e_part(rel(ws.Ma, pr.Ma)) < 1e-10);
          CHECK(e_part(rel(ws.Cp, pr.Cp)) < 1e-10);
          CHECK(e_part(rel(ws.Ca, pr.Ca)) < 1e-10);
          CHECK(e_part(rel(ws.M, pr.M)) < 1e-10);
          CHECK(e_part(rel(ws.C, pr.C)) < 1e-10);
          CHECK(e_part(rel(ws.JD, pr.JD)) < 1e-10);
          CHECK(e_part(rel(ws.J, pr.J)) < 1e-10);
          CHECK(e_part(rel(MatrixX<S>(ws.J.transpose()), pr.JT)) < 1e-10);  // J^T = Ja − Map^T Mp^{-1} Jp
          CHECK(rel(ws.M, MatrixX<S>(ws.M.transpose())) == 0.0);
          // Eq. 48: H is the whole system's inverse operational-space inertia
          const MatrixX<S> H = pr.J_full * pr.M_full.llt().solve(pr.J_full.transpose());
          CHECK(e_part(rel(ws.H, H)) < 1e-10);
          // the transpose form of every frame's generalized Jacobian
          MatrixX<S> Jf(6, ws.na), Jt(6, m.nv()), Jtp(6, P.np()), Jta(6, P.na());
          generalizedJacobian(m, d, ws, m.frameId("tool_on_link1"), ReferenceFrame::Local, Jf);
          forwardKinematics(m, d, q);  // the reduced operators work in base coordinates, not from the world
          frameJacobian(m, d, m.frameId("tool_on_link1"), ReferenceFrame::Local, Jt);
          for (Index k = 0; k < P.np(); ++k) Jtp.col(k) = Jt.col(P.passive()[k]);
          for (Index k = 0; k < P.na(); ++k) Jta.col(k) = Jt.col(P.active()[k]);
          CHECK(e_part(rel(Jf, MatrixX<S>(Jta - Jtp * pr.JD))) < 1e-10);

          // the parts alone (a fresh workspace each): each fills what it names, to the same values
          {
            Data<S> d2(m);
            ReducedWorkspace<S> w1(m, P), w2(m, P), w3(m, P);
            disturbanceJacobian(m, d2, w1, q);
            CHECK(e_part(rel(w1.Mp, pr.Mp)) < 1e-10);
            CHECK(e_part(rel(w1.Map, pr.Map)) < 1e-10);
            CHECK(e_part(rel(w1.JD, pr.JD)) < 1e-10);
            schurComplement(m, d2, w2, q);
            CHECK(e_part(rel(w2.Ma, pr.Ma)) < 1e-10);
            CHECK(e_part(rel(w2.M, pr.M)) < 1e-10);
            generalizedJacobians(m, d2, w3, q, ReferenceFrame::Local);
            CHECK(e_part(rel(w3.J, pr.J)) < 1e-10);
            CHECK(w3.M.isZero(0.0));  // not formed
          }

          // Appendix A's coefficients as printed (A2a–e), the base one more body of the tree: the same operators
          const reference::AppendixA<S> A = reference::appendixA(m, P, q, v);
          CHECK(e_sec10(rel(A.Mp, ws.Mp)) < 1e-10);
          CHECK(e_sec10(rel(A.Map, ws.Map)) < 1e-10);
          CHECK(e_sec10(rel(A.Ma, ws.Ma)) < 1e-10);
          CHECK(e_sec10(rel(A.Cp, ws.Cp)) < 1e-10);
          CHECK(e_sec10(rel(A.Ca, ws.Ca)) < 1e-10);
          CHECK(e_sec10(rel(A.M, ws.M)) < 1e-10);
          CHECK(e_sec10(rel(A.C, ws.C)) < 1e-10);
          CHECK(e_sec10(rel(A.J, ws.J)) < 1e-10);

          if (!P.isBaseOnly(m.baseDofs())) continue;
          const reference::DenseReduced<S> dr = reference::denseReduced(m, q, v);
          CHECK(e_dense(rel(ws.Mp, dr.Mp)) < 1e-10);
          CHECK(e_dense(rel(ws.Map, dr.Map)) < 1e-10);
          CHECK(e_dense(rel(ws.Ma, dr.Ma)) < 1e-10);
          // erratum 5: Cp = Φb^T (bb + Xb^T (Mq a + b)) (plus Mb ab under gravity); Eq. 28's Mb Xb^{-1} Ẋb Vb has no meaning
          CHECK(e_dense(rel(ws.Cp, dr.Cp)) < 1e-10);
          CHECK(e_dense(rel(ws.Ca, dr.Ca)) < 1e-10);
          CHECK(e_dense(rel(ws.M, dr.M)) < 1e-10);
          CHECK(e_dense(rel(ws.C, dr.C)) < 1e-10);
          CHECK(e_dense(rel(ws.JD, dr.JD)) < 1e-10);
          CHECK(e_dense(rel(ws.J, dr.J)) < 1e-10);
          CHECK(e_dense(rel(ws.H_passive, dr.Hb)) < 1e-10);
          // section 10 (erratum 8): the Appendix A model and Eq. 28 are the same operators
          CHECK(e_sec10(rel(pr.M, dr.M)) < 1e-10);
          CHECK(e_sec10(rel(pr.C, dr.C)) < 1e-10);
          CHECK(e_sec10(rel(pr.J, dr.J)) < 1e-10);
          CHECK(e_sec10(rel(pr.Mp, dr.Mp)) < 1e-10);
          CHECK(e_sec10(rel(pr.Map, dr.Map)) < 1e-10);
          CHECK(e_sec10(rel(pr.Cp, dr.Cp)) < 1e-10);
          CHECK(e_sec10(rel(pr.Ca, dr.Ca)) < 1e-10);
          const VectorX<S> T = randomVector(r, P.na()), Tp = randomVector(r, P.np()), fe = randomVector(r, 6 * ws.m);
          const VectorX<S> qdd_A9 = pr.forward(T, Tp, fe);
          VectorX<S> That = T;
          if (P.np() > 0) That -= dr.Map.transpose() * dr.Mp.inverse() * Tp;
          const VectorX<S> qdd_28 = dr.M.llt().solve(That - dr.J.transpose() * fe - dr.C);
          CHECK(e_sec10(rel(qdd_A9, qdd_28)) < 1e-10);
        }
      }
    }
  }
  CHECK(mixed > 20);
  std::printf("  multi-DoF joints mixing active and passive DoFs: %d\n", mixed);
}

TEST_CASE("Lemmas B1 and B2: Appendix B's dense forms equal the Schur-complement coefficients", "[reduced][reference]") {
  MaxErr e("Lemma B1 (B7–B10) and B2 (B14), Eq. 48 base term");
  for (int seed = 0; seed < 4; ++seed) {
    test::RandomTree<S> r(3200 + seed);
    const Model<S> m = r.tree(seed % 2 ? BaseMode::FreeFlying : BaseMode::FreeFloating, 10, 2 + seed % 2);
    for (int n = 0; n < 3; ++n) {
      const VectorX<S> q = r.config(m), v = r.velocity(m);
      const reference::DenseReduced<S> dr = reference::denseReduced(m, q, v);
      REQUIRE(dr.has_lemma_forms);
      CHECK(e(rel(dr.M_B3, dr.M)) < 1e-10);                                      // B7
      CHECK(e(rel(dr.JT_B4, MatrixX<S>(dr.J.transpose()))) < 1e-10);             // B8
      CHECK(e(rel(dr.C_B5, dr.C)) < 1e-10);                                      // B9
      const MatrixX<S> K = dr.Map.transpose() * dr.Mp.inverse();
      CHECK(e(rel(dr.K_B6, K)) < 1e-10);                                         // B10: T̂ = T − Map^T Mp^{-1} fb
      CHECK(e(rel(dr.JD_B15, dr.JD)) < 1e-10);                                   // B14/B15
      CHECK(e(rel(dr.Hb_Eq48, dr.Hb)) < 1e-10);                                  // erratum 4
      CHECK(e(rel(dr.G, dr.Ghat)) < 1e-10);  // the matrix inversion lemma under Eq. 26
      // erratum 4: Eq. 45's printed (E − G Mb^{-1} Xb^T E) cannot be formed (G is 6N × 6N, Mb^{-1} is 6 × 6)
      CHECK(dr.G.cols() != dr.op.Mb.rows());
    }
  }
}

TEST_CASE("reduced forward dynamics equals ABA; reduced inverse dynamics equals RNEA (erratum 1)", "[reduced]") {
  MaxErr e_fd("reduced forward dynamics vs ABA (q̈ and v̇p)");
  MaxErr e_id("reduced inverse dynamics vs RNEA (T, τp)");
  double wrong_sign_min = 1e300;
  for (BaseMode mode : test::kBaseModes) {
    for (bool gravity : {false, true}) {
      test::RandomTree<S> r(3300 + 2 * static_cast<int>(mode) + gravity);
      const Model<S> m0 = r.tree(mode, 12, 3, gravity);
      const Model<S> mp = withPassiveDofs(m0, r, 0.25);
      INFO("base " << toString(mode) << (gravity ? ", gravity" : ""));
      for (int n = 0; n < 3; ++n) {
        const std::vector<std::pair<const Model<S>*, Partition<S>>> cases{
            {&m0, Partition<S>(m0)}, {&mp, Partition<S>(mp)}, {&m0, Partition<S>(m0, randomPassiveSet(m0, r, 0.3))}};
        for (const auto& [mptr, P] : cases) {
          const Model<S>& m = *mptr;
          Data<S> d(m);
          ReducedWorkspace<S> ws(m, P);
          const VectorX<S> q = r.config(m), v = r.velocity(m), tau = r.velocity(m);
          const VectorX<S> fe = randomVector(r, 6 * ws.m);
          const std::vector<Force<S>> fext = frameWrenchesOnRobot(m, ws.frames, fe);
          reducedOperators(m, d, ws, q, v);
          VectorX<S> tau_p(P.np()), tau_a(P.na());
          P.split(tau, tau_p, tau_a);
          reducedForwardDynamics(ws, tau_a, tau_p, fe);
          const VectorX<S> qdd = aba(m, d, q, v, tau, &fext);
          VectorX<S> qdd_p(P.np()), qdd_a(P.na());
          P.split(qdd, qdd_p, qdd_a);
          CHECK(e_fd(rel(ws.qdd_a, qdd_a)) < 1e-10);
          CHECK(e_fd(rel(ws.vdot_p, qdd_p)) < 1e-10);
          // Eq. 37 as printed (V̇b = +JD q̈ + …): the passive accelerations come out wrong
          if (P.np() > 0) {
            const VectorX<S> printed = ws.vdot_p + 2 * ws.JD * ws.qdd_a;
            wrong_sign_min = std::min(wrong_sign_min, rel(printed, qdd_p));
            CHECK(rel(printed, qdd_p) > 1e-3);
          }

          // inverse: from q̈a, τp, fe back to T and v̇p; the full RNEA then has τ[a] = T and τ[p] = τp
          const VectorX<S> qa = randomVector(r, P.na());
          reducedInverseDynamics(ws, qa, tau_p, fe);
          VectorX<S> qdd_full(m.nv());
          P.merge(ws.vdot_p, qa, qdd_full);
          const VectorX<S> tau_full = rnea(m, d, q, v, qdd_full, &fext);
          VectorX<S> tp(P.np()), ta(P.na());
          P.split(tau_full, tp, ta);
          CHECK(e_id(rel(ws.tau_a, ta)) < 1e-10);
          CHECK(e_id(rel(tp, tau_p)) < 1e-10);
          // and the base wrench (passive forces) for chosen passive accelerations
          const VectorX<S> vp = randomVector(r, P.np());
          reducedPassiveForces(ws, vp, qa, fe);
          P.merge(vp, qa, qdd_full);
          P.split(rnea(m, d, q, v, qdd_full, &fext), tp, ta);
          CHECK(e_id(rel(ws.tau_p, tp)) < 1e-10);
        }
      }
    }
  }
  std::printf("  Eq. 37's printed sign: smallest relative error of the passive accelerations %.3e\n", wrong_sign_min);
}

TEST_CASE("end-effector accelerations: V̇e = Jb V̇b + Jq q̈ + J̇ q̇ = J q̈ + z̈ (erratum 2, Eq. A10)", "[reduced]") {
  MaxErr e("V̇e: Eq. 36 and Eq. A10 vs the kinematics");
  for (BaseMode mode : {BaseMode::Mobile, BaseMode::FreeFloating, BaseMode::Flexible}) {
    test::RandomTree<S> r(3400 + static_cast<int>(mode));
    const Model<S> m = withPassiveDofs(r.tree(mode, 11, 3, true), r, 0.2);
    const Partition<S> P(m);
    Data<S> d(m);
    ReducedWorkspace<S> ws(m, P);
    for (int n = 0; n < 5; ++n) {
      const VectorX<S> q = r.config(m), v = r.velocity(m), tau = r.velocity(m), fe = randomVector(r, 6 * ws.m);
      reducedOperators(m, d, ws, q, v);
      VectorX<S> tau_p(P.np()), tau_a(P.na());
      P.split(tau, tau_p, tau_a);
      reducedForwardDynamics(ws, tau_a, tau_p, fe);
      VectorX<S> qdd(m.nv());
      P.merge(ws.vdot_p, ws.qdd_a, qdd);
      forwardKinematics(m, d, q, v, qdd);
      VectorX<S> Ve_dot(6 * ws.m), drift(6 * ws.m);
      for (Index k = 0; k < ws.m; ++k) {
        Ve_dot.segment<6>(6 * k) = frameAcceleration(m, d, ws.frames[k], ReferenceFrame::Local).data;
        drift.segment<6>(6 * k) = frameJacobianDrift(m, d, ws.frames[k], ReferenceFrame::Local).data;
      }
      // Eq. 36 (an end-effector, not an object, acceleration)
      CHECK(e(rel(VectorX<S>(ws.Jp * ws.vdot_p + ws.Ja * ws.qdd_a + drift), Ve_dot)) < 1e-10);
      // Eq. A10: z̈ = J̇ q̇ + Jp Mp^{-1} (τp − Jp^T fe − Cp)
      const VectorX<S> zdd = drift + ws.Jp * ws.Mp.llt().solve(tau_p - ws.Jp.transpose() * fe - ws.Cp);
      CHECK(e(rel(VectorX<S>(ws.J * ws.qdd_a + zdd), Ve_dot)) < 1e-10);
    }
  }
}

TEST_CASE("free-floating velocity kinematics from momentum", "[reduced]") {
  MaxErr e("Vb = Mp^{-1}(h − Map q̇), Ve = J q̇ + Jb Mp^{-1} h");
  for (BaseMode mode : {BaseMode::FreeFloating, BaseMode::FreeFlying}) {
    test::RandomTree<S> r(3500 + static_cast<int>(mode));
    const Model<S> m = r.tree(mode, 13, 3);
    const Partition<S> P(m);
    Data<S> d(m);
    ReducedWorkspace<S> ws(m, P);
    for (int n = 0; n < 10; ++n) {
      const VectorX<S> q = r.config(m), v = r.velocity(m);
      reducedInertia(m, d, ws, q);
      forwardKinematics(m, d, q, v);
      endEffectorJacobians(m, d, ReferenceFrame::Local);
      spatialMomentum(m, d);
      const Vector6<S> h = momentumAboutBase(d).data;
      const VectorX<S> qd = v.tail(P.na());
      passiveVelocityFromMomentum(ws, qd, h);
      CHECK(e(rel(ws.v_p, VectorX<S>(v.head<6>()))) < 1e-10);
      frameTwistsFromMomentum(ws, qd, h);
      CHECK(e(rel(ws.V_e, d.V_ee)) < 1e-10);
    }
  }
}

TEST_CASE("Ve = J q̇ along a free-floating motion integrated from rest with zero momentum (erratum 1)", "[reduced]") {
  test::RandomTree<S> r(3600);
  const Model<S> m = r.tree(BaseMode::FreeFloating, 8, 2);
  const Partition<S> P(m);
  Data<S> d(m);
  ReducedWorkspace<S> ws(m, P, {m.endEffectors().front()});
  const Index f = ws.frames.front();
  VectorX<S> tau = VectorX<S>::Zero(m.nv());
  tau.tail(P.na()) = 2.0 * r.velocity(m).tail(P.na());  // joint torques only: the momentum stays zero
  const S dt = 5e-4;
  const int steps = 200;
  // RK4 of ABA on the configuration manifold (each stage's increment applied with integrate)
  std::vector<VectorX<S>> qs{r.config(m)}, vs{VectorX<S>::Zero(m.nv())};
  for (int k = 0; k < steps; ++k) {
    const VectorX<S>&q = qs.back(), &v = vs.back();
    const VectorX<S> a1 = aba(m, d, q, v, tau);
    const VectorX<S> v2 = v + dt / 2 * a1, a2 = aba(m, d, integrate(m, q, VectorX<S>(dt / 2 * v)), v2, tau);
    const VectorX<S> v3 = v + dt / 2 * a2, a3 = aba(m, d, integrate(m, q, VectorX<S>(dt / 2 * v2)), v3, tau);
    const VectorX<S> v4 = v + dt * a3, a4 = aba(m, d, integrate(m, q, VectorX<S>(dt * v3)), v4, tau);
    qs.push_back(integrate(m, q, VectorX<S>(dt / 6 * (v + 2 * v2 + 2 * v3 + v4))));
    vs.push_back(v + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4));
  }
  double worst = 0, worst_printed = 1e300, worst_h = 0;
  for (int k = 25; k < steps; k += 25) {
    // the frame's world twist by central differences of its integrated placement
    forwardKinematics(m, d, qs[k - 1]);
    const Transform<S> X0 = framePlacement(m, d, f);
    forwardKinematics(m, d, qs[k + 1]);
    const Transform<S> X1 = framePlacement(m, d, f);
    Vector6<S> Ve_fd;
    Ve_fd << logSO3<S>(X1.rotationMatrix() * X0.rotationMatrix().transpose()) / (2 * dt),
        (X1.position() - X0.position()) / (2 * dt);
    // the generalized Jacobian at the midpoint, world-aligned, times the joint rates only
    reducedInertia(m, d, ws, qs[k], ReferenceFrame::WorldAligned);
    const VectorX<S> qd = vs[k].tail(P.na());
    const Vector6<S> Ve = ws.J * qd;
    worst = std::max(worst, rel(Ve, Ve_fd));
    // Eq. 37's printed sign gives J = Jq + Jb JD
    const Vector6<S> Ve_printed = (ws.Ja + ws.Jp * ws.JD) * qd;
    worst_printed = std::min(worst_printed, rel(Ve_printed, Ve_fd));
    forwardKinematics(m, d, qs[k], vs[k]);
    worst_h = std::max(worst_h, spatialMomentum(m, d).data.norm());
  }
  std::printf("  integrated free-floating motion: |J q̇ − Ve| %.3e (relative), printed sign %.3e, |h| %.3e\n", worst,
              worst_printed, worst_h);
  CHECK(worst_h < 1e-6);  // the stages' body-frame increments drop dexp's commutator terms: O(dt²) drift
  CHECK(worst < 1e-6);
  CHECK(worst_printed > 1e-2);
}

TEST_CASE("the reaction null space leaves the base undisturbed", "[reduced]") {
  MaxErr e("reaction null space: |Map N|, |N^T N − 1|, base twist from zero momentum");
  for (int seed = 0; seed < 4; ++seed) {
    test::RandomTree<S> r(3700 + seed);
    const Model<S> m0 = r.tree(seed == 3 ? BaseMode::Mobile : BaseMode::FreeFloating, 12, 2);
    const Model<S> m = seed == 2 ? withPassiveDofs(m0, r, 0.15) : m0;
    const Partition<S> P(m);
    Data<S> d(m);
    ReducedWorkspace<S> ws(m, P);
    for (int n = 0; n < 5; ++n) {
      reducedInertia(m, d, ws, r.config(m));
      const Index k = reactionNullSpace(ws);
      Eigen::FullPivLU<MatrixX<S>> lu(ws.Map);
      CHECK(k == P.na() - lu.rank());
      REQUIRE(k > 0);
      const MatrixX<S> N = ws.N.leftCols(k);
      CHECK(e(rel(MatrixX<S>(ws.Map * N), MatrixX<S>::Zero(P.np(), k)) / std::max(1.0, ws.Map.norm())) < 1e-12);
      CHECK(e(rel(MatrixX<S>(N.transpose() * N), MatrixX<S>::Identity(k, k))) < 1e-12);
      CHECK(e(rel(MatrixX<S>(ws.P_null * ws.P_null), ws.P_null)) < 1e-12);
      // any joint motion in the null space, with zero momentum, leaves the passive (base) velocities zero
      const VectorX<S> qd = ws.P_null * randomVector(r, P.na());
      passiveVelocityFromMomentum(ws, qd, VectorX<S>::Zero(P.np()));
      CHECK(e(ws.v_p.norm()) < 1e-12);
      // and the projector removes exactly the motions that disturb it (the row space of Map)
      const VectorX<S> disturbing = ws.Map.transpose() * randomVector(r, P.np());
      CHECK(e((ws.P_null * disturbing).norm() / disturbing.norm()) < 1e-12);
    }
  }
}

TEST_CASE("M^{-1} and the operational-space inverse inertia", "[reduced]") {
  MaxErr e("M^{-1} M = 1, H_active = J M^{-1} J^T, H = J_full Mfull^{-1} J_full^T");
  for (BaseMode mode : test::kBaseModes) {
    test::RandomTree<S> r(3800 + static_cast<int>(mode));
    const Model<S> m = withPassiveDofs(r.tree(mode, 12, 3), r, 0.2);
    const Partition<S> P(m);
    Data<S> d(m);
    ReducedWorkspace<S> ws(m, P);
    const VectorX<S> q = r.config(m);
    reducedInertia(m, d, ws, q);
    inverseReducedInertia(ws);
    operationalSpaceInverseInertia(ws);
    CHECK(e(rel(MatrixX<S>(ws.Minv * ws.M), MatrixX<S>::Identity(P.na(), P.na()))) < 1e-10);
    CHECK(e(rel(ws.H_active, MatrixX<S>(ws.J * ws.M.inverse() * ws.J.transpose()))) < 1e-10);
    const MatrixX<S> Mfull = crba(m, d, q);
    CHECK(e(rel(ws.H, MatrixX<S>(ws.J_full * Mfull.llt().solve(ws.J_full.transpose())))) < 1e-10);
    // the whole system's inverse from the blocks of the reduction
    inverseGeneralizedInertia(ws);
    CHECK(e(rel(MatrixX<S>(ws.Minv_full * Mfull), MatrixX<S>::Identity(m.nv(), m.nv()))) < 1e-10);
    CHECK(rel(ws.Minv_full, MatrixX<S>(ws.Minv_full.transpose())) == 0.0);
  }
}

TEST_CASE("a fixed base is exact (M = Ma, J = Jq) and a heavy free base tends to it (erratum 7)", "[reduced]") {
  test::RandomTree<S> r(3900);
  const Model<S> fixed = r.tree(BaseMode::Fixed, 10, 2);
  Data<S> df(fixed);
  ReducedWorkspace<S> wf(fixed, Partition<S>(fixed));
  REQUIRE(wf.np == 0);
  test::RandomTree<S> rs(7);
  const VectorX<S> qf = rs.config(fixed), vf = rs.velocity(fixed);
  reducedOperators(fixed, df, wf, qf, vf);
  CHECK(rel(wf.M, crba(fixed, df, qf)) < 1e-14);  // no base rows at all: nothing is eliminated
  CHECK(wf.C == nonLinearEffects(fixed, df, qf, vf));
  CHECK(wf.J == wf.J_full);
  double previous = 1e300;
  for (S k : {1e2, 1e4, 1e6}) {
    ModelBuilder<S> b;
    const RigidInertia<S>& I0 = fixed.inertia(0);
    b.setBase(fixed.bodyName(0), RigidInertia<S>(I0.mass * k, I0.h * k, I0.I * k), BaseMode::FreeFloating);
    for (Index i = 1; i < fixed.bodies(); ++i)
      b.addBody(fixed.bodyName(i), fixed.bodyName(fixed.parent(i)), fixed.jointName(i), fixed.joint(i),
                fixed.jointPlacement(i), fixed.inertia(i));
    for (Index f : fixed.endEffectors())
      b.addFrame(fixed.frame(f).name, fixed.bodyName(fixed.frame(f).body), fixed.frame(f).placement, true);
    const Model<S> fl = b.build();
    Data<S> d(fl);
    ReducedWorkspace<S> ws(fl, Partition<S>(fl));
    VectorX<S> q(fl.nq()), v = VectorX<S>::Zero(fl.nv());
    q << 0, 0, 0, 0, 0, 0, 1, qf;
    v.tail(fixed.nv()) = vf;
    reducedOperators(fl, d, ws, q, v);
    const double err = std::max({rel(ws.M, wf.M), rel(ws.J, wf.J), rel(ws.C, wf.C)});
    std::printf("  base mass × %.0e: |M − Ma|, |J − Jq|, |C − Ca| ≤ %.3e\n", k, err);
    CHECK(err < 200.0 / k);  // O(1/k)
    CHECK(err < previous / 40);
    previous = err;
  }
}

TEST_CASE("the reduced operators are templated on the scalar: long double agrees with double", "[reduced]") {
  using L = long double;
  test::RandomTree<S> rd(4000);
  test::RandomTree<L> rl(4000);  // the same draws, in long double
  const Model<S> md = rd.tree(BaseMode::FreeFloating, 9, 2, true);
  const Model<L> ml = rl.tree(BaseMode::FreeFloating, 9, 2, true);
  Data<S> dd(md);
  Data<L> dl(ml);
  ReducedWorkspace<S> wd(md, Partition<S>(md, {0, 1, 2, 3, 4, 5, 8}));
  ReducedWorkspace<L> wl(ml, Partition<L>(ml, {0, 1, 2, 3, 4, 5, 8}));
  const VectorX<S> q = rd.config(md), v = rd.velocity(md);
  reducedOperators(md, dd, wd, q, v);
  reducedOperators(ml, dl, wl, VectorX<L>(q.cast<L>()), VectorX<L>(v.cast<L>()));
  CHECK(rel(MatrixX<S>(wl.M.cast<S>()), wd.M) < 1e-12);
  CHECK(rel(VectorX<S>(wl.C.cast<S>()), wd.C) < 1e-12);
  CHECK(rel(MatrixX<S>(wl.J.cast<S>()), wd.J) < 1e-12);
  CHECK(rel(MatrixX<S>(wl.JD.cast<S>()), wd.JD) < 1e-12);
}

TEST_CASE("the position stage runs once per q: the stamp sees another q, another Data, a crba in between", "[reduced][stages]") {
  test::RandomTree<S> r(4100);
  const Model<S> m0 = r.tree(BaseMode::FreeFloating, 10, 2, true);
  const Model<S> mp = withPassiveDofs(m0, r, 0.25);
  const std::vector<std::pair<const Model<S>*, Partition<S>>> cases{{&m0, Partition<S>(m0)}, {&mp, Partition<S>(mp)}};
  for (const auto& [mptr, P] : cases) {
    const Model<S>& m = *mptr;
    Data<S> d(m), d2(m);
    ReducedWorkspace<S> ws(m, P);
    INFO("free base fast path: " << ws.free_base << ", np = " << P.np());
    const VectorX<S> q = r.config(m), q2 = r.config(m), v = r.velocity(m);
    // the reference: each part in a fresh workspace and a fresh Data
    const auto fresh = [&](auto&& call) {
      Data<S> df(m);
      ReducedWorkspace<S> wf(m, P);
      call(df, wf);
      return wf;
    };
    const ReducedWorkspace<S> jw = fresh([&](Data<S>& df, ReducedWorkspace<S>& wf) {
      generalizedJacobians(m, df, wf, q, ReferenceFrame::WorldAligned);
    });
    const ReducedWorkspace<S> all = fresh([&](Data<S>& df, ReducedWorkspace<S>& wf) { reducedOperators(m, df, wf, q, v); });

    schurComplement(m, d, ws, q);
    CHECK(ws.position_passes == 1);
    // other algorithms between the stages rewrite the placements X_up (the base's too), not the composite inertias
    forwardKinematics(m, d, q2, v);
    rnea(m, d, q2, v, v);
    aba(m, d, q2, v, v);
    generalizedJacobians(m, d, ws, q, ReferenceFrame::WorldAligned);
    CHECK(ws.position_passes == 1);  // the pass is not run again
    CHECK(rel(ws.J, jw.J) == 0.0);   // and the result is the fresh one, to the bit
    reducedInertia(m, d, ws, q);
    reducedBias(m, d, ws, q, v);
    CHECK(ws.position_passes == 1);
    CHECK(rel(ws.M, all.M) == 0.0);
    CHECK(rel(ws.J, all.J) == 0.0);
    CHECK(rel(ws.C, all.C) == 0.0);
    const VectorX<S> q_same = q;  // equal values in other storage: the same stamp
    disturbanceJacobian(m, d, ws, q_same);
    CHECK(ws.position_passes == 1);
    // a crba at another q in the same Data is seen (its base-coordinate fields changed): the pass runs again
    crba(m, d, q2);
    generalizedJacobians(m, d, ws, q, ReferenceFrame::WorldAligned);
    CHECK(ws.position_passes == 2);
    CHECK(rel(ws.J, jw.J) == 0.0);
    crba(m, d, q);  // at the same q it changes nothing
    schurComplement(m, d, ws, q);
    CHECK(ws.position_passes == 2);
    // another Data, another q
    disturbanceJacobian(m, d2, ws, q);
    CHECK(ws.position_passes == 3);
    disturbanceJacobian(m, d2, ws, q2);
    CHECK(ws.position_passes == 4);
    CHECK(rel(ws.JD, fresh([&](Data<S>& df, ReducedWorkspace<S>& wf) { disturbanceJacobian(m, df, wf, q2); }).JD) == 0.0);
  }
}

TEST_CASE("a stage read before it was computed, or at another q, is reported", "[reduced][stages]") {
  test::RandomTree<S> r(4200);
  const Model<S> m0 = r.tree(BaseMode::FreeFloating, 10, 2, true);
  const Model<S> mp = withPassiveDofs(m0, r, 0.25);
  const std::vector<std::pair<const Model<S>*, Partition<S>>> cases{{&m0, Partition<S>(m0)}, {&mp, Partition<S>(mp)}};
  using Catch::Contains;
  for (const auto& [mptr, P] : cases) {
    const Model<S>& m = *mptr;
    Data<S> d(m), other(m);
    ReducedWorkspace<S> ws(m, P);
    INFO("free base fast path: " << ws.free_base << ", np = " << P.np());
    const VectorX<S> q = r.config(m), q2 = r.config(m), v = r.velocity(m);
    const VectorX<S> ta = randomVector(r, P.na()), tp = randomVector(r, P.np()), h = randomVector(r, P.np());
    const VectorX<S> fe = randomVector(r, 6 * ws.m);
    MatrixX<S> Jf(6, P.na());
    const Index f = m.endEffectors().front();
    // nothing computed yet
    CHECK_THROWS_WITH(reducedForwardDynamics(ws, ta, tp),
                      Contains("reducedForwardDynamics") && Contains("M's factor") && Contains("reducedBias"));
    CHECK_THROWS_WITH(reducedInverseDynamics(ws, ta, tp), Contains("reducedInverseDynamics") && Contains("M (schurComplement"));
    CHECK_THROWS_WITH(reducedPassiveForces(ws, tp, ta, fe), Contains("Mp, Map and JD"));
    CHECK_THROWS_WITH(passiveVelocityFromMomentum(ws, ta, h), Contains("passiveVelocityFromMomentum"));
    CHECK_THROWS_WITH(frameTwistsFromMomentum(ws, ta, h), Contains("generalized Jacobians J"));
    CHECK_THROWS_WITH(generalizedJacobian(m, d, ws, f, ReferenceFrame::Local, Jf), Contains("generalizedJacobian"));
    CHECK_THROWS_WITH(factorReducedInertia(ws), Contains("M (schurComplement"));
    CHECK_THROWS_WITH(inverseReducedInertia(ws), Contains("M's factor"));
    CHECK_THROWS_WITH(inverseGeneralizedInertia(ws), Contains("M's factor"));
    CHECK_THROWS_WITH(operationalSpaceInverseInertia(ws), Contains("operationalSpaceInverseInertia"));
    CHECK_THROWS_WITH(reactionNullSpace(ws), Contains("reactionNullSpace"));
    CHECK_THROWS_WITH(reducedBias(m, d, ws, q, v), Contains("reducedBias") && Contains("Mp, Map and JD"));
    // the position stage alone: what reads it runs, the solves still need the velocity stage
    reducedInertia(m, d, ws, q);
    CHECK_NOTHROW(passiveVelocityFromMomentum(ws, ta, h));
    CHECK_NOTHROW(frameTwistsFromMomentum(ws, ta, h));
    CHECK_NOTHROW(inverseGeneralizedInertia(ws));
    CHECK_NOTHROW(operationalSpaceInverseInertia(ws));
    CHECK_NOTHROW(reactionNullSpace(ws));
    CHECK_THROWS_WITH(reducedForwardDynamics(ws, ta, tp, fe), Contains("C, Cp, Ca (reducedBias"));
    CHECK_THROWS_WITH(reducedInverseDynamics(ws, ta, tp, fe), Contains("C, Cp, Ca (reducedBias"));
    // the velocity stage at a stale q
    CHECK_THROWS_WITH(reducedBias(m, d, ws, q2, v), Contains("q is not the q of the position stage"));
    reducedBias(m, d, ws, q, v);
    CHECK_NOTHROW(reducedForwardDynamics(ws, ta, tp, fe));
    CHECK_NOTHROW(reducedInverseDynamics(ws, ta, tp, fe));
    CHECK_NOTHROW(reducedPassiveForces(ws, tp, ta, fe));
    // one frame's generalized Jacobian reads the Data of the position stage, world-aligned also its base placement
    forwardKinematics(m, d, q2);
    CHECK_NOTHROW(generalizedJacobian(m, d, ws, f, ReferenceFrame::Local, Jf));
    CHECK_THROWS_WITH(generalizedJacobian(m, d, ws, f, ReferenceFrame::WorldAligned, Jf), Contains("base placement"));
    CHECK_THROWS_WITH(generalizedJacobian(m, other, ws, f, ReferenceFrame::Local, Jf), Contains("not the Data"));
    // the position stage at a new q clears every later stage
    disturbanceJacobian(m, d, ws, q2);
    CHECK_THROWS_WITH(reducedForwardDynamics(ws, ta, tp), Contains("M's factor") && Contains("reducedBias"));
    CHECK_THROWS_WITH(reducedInverseDynamics(ws, ta, tp), Contains("M (schurComplement"));
    CHECK_THROWS_WITH(frameTwistsFromMomentum(ws, ta, h), Contains("generalized Jacobians J"));
    CHECK_THROWS_WITH(inverseReducedInertia(ws), Contains("M's factor"));
    CHECK_NOTHROW(generalizedJacobian(m, d, ws, f, ReferenceFrame::WorldAligned, Jf));
    // a free base's generalizedJacobians forms J alone: the solves with frame wrenches also need Jp
    schurComplement(m, d, ws, q2);
    factorReducedInertia(ws);
    generalizedJacobians(m, d, ws, q2);
    reducedBias(m, d, ws, q2, v);
    CHECK_NOTHROW(reducedForwardDynamics(ws, ta, tp));
    if (ws.free_base)
      CHECK_THROWS_WITH(reducedForwardDynamics(ws, ta, tp, fe), Contains("the frames' Jacobians J_full, Jp, Ja"));
    else
      CHECK_NOTHROW(reducedForwardDynamics(ws, ta, tp, fe));
  }
}
