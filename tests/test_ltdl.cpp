// The tree-sparse factor M = L^T D L (algorithm/ltdl.hpp) and the DoF parent array λ it walks: the factor against
// M, its structure against the tree, its solves against a dense Cholesky, forward dynamics through it against ABA,
// and its errors.
#include <catch2/catch.hpp>

#include <Eigen/Cholesky>
#include <limits>

#include "support/random_model.hpp"
#include "unidyn/models/space_robot.hpp"

using namespace unidyn;
using S = double;
using Catch::Matchers::Contains;
using models::SpaceRobotOptions;
using models::spaceRobot;
using models::spaceRobotName;

namespace {

// The test models: random trees in every base mode (every joint type, branches on links, multi-DoF joints at the
// base and inside), a long one with gravity, and the space robot family.
std::vector<std::pair<std::string, Model<S>>> testModels() {
  std::vector<std::pair<std::string, Model<S>>> out;
  for (BaseMode mode : test::kBaseModes) {
    test::RandomTree<S> r(1300 + static_cast<int>(mode));
    out.emplace_back(std::string("random 12 links, ") + toString(mode), r.tree(mode, 12, 2));
    out.emplace_back(std::string("random 30 links, 5 arms, ") + toString(mode), r.tree(mode, 30, 5, true));
  }
  for (int arms : {1, 2, 4, 8}) {
    SpaceRobotOptions o;
    o.arms = arms;
    out.emplace_back(spaceRobotName(arms), spaceRobot<S>(o));
  }
  SpaceRobotOptions mobile;
  mobile.arms = 3;
  mobile.base = BaseMode::Mobile;
  mobile.gravity = Vector3<double>(0, 0, -9.81);
  out.emplace_back("space robot, 3 arms, mobile base", spaceRobot<S>(mobile));
  return out;
}

// λ from its definition, by walking the bodies: the previous DoF of the same joint, else the last DoF of the nearest
// ancestor joint with DoFs
Index dofParentByDefinition(const Model<S>& m, Index k) {
  const Index i = m.jointOfDof(k);
  if (k > m.vIndex(i)) return k - 1;
  for (Index p = m.parent(i); p >= 0; p = m.parent(p))
    if (m.joint(p).nv > 0) return m.vIndex(p) + m.joint(p).nv - 1;
  return -1;
}

// on[k][j]: j is k itself or on k's λ-path
std::vector<std::vector<bool>> onPath(const Model<S>& m) {
  std::vector<std::vector<bool>> on(m.nv(), std::vector<bool>(m.nv(), false));
  for (Index k = 0; k < m.nv(); ++k)
    for (Index j = k; j >= 0; j = m.dofParent(j)) on[k][j] = true;
  return on;
}

double relErrM(const MatrixX<S>& a, const MatrixX<S>& b) { return test::relErr(a, b); }

}  // namespace

TEST_CASE("dofParent is λ: the previous DoF of the joint, else the last DoF of the nearest ancestor joint with DoFs",
          "[ltdl]") {
  for (const auto& [name, m] : testModels()) {
    INFO(name);
    for (Index k = 0; k < m.nv(); ++k) {
      CHECK(m.dofParent(k) == dofParentByDefinition(m, k));
      CHECK(m.dofParent(k) < k);
    }
  }
  // a fixed joint between two arms' links passes its parent's last DoF on; a fixed base gives the root DoFs none
  ModelBuilder<S> b;
  test::RandomTree<S> r(17);
  b.setBase("base", r.inertia(), BaseMode::Fixed);
  b.addBody("a", "base", "ja", Joint<S>::spherical(), r.transform(), r.inertia());
  b.addBody("w", "a", "jw", Joint<S>::fixed(), r.transform(), r.inertia());
  b.addBody("c", "w", "jc", Joint<S>::revolute(Vector3<S>::UnitZ()), r.transform(), r.inertia());
  b.addBody("d", "base", "jd", Joint<S>::prismatic(Vector3<S>::UnitX()), r.transform(), r.inertia());
  const Model<S> m = b.build();
  REQUIRE(m.nv() == 5);
  CHECK(m.dofParent(0) == -1);
  CHECK(m.dofParent(1) == 0);
  CHECK(m.dofParent(2) == 1);
  CHECK(m.dofParent(3) == 2);  // through the fixed joint jw
  CHECK(m.dofParent(4) == -1);
}

