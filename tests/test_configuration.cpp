// Configuration arithmetic: integrate / difference round trips, the joints' free modes against the derivative
// of their transforms, random and neutral configurations, normalisation.
#include <catch2/catch.hpp>

#include "support/random_model.hpp"

using namespace unidyn;
using S = double;
using test::relErr;

namespace {
// Placement of every body, to compare configurations up to quaternion sign.
std::vector<Transform<S>> placements(const Model<S>& m, const VectorX<S>& q) {
  Data<S> d(m);
  forwardKinematics(m, d, q);
  return d.X_world;
}
double placementError(const Model<S>& m, const VectorX<S>& q0, const VectorX<S>& q1) {
  const auto a = placements(m, q0), b = placements(m, q1);
  double e = 0;
  for (size_t i = 0; i < a.size(); ++i)
    e = std::max({e, relErr(a[i].E, b[i].E), relErr(a[i].r, b[i].r)});
  return e;
}
}  // namespace

TEST_CASE("every joint's free modes are the derivative of its transform", "[configuration]") {
  test::RandomTree<S> r(11);
  for (int type = 0; type <= 8; ++type) {
    ModelBuilder<S> b;
    b.setBase("base", r.inertia(), BaseMode::Fixed);
    b.addBody("body", "base", "joint", r.joint(type), r.transform(), r.inertia());
    const Model<S> m = b.build();
    const Joint<S>& j = m.joint(1);
    INFO("joint type " << toString(j.type));
    for (int n = 0; n < 20; ++n) {
      const VectorX<S> q = r.config(m), v = r.velocity(m);
      const double eps = 1e-6;
      const Transform<S> X0 = jointTransform(j, q);
      const Transform<S> Xp = jointTransform(j, integrate(m, q, VectorX<S>(eps * v)));
      const Transform<S> Xm = jointTransform(j, integrate(m, q, VectorX<S>(-eps * v)));
      // relative twist of the child in child coordinates: log(X(±ε) X(0)^{-1}) / ε
      const Vector6<S> fd = (logSE3<S>(Xp * X0.inverse()) - logSE3<S>(Xm * X0.inverse())) / (2 * eps);
      CHECK(relErr(fd, Vector6<S>(j.Phi.leftCols(j.nv) * v)) < 1e-8);
    }
  }
}

TEST_CASE("integrate and difference are inverse to each other", "[configuration]") {
  for (BaseMode mode : {BaseMode::Fixed, BaseMode::Mobile, BaseMode::FreeFloating}) {
    test::RandomTree<S> r(12 + static_cast<int>(mode));
    const Model<S> m = r.tree(mode, 14, 3);
    for (int n = 0; n < 50; ++n) {
      const VectorX<S> q0 = r.config(m), q1 = r.config(m);
      // q0 ⊕ (q1 ⊖ q0) = q1
      const VectorX<S> d = difference(m, q0, q1);
      CHECK(placementError(m, integrate(m, q0, d), q1) < 1e-12);
      // (q0 ⊕ v) ⊖ q0 = v for rotations below π
      const VectorX<S> v = r.velocity(m) * 0.5;
      CHECK(relErr(difference(m, q0, integrate(m, q0, v)), v) < 1e-12);
      // zero steps and self-differences
      CHECK(relErr(integrate(m, q0, VectorX<S>(VectorX<S>::Zero(m.nv()))), q0) < 1e-15);
      CHECK(difference(m, q0, q0).norm() < 1e-15);
      // integrate keeps quaternions unit; out may alias q
      VectorX<S> q = q0;
      for (int k = 0; k < 100; ++k) integrate(m, q, v, q);
      CHECK(isNormalized(m, q, 1e-12));
      // 100 steps of v equal one step of 100 v for each single joint (one-parameter subgroups)
      CHECK(placementError(m, q, integrate(m, q0, VectorX<S>(100 * v))) < 1e-9);
    }
  }
}

