// The fast kinematics against the paper's dense operators (Eqs. 9–14): V = Xb Vb + X Φ q̇, Jb = B Xb, Jq = B X Φ.
#include <catch2/catch.hpp>

#include "support/random_model.hpp"
#include "unidyn/reference/operators.hpp"

using namespace unidyn;
using S = double;
using test::relErr;

TEST_CASE("dense operators reproduce the recursive kinematics", "[reference]") {
  for (BaseMode mode : {BaseMode::Fixed, BaseMode::Mobile, BaseMode::FreeFloating}) {
    test::RandomTree<S> r(600 + static_cast<int>(mode));
    const Model<S> m = r.tree(mode, 17, 3);
    Data<S> d(m);
    INFO("base mode " << toString(mode));
    for (int n = 0; n < 20; ++n) {
      const VectorX<S> q = r.config(m), v = r.velocity(m);
      forwardKinematics(m, d, q, v);
      endEffectorJacobians(m, d, ReferenceFrame::Local);
      const reference::DenseOperators<S> op = reference::denseOperators(m, q);
      const Index db = op.db;
      REQUIRE(op.N == m.bodies() - 1);
      REQUIRE(op.m == static_cast<Index>(m.endEffectors().size()));

      // Eq. 11: stacked link twists
      const VectorX<S> Vb = op.Phib * v.head(db);
      const VectorX<S> V = op.Xb * Vb + op.X * op.Phi * v.tail(op.dm);
      for (Index i = 1; i < m.bodies(); ++i) CHECK(relErr(V.segment<6>(6 * (i - 1)), d.V[i].data) < 1e-12);
      CHECK(relErr(Vb, d.V[0].data) < 1e-15);

      // Xb blocks are the base → link transforms
      for (Index i = 1; i < m.bodies(); ++i)
        CHECK(relErr(op.Xb.block<6, 6>(6 * (i - 1), 0), (d.X_world[i] * d.X_world[0].inverse()).toMatrix()) < 1e-12);

      // Eq. 14: Jb = B Xb, Jq = B X Φ against the recursive end-effector Jacobians
      CHECK(relErr(op.jacobian(), d.J_ee) < 1e-12);
      CHECK(relErr(op.Jb * Vb + op.Jq * v.tail(op.dm), d.V_ee) < 1e-12);
      CHECK(relErr(op.Jq, MatrixX<S>(linkJacobian(d.J_ee, db))) < 1e-12);
      CHECK(op.D == op.B.transpose());

      // X is causal (block lower triangular) with identity diagonal blocks
      for (Index i = 0; i < op.N; ++i) {
        CHECK(op.X.block<6, 6>(6 * i, 6 * i) == Matrix6<S>::Identity());
        CHECK(op.X.block(6 * i, 6 * (i + 1), 6, 6 * (op.N - i - 1)).isZero(0.0));
      }
      // Mq block-diagonal with the link inertias; Mb the base's
      CHECK(op.Mq.block<6, 6>(0, 0) == m.inertia(1).toMatrix());
      CHECK(op.Mb == m.inertia(0).toMatrix());
    }
  }
}

TEST_CASE("dense operators for chosen frames, including one on the base", "[reference]") {
  test::RandomTree<S> r(700);
  ModelBuilder<S> b;
  b.setBase("base", r.inertia(), BaseMode::FreeFloating);
  b.addBody("l1", "base", "j1", Joint<S>::revolute(r.unit()), r.transform(), r.inertia());
  b.addBody("l2", "l1", "j2", Joint<S>::spherical(), r.transform(), r.inertia());
  b.addFrame("camera", "base", r.transform());
  const Model<S> m = b.build();
  Data<S> d(m);
  const VectorX<S> q = r.config(m);
  forwardKinematics(m, d, q);
  const std::vector<Index> frames{m.frameId("camera"), m.frameId("l2")};
  const reference::DenseOperators<S> op = reference::denseOperators(m, q, frames);
  Matrix6X<S> J(6, m.nv());
  const MatrixX<S> Jd = op.jacobian();
  for (size_t e = 0; e < frames.size(); ++e) {
    frameJacobian(m, d, frames[e], ReferenceFrame::Local, J);
    CHECK(relErr(Jd.middleRows(6 * static_cast<Index>(e), 6), J) < 1e-12);
  }
}