TEST_CASE("M's nonzeros lie on the λ-paths, and L^T D L rebuilds M, writing nothing off them", "[ltdl]") {
  const S nan = std::numeric_limits<S>::quiet_NaN();
  for (const auto& [name, m] : testModels()) {
    INFO(name);
    test::RandomTree<S> r(41);
    Data<S> d(m);
    const Index nv = m.nv();
    const auto on = onPath(m);
    for (int trial = 0; trial < 3; ++trial) {
      crba(m, d, r.config(m));
      for (Index k = 0; k < nv; ++k)
        for (Index j = 0; j < k; ++j)
          if (!on[k][j]) {
            CHECK(d.M(k, j) == 0.0);
            CHECK(d.M(j, k) == 0.0);
          }
      d.LD.setConstant(nan);  // sentinels: what the factor leaves alone stays NaN
      ltdlFactor(m, d);
      MatrixX<S> L = MatrixX<S>::Identity(nv, nv);
      VectorX<S> D(nv);
      bool off_path_untouched = true, on_path_finite = true;
      for (Index k = 0; k < nv; ++k) {
        D[k] = d.LD(k, k);
        for (Index j = 0; j < nv; ++j) {
          const bool written = j <= k && on[k][j];  // the diagonal and k's λ-path, below it
          if (written) on_path_finite = on_path_finite && std::isfinite(d.LD(k, j));
          else off_path_untouched = off_path_untouched && std::isnan(d.LD(k, j));
          if (written && j < k) L(k, j) = d.LD(k, j);
        }
      }
      CHECK(off_path_untouched);
      CHECK(on_path_finite);
      CHECK((D.array() > 0.0).all());
      const MatrixX<S> M_rebuilt = L.transpose() * D.asDiagonal() * L;
      CHECK(relErrM(M_rebuilt, d.M) < 1e-12);
    }
  }
}

TEST_CASE("ltdlSolveInPlace is M⁻¹: a vector, a block of columns, a strided expression", "[ltdl]") {
  for (const auto& [name, m] : testModels()) {
    INFO(name);
    test::RandomTree<S> r(43);
    Data<S> d(m);
    const Index nv = m.nv();
    crba(m, d, r.config(m));
    ltdlFactor(m, d);
    const Eigen::LLT<MatrixX<S>> llt(d.M);
    REQUIRE(llt.info() == Eigen::Success);

    VectorX<S> b(nv);
    for (Index k = 0; k < nv; ++k) b[k] = r.uniform(-10, 10);
    VectorX<S> x = b;
    ltdlSolveInPlace(m, d, x);
    const VectorX<S> x_llt = llt.solve(b);
    CHECK(test::relErr(x, x_llt) < 1e-10);
    CHECK(test::relErr(VectorX<S>(d.M * x), b) < 1e-10);

    MatrixX<S> B(nv, 4);
    for (Index c = 0; c < 4; ++c) B.col(c) = r.velocity(m) * S(c + 1);
    MatrixX<S> X = B;
    ltdlSolveInPlace(m, d, X);
    CHECK(relErrM(X, llt.solve(B)) < 1e-10);

    // M⁻¹ itself, into rows of a row-major matrix's transpose (a strided column per solve), and into a block
    Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Y = MatrixX<S>::Identity(nv, nv);
    ltdlSolveInPlace(m, d, Y.transpose());  // M symmetric: (M⁻¹)^T = M⁻¹
    CHECK(relErrM(MatrixX<S>(Y), llt.solve(MatrixX<S>::Identity(nv, nv))) < 1e-10);
    MatrixX<S> Z = MatrixX<S>::Zero(nv + 3, 5);
    Z.block(2, 1, nv, 2) = B.leftCols(2);
    ltdlSolveInPlace(m, d, Z.block(2, 1, nv, 2));
    CHECK(relErrM(MatrixX<S>(Z.block(2, 1, nv, 2)), llt.solve(B.leftCols(2))) < 1e-10);
    CHECK(Z.row(0).isZero(0.0));
    CHECK(Z.col(0).isZero(0.0));
  }
}

TEST_CASE("forwardDynamicsCrba agrees with aba in every base mode, with gravity and external wrenches", "[ltdl]") {
  for (const auto& [name, m] : testModels()) {
    INFO(name);
    test::RandomTree<S> r(47);
    Data<S> d(m), d_aba(m);
    for (int trial = 0; trial < 3; ++trial) {
      const VectorX<S> q = r.config(m), v = r.velocity(m), tau = r.velocity(m) * S(20);
      std::vector<Force<S>> fext(m.bodies());
      for (auto& f : fext) f = r.force();
      const VectorX<S> qdd = forwardDynamicsCrba(m, d, q, v, tau);
      CHECK(&forwardDynamicsCrba(m, d, q, v, tau) == &d.qdd_crba);
      CHECK(test::relErr(qdd, aba(m, d_aba, q, v, tau)) < 1e-9);
      const VectorX<S> qdd_f = forwardDynamicsCrba(m, d, q, v, tau, &fext);
      CHECK(test::relErr(qdd_f, aba(m, d_aba, q, v, tau, &fext)) < 1e-9);
      CHECK(test::relErr(qdd_f, qdd) > 1e-6);  // the wrenches count
      // the force laws' part, as forwardDynamics hands it to aba
      passiveForces(m, d_aba, q, v, VectorX<S>::Zero(m.nv()));  // prescribed forces are τ's already
      const VectorX<S> tau_total = tau + d_aba.tau_passive;
      CHECK(test::relErr(forwardDynamicsCrba(m, d, q, v, tau_total), forwardDynamics(m, d_aba, q, v, tau)) < 1e-9);
    }
  }
}