TEST_CASE("neutral, random and normalised configurations", "[configuration]") {
  test::RandomTree<S> r(13);
  ModelBuilder<S> b;
  b.setBase("base", r.inertia(), BaseMode::FreeFloating);
  b.addBody("l1", "base", "j1", Joint<S>::revolute(Vector3<S>::UnitZ()), Transform<S>(), r.inertia());
  b.addBody("l2", "l1", "j2", Joint<S>::prismatic(Vector3<S>::UnitX()), Transform<S>(), r.inertia());
  b.addBody("l3", "l2", "j3", Joint<S>::spherical(), Transform<S>(), r.inertia());
  b.setLimits("j1", VectorX<S>::Constant(1, -0.5), VectorX<S>::Constant(1, 0.25), VectorX<S>::Ones(1), VectorX<S>::Ones(1));
  b.setLimits("j2", VectorX<S>::Constant(1, 2.0), VectorX<S>::Constant(1, 3.0), VectorX<S>::Ones(1), VectorX<S>::Ones(1));
  const Model<S> m = b.build();
  const VectorX<S> q0 = neutral(m);
  CHECK(q0.size() == 7 + 1 + 1 + 4);
  CHECK(q0[6] == 1.0);   // base quaternion w
  CHECK(q0[12] == 1.0);  // spherical quaternion w
  CHECK(placementError(m, q0, m.restConfiguration()) == 0.0);
  for (int n = 0; n < 200; ++n) {
    const VectorX<S> q = r.config(m);
    CHECK(isNormalized(m, q));
    CHECK(q[7] >= -0.5);
    CHECK(q[7] <= 0.25);
    CHECK(q[8] >= 2.0);
    CHECK(q[8] <= 3.0);
  }
  VectorX<S> q = r.config(m);
  q.segment<4>(3) *= 3.0;
  q.segment<4>(9) *= 0.1;
  CHECK_FALSE(isNormalized(m, q));
  const VectorX<S> before = q;
  normalize(m, q);
  CHECK(isNormalized(m, q, 1e-15));
  CHECK(placementError(m, q, before) > 0.0);
  q.segment<4>(9).setZero();
  CHECK_THROWS_WITH(normalize(m, q), Catch::Matchers::Contains("joint 'j3'") && Catch::Matchers::Contains("q[9]"));
}

TEST_CASE("each joint rule's fast path agrees with its general form", "[configuration][joint]") {
  test::RandomTree<S> r(12);
  std::vector<Joint<S>> joints;
  for (int type = 0; type <= 8; ++type) joints.push_back(r.joint(type));
  // the axis-aligned joints that take linkTransformInto's and jointFreeModesIn's short paths
  for (const Vector3<S>& a : {Vector3<S>(Vector3<S>::UnitX()), Vector3<S>(-Vector3<S>::UnitY()),
                              Vector3<S>(Vector3<S>::UnitZ())}) {
    joints.push_back(Joint<S>::revolute(a));
    joints.push_back(Joint<S>::prismatic(a));
  }
  for (const Joint<S>& j : joints) {
    ModelBuilder<S> b;
    b.setBase("base", r.inertia(), BaseMode::Fixed);
    b.addBody("body", "base", "joint", j, r.transform(), r.inertia());
    const Model<S> m = b.build();
    const Joint<S>& jm = m.joint(1);
    INFO("joint type " << toString(jm.type) << ", axis index " << jm.axis_index);
    // the quaternion's place in q: a unit quaternion of the neutral configuration, nowhere else
    const VectorX<S> q0 = neutral(m);
    const int at = jm.quaternionOffset();
    CHECK(at == (jm.type == JointType::Spherical ? 0 : jm.type == JointType::Free ? 3 : -1));
    if (at >= 0) CHECK(q0.segment<4>(at) == Eigen::Vector4d(0, 0, 0, 1));
    else CHECK(q0.norm() == 0.0);
    for (int n = 0; n < 10; ++n) {
      const VectorX<S> q = r.config(m);
      const Transform<S> X_T = r.transform(), X = r.transform();
      const Transform<S> slow = jointTransform(jm, q) * X_T;
      const Transform<S> fast = linkTransform(jm, q, X_T);
      CHECK(relErr(fast.E, slow.E) < 1e-14);
      CHECK(relErr(fast.r, slow.r) < 1e-14);
      Matrix6X<S> modes = Matrix6X<S>::Zero(6, jm.nv);
      jointFreeModesIn(jm, X, modes);
      for (int k = 0; k < jm.nv; ++k)
        CHECK(relErr(Vector6<S>(modes.col(k)), X.applyInverse(Motion<S>(Vector6<S>(jm.Phi.col(k)))).data) < 1e-14);
    }
  }
}