TEST_CASE("ltdlFactor: a generalized inertia that is not positive definite throws, naming the DoF and its joint",
          "[ltdl]") {
  // a massless leaf on a revolute joint moves no inertia: its pivot is exactly zero
  test::RandomTree<S> r(53);
  ModelBuilder<S> b;
  b.allowDegenerateInertias().checkJointInertia(false);
  b.setBase("base", r.inertia(S(10), S(20)), BaseMode::FreeFloating);
  b.addBody("l1", "base", "j1", Joint<S>::spherical(), r.transform(), r.inertia());
  b.addBody("l2", "l1", "j2", Joint<S>::revolute(Vector3<S>::UnitZ()), r.transform(), RigidInertia<S>());
  b.addBody("l3", "base", "j3", Joint<S>::prismatic(Vector3<S>::UnitY()), r.transform(), r.inertia());
  const Model<S> m = b.build();
  REQUIRE(m.nv() == 11);
  Data<S> d(m);
  const VectorX<S> q = r.config(m), v = r.velocity(m), tau = r.velocity(m);
  crba(m, d, q);
  REQUIRE(d.M(9, 9) == 0.0);
  CHECK_THROWS_AS(ltdlFactor(m, d), ModelError);
  CHECK_THROWS_WITH(ltdlFactor(m, d), Contains("not positive definite") && Contains("DoF 9") && Contains("'j2'"));
  CHECK_THROWS_WITH(forwardDynamicsCrba(m, d, q, v, tau), Contains("DoF 9") && Contains("'j2'"));

  // an indefinite M: a negative pivot inside a multi-DoF joint (DoF 1 of the spherical j1, DoF 7 overall)
  d.M = MatrixX<S>::Identity(m.nv(), m.nv());
  d.M(7, 7) = -1.0;
  CHECK_THROWS_WITH(ltdlFactor(m, d), Contains("DoF 7") && Contains("DoF 1 of joint 'j1'"));
  // NaN is no pivot either
  d.M(7, 7) = std::numeric_limits<S>::quiet_NaN();
  CHECK_THROWS_WITH(ltdlFactor(m, d), Contains("DoF 7"));
  // and a positive definite M with the same pattern factors
  d.M(7, 7) = 2.0;
  CHECK_NOTHROW(ltdlFactor(m, d));
}

TEST_CASE("ltdl: sizes that do not fit the model throw ModelError", "[ltdl]") {
  test::RandomTree<S> r(61);
  const Model<S> a = r.tree(BaseMode::FreeFloating, 6, 2), b = r.tree(BaseMode::Fixed, 5, 1);
  REQUIRE(a.nv() != b.nv());
  Data<S> da(a), db(b);
  const VectorX<S> q = r.config(a), v = r.velocity(a), tau = r.velocity(a);
  crba(a, da, q);
  CHECK_THROWS_WITH(ltdlFactor(b, da), Contains("ltdlFactor") && Contains("another model"));
  CHECK_THROWS_AS(ltdlFactor(a, db), ModelError);
  ltdlFactor(a, da);
  VectorX<S> x = VectorX<S>::Ones(a.nv() + 1);
  CHECK_THROWS_WITH(ltdlSolveInPlace(a, da, x), Contains("ltdlSolveInPlace") && Contains("rows"));
  MatrixX<S> X = MatrixX<S>::Ones(a.nv() - 1, 3);
  CHECK_THROWS_AS(ltdlSolveInPlace(a, da, X), ModelError);
  CHECK_THROWS_AS(ltdlSolveInPlace(b, da, VectorX<S>::Ones(b.nv()).eval()), ModelError);
  CHECK_THROWS_WITH(forwardDynamicsCrba(a, da, q, v, VectorX<S>(tau.head(a.nv() - 1))),
                    Contains("forwardDynamicsCrba") && Contains("nv"));
  CHECK_THROWS_AS(forwardDynamicsCrba(a, da, VectorX<S>(q.head(a.nq() - 1)), v, tau), ModelError);
  const std::vector<Force<S>> few(a.bodies() - 1, Force<S>::Zero());
  CHECK_THROWS_WITH(forwardDynamicsCrba(a, da, q, v, tau, &few), Contains("external wrenches"));
  CHECK_THROWS_AS(forwardDynamicsCrba(b, da, VectorX<S>::Zero(b.nq()), VectorX<S>::Zero(b.nv()),
                                      VectorX<S>::Zero(b.nv())),
                  ModelError);
}
