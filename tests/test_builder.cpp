// Builder validation: every bad input is rejected with a message naming the culprit, and a rejected call
// leaves the builder as it was (so no half-built model can come out of it).
#include <catch2/catch.hpp>
#include <limits>

#include "support/random_model.hpp"

using namespace unidyn;
using S = double;
using Catch::Matchers::Contains;

namespace {
RigidInertia<S> goodInertia() {
  return RigidInertia<S>::fromMassComInertia(2.0, Vector3<S>(0.1, 0, 0), Vector3<S>(0.02, 0.03, 0.04).asDiagonal());
}
ModelBuilder<S> twoLinks() {
  ModelBuilder<S> b;
  b.setBase("base", goodInertia(), BaseMode::FreeFloating);
  b.addBody("link1", "base", "j1", Joint<S>::revolute(Vector3<S>::UnitZ()), Transform<S>(), goodInertia());
  b.addBody("link2", "link1", "j2", Joint<S>::revolute(Vector3<S>::UnitY()), Transform<S>(), goodInertia());
  return b;
}
const S kNaN = std::numeric_limits<S>::quiet_NaN();
const S kInf = std::numeric_limits<S>::infinity();
}  // namespace

TEST_CASE("a valid description builds the expected tree", "[builder]") {
  ModelBuilder<S> b = twoLinks();
  b.addBody("link3", "base", "j3", Joint<S>::spherical(), Transform<S>::translation(Vector3<S>(0, 1, 0)), goodInertia());
  b.addFrame("tool", "link2", Transform<S>::translation(Vector3<S>(0, 0, 0.1)), true);
  const Model<S> m = b.build();
  CHECK(m.bodies() == 4);
  CHECK(m.nq() == 7 + 1 + 1 + 4);
  CHECK(m.nv() == 6 + 1 + 1 + 3);
  CHECK(m.bodyName(1) == "link1");
  CHECK(m.bodyName(2) == "link2");  // depth first: link2 follows link1
  CHECK(m.bodyName(3) == "link3");
  CHECK(m.parent(2) == 1);
  CHECK(m.subtreeEnd(1) == 3);
  CHECK(m.isAncestor(1, 2));
  CHECK_FALSE(m.isAncestor(2, 3));
  CHECK(m.endEffectors().size() == 1);
  CHECK(m.frame(m.endEffectors()[0]).name == "tool");
  CHECK(m.frame(m.frameId("link2")).body == 2);  // every body has a frame of its name
  CHECK(m.totalMass() == Approx(8.0));
  CHECK(m.forceLaw(0) == ForceLaw::Free);  // free-floating base DoFs
  CHECK(m.isActive(6));
  CHECK(m.jointOfDof(8) == 3);
  for (Index i = 0; i < m.bodies(); ++i) {
    // Φᶜ is an orthonormal complement of Φ: Φᶜ^T Φ = 0, [Φ Φᶜ] of rank 6
    const Joint<S>& j = m.joint(i);
    Matrix6<S> full;
    full << j.Phi.leftCols(j.nv), j.PhiC.leftCols(6 - j.nv);
    CHECK((j.PhiC.leftCols(6 - j.nv).transpose() * j.Phi.leftCols(j.nv)).norm() < 1e-14);
    CHECK(std::abs(full.determinant()) > 1e-12);
  }
}

TEST_CASE("parents: unknown names and cycles", "[builder]") {
  ModelBuilder<S> b = twoLinks();
  b.addBody("link9", "nowhere", "j9", Joint<S>::revolute(Vector3<S>::UnitZ()), Transform<S>(), goodInertia());
  CHECK_THROWS_WITH(b.build(), Contains("body 'link9': unknown parent 'nowhere'"));

  ModelBuilder<S> c = twoLinks();
  c.addBody("a", "b", "ja", Joint<S>::revolute(Vector3<S>::UnitZ()), Transform<S>(), goodInertia());
  c.addBody("b", "a", "jb", Joint<S>::revolute(Vector3<S>::UnitZ()), Transform<S>(), goodInertia());
  CHECK_THROWS_WITH(c.build(), Contains("cycle") && Contains("'a'") && Contains("'b'"));

  ModelBuilder<S> d = twoLinks();
  d.addBody("self", "self", "js", Joint<S>::revolute(Vector3<S>::UnitZ()), Transform<S>(), goodInertia());
  CHECK_THROWS_WITH(d.build(), Contains("cycle") && Contains("'self'"));

  ModelBuilder<S> e;
  CHECK_THROWS_WITH(e.build(), Contains("no base"));
}

TEST_CASE("duplicate names", "[builder]") {
  ModelBuilder<S> b = twoLinks();
  b.addBody("link1", "base", "j3", Joint<S>::revolute(Vector3<S>::UnitZ()), Transform<S>(), goodInertia());
  CHECK_THROWS_WITH(b.build(), Contains("duplicate body name 'link1'"));

  ModelBuilder<S> c = twoLinks();
  c.addBody("link3", "base", "j1", Joint<S>::revolute(Vector3<S>::UnitZ()), Transform<S>(), goodInertia());
  CHECK_THROWS_WITH(c.build(), Contains("duplicate joint name 'j1'"));

  ModelBuilder<S> d = twoLinks();
  d.addFrame("tool", "link2", Transform<S>());
  d.addFrame("tool", "link1", Transform<S>());
  CHECK_THROWS_WITH(d.build(), Contains("duplicate frame name 'tool'"));

  ModelBuilder<S> e = twoLinks();
  e.addFrame("link1", "link2", Transform<S>());
  CHECK_THROWS_WITH(e.build(), Contains("frame 'link1'") && Contains("used by a body"));

  ModelBuilder<S> f = twoLinks();
  f.addFrame("tool", "nobody", Transform<S>());
  CHECK_THROWS_WITH(f.build(), Contains("frame 'tool': unknown body 'nobody'"));
}

TEST_CASE("mass and inertia", "[builder]") {
  ModelBuilder<S> b = twoLinks();
  const auto add = [&](const RigidInertia<S>& I) {
    b.addBody("bad", "link2", "jbad", Joint<S>::revolute(Vector3<S>::UnitZ()), Transform<S>(), I);
  };
  const Matrix3<S> diag = Vector3<S>(0.02, 0.03, 0.04).asDiagonal();
  CHECK_THROWS_WITH(add(RigidInertia<S>::fromMassComInertia(0.0, Vector3<S>::Zero(), diag)),
                    Contains("body 'bad'") && Contains("mass must be positive"));
  CHECK_THROWS_WITH(add(RigidInertia<S>::fromMassComInertia(-1.0, Vector3<S>::Zero(), diag)),
                    Contains("body 'bad'") && Contains("mass must be positive, got -1"));
  CHECK_THROWS_WITH(add(RigidInertia<S>(kNaN, Vector3<S>::Zero(), diag)), Contains("body 'bad'") && Contains("mass is not finite"));
  CHECK_THROWS_WITH(add(RigidInertia<S>(1.0, Vector3<S>(0, kInf, 0), diag)),
                    Contains("body 'bad'") && Contains("first moment") && Contains("not finite"));
  Matrix3<S> asym = diag;
  asym(0, 1) = 0.01;
  CHECK_THROWS_WITH(add(RigidInertia<S>(1.0, Vector3<S>::Zero(), asym)), Contains("body 'bad'") && Contains("not symmetric"));
  CHECK_THROWS_WITH(add(RigidInertia<S>::fromMassComInertia(1.0, Vector3<S>::Zero(), Vector3<S>(0.02, -0.03, 0.04).asDiagonal())),
                    Contains("body 'bad'") && Contains("not positive definite"));
  CHECK_THROWS_WITH(add(RigidInertia<S>::fromMassComInertia(1.0, Vector3<S>::Zero(), Vector3<S>(0.01, 0.01, 0.05).asDiagonal())),
                    Contains("body 'bad'") && Contains("triangle inequality"));
  Matrix3<S> nanI = diag;
  nanI(2, 2) = kNaN;
  CHECK_THROWS_WITH(add(RigidInertia<S>(1.0, Vector3<S>::Zero(), nanI)), Contains("body 'bad'") && Contains("(2, 2) is not finite"));
  CHECK_THROWS_WITH(ModelBuilder<S>().setBase("hub", RigidInertia<S>(), BaseMode::Fixed),
                    Contains("base 'hub'") && Contains("mass must be positive"));
  // a thin rod (triangle inequality with equality) is still a valid body
  CHECK_NOTHROW(add(RigidInertia<S>::fromMassComInertia(1.0, Vector3<S>::Zero(), Vector3<S>(1e-6, 0.5, 0.5).asDiagonal())));
  CHECK_NOTHROW(b.build());
}

TEST_CASE("joints: axes, free-mode matrices, placements", "[builder]") {
  ModelBuilder<S> b = twoLinks();
  const auto add = [&](const Joint<S>& j, const Transform<S>& X = Transform<S>()) {
    b.addBody("bad", "link2", "jbad", j, X, goodInertia());
  };
  CHECK_THROWS_WITH(add(Joint<S>::revolute(Vector3<S>(0, 0, 2))),
                    Contains("joint 'jbad'") && Contains("body 'bad'") && Contains("not a unit vector (norm 2)"));
  CHECK_THROWS_WITH(add(Joint<S>::prismatic(Vector3<S>::Zero())), Contains("joint 'jbad'") && Contains("not a unit vector"));
  CHECK_THROWS_WITH(add(Joint<S>::helical(Vector3<S>(kNaN, 0, 1), 0.1)), Contains("joint 'jbad'") && Contains("axis"));
  CHECK_THROWS_WITH(add(Joint<S>::helical(Vector3<S>::UnitZ(), kInf)), Contains("joint 'jbad'") && Contains("pitch"));
  Matrix6X<S> rank_deficient = Matrix6X<S>::Zero(6, 2);
  rank_deficient(3, 0) = 1;
  rank_deficient(3, 1) = 2;
  CHECK_THROWS_WITH(add(Joint<S>::general(rank_deficient)), Contains("joint 'jbad'") && Contains("full column rank"));
  Matrix6X<S> two_rotations = Matrix6X<S>::Zero(6, 2);
  two_rotations(0, 0) = 1;
  two_rotations(1, 1) = 1;
  CHECK_THROWS_WITH(add(Joint<S>::general(two_rotations)), Contains("joint 'jbad'") && Contains("do not commute"));
  CHECK_THROWS_WITH(add(Joint<S>::general(Matrix6X<S>::Identity(6, 7))), Contains("joint 'jbad'") && Contains("6 × d"));
  Matrix3<S> skewed = Matrix3<S>::Identity();
  skewed(0, 1) = 0.1;
  CHECK_THROWS_WITH(add(Joint<S>::fixed(), Transform<S>(skewed, Vector3<S>::Zero())),
                    Contains("joint 'jbad' placement") && Contains("not orthonormal"));
  CHECK_THROWS_WITH(add(Joint<S>::fixed(), Transform<S>(Matrix3<S>(-Matrix3<S>::Identity()), Vector3<S>::Zero())),
                    Contains("placement") && Contains("det = -1"));
  CHECK_THROWS_WITH(add(Joint<S>::fixed(), Transform<S>::translation(Vector3<S>(0, kNaN, 0))),
                    Contains("placement translation") && Contains("(1, 0) is not finite"));
  CHECK_THROWS_WITH(ModelBuilder<S>().setBase("base", goodInertia(), BaseMode::Mobile, Joint<S>::free()),
                    Contains("base 'base'") && Contains("1 to 5 DoF"));
  CHECK_THROWS_WITH(b.addFrame("f", "link1", Transform<S>(Matrix3<S>::Zero(), Vector3<S>::Zero())),
                    Contains("frame 'f' placement") && Contains("not orthonormal"));
  CHECK_THROWS_WITH(b.addBody("", "link2", "j", Joint<S>::fixed(), Transform<S>(), goodInertia()), Contains("empty name"));
}

TEST_CASE("force laws, rest configurations, limits, base spring, gravity", "[builder]") {
  {
    ModelBuilder<S> b = twoLinks();
    b.setForceLaw("j9", ForceLaw::Free);
    CHECK_THROWS_WITH(b.build(), Contains("unknown joint 'j9'"));
  }
  {
    ModelBuilder<S> b = twoLinks();
    b.setForceLaw("j1", ForceLaw::SpringDamper, 1.0, 0.1, 3);
    CHECK_THROWS_WITH(b.build(), Contains("joint 'j1'") && Contains("DoF 3 out of range"));
  }
  {
    ModelBuilder<S> b = twoLinks();
    b.setForceLaw("base_joint", ForceLaw::Active);
    CHECK_THROWS_WITH(b.build(), Contains("free-floating base"));
  }
  CHECK_THROWS_WITH(twoLinks().setForceLaw("j1", ForceLaw::SpringDamper, -1.0, 0.0), Contains("joint 'j1'") && Contains("non-negative"));
  CHECK_THROWS_WITH(twoLinks().setForceLaw("j1", ForceLaw::SpringDamper, 1.0, kNaN), Contains("joint 'j1'"));
  {
    ModelBuilder<S> b = twoLinks();
    b.setRestConfiguration("j2", VectorX<S>::Zero(2));
    CHECK_THROWS_WITH(b.build(), Contains("rest configuration of joint 'j2': expected 1 values, got 2"));
  }
  {
    ModelBuilder<S> b = twoLinks();
    b.setLimits("j1", VectorX<S>::Constant(1, -1), VectorX<S>::Constant(1, 1), VectorX<S>::Constant(2, 1), VectorX<S>::Constant(1, 1));
    CHECK_THROWS_WITH(b.build(), Contains("limits of joint 'j1': velocity needs 1 values, got 2"));
  }
  CHECK_THROWS_WITH(twoLinks().setLimits("j1", VectorX<S>::Constant(1, 1), VectorX<S>::Constant(1, -1),
                                         VectorX<S>::Constant(1, 1), VectorX<S>::Constant(1, 1)),
                    Contains("limits of joint 'j1'") && Contains("not ≤ upper"));
  Matrix6<S> K = Matrix6<S>::Identity();
  K(0, 1) = 0.5;
  CHECK_THROWS_WITH(twoLinks().setBaseSpring(K, Matrix6<S>::Identity()), Contains("Kb is not symmetric"));
  CHECK_THROWS_WITH(twoLinks().setBaseSpring(Matrix6<S>(-Matrix6<S>::Identity()), Matrix6<S>::Identity()),
                    Contains("Kb is not positive semi-definite"));
  CHECK_THROWS_WITH(twoLinks().setGravity(Vector3<S>(0, 0, kInf)), Contains("gravity[2]"));

  // valid settings land where they should
  ModelBuilder<S> b;
  b.setBase("base", goodInertia(), BaseMode::Flexible);
  b.addBody("link1", "base", "j1", Joint<S>::revolute(Vector3<S>::UnitZ()), Transform<S>(), goodInertia());
  b.addBody("link2", "link1", "j2", Joint<S>::spherical(), Transform<S>(), goodInertia());
  b.setBaseSpring(Matrix6<S>::Identity() * 100, Matrix6<S>::Identity() * 2, Transform<S>::translation(Vector3<S>(1, 2, 3)));
  b.setForceLaw("j1", ForceLaw::SpringDamper, 5.0, 0.5);
  b.setForceLaw("j2", ForceLaw::Prescribed, 0, 0, 1);
  b.setRestConfiguration("j1", VectorX<S>::Constant(1, 0.3));
  b.setLimits("j1", VectorX<S>::Constant(1, -2), VectorX<S>::Constant(1, 2), VectorX<S>::Constant(1, 3), VectorX<S>::Constant(1, 40));
  b.setGravity(Vector3<S>(0, 0, -9.81));
  const Model<S> m = b.build();
  CHECK(m.baseMode() == BaseMode::Flexible);
  CHECK(m.forceLaw(0) == ForceLaw::SpringDamper);
  CHECK(m.baseStiffness()(3, 3) == 100);
  CHECK(m.restConfiguration().head<3>() == Vector3<S>(1, 2, 3));
  CHECK(m.forceLaw(6) == ForceLaw::SpringDamper);
  CHECK(m.stiffness()[6] == 5.0);
  CHECK(m.damping()[6] == 0.5);
  CHECK(m.restConfiguration()[7] == 0.3);
  CHECK(m.forceLaw(7) == ForceLaw::Active);
  CHECK(m.forceLaw(8) == ForceLaw::Prescribed);
  CHECK(m.lowerLimits()[7] == -2);
  CHECK(m.effortLimits()[6] == 40);
  CHECK(std::isinf(m.upperLimits()[8]));
  CHECK(m.gravity().z() == -9.81);
}

TEST_CASE("a rejected call leaves the builder unchanged", "[builder]") {
  ModelBuilder<S> b = twoLinks();
  const Model<S> before = b.build();
  CHECK_THROWS_AS(b.addBody("bad", "link2", "jbad", Joint<S>::revolute(Vector3<S>(1, 1, 0)), Transform<S>(), goodInertia()),
                  ModelError);
  CHECK_THROWS_AS(b.addFrame("f", "link1", Transform<S>(Matrix3<S>::Zero(), Vector3<S>::Zero())), ModelError);
  CHECK_THROWS_AS(b.setBase("base", RigidInertia<S>(), BaseMode::Fixed), ModelError);
  const Model<S> after = b.build();
  CHECK(after.bodies() == before.bodies());
  CHECK(after.frames() == before.frames());
  CHECK(after.baseMode() == BaseMode::FreeFloating);
  CHECK(after.nv() == before.nv());
  // a failing build() does not alter the builder either: fix nothing, build twice, same error
  b.addBody("orphan", "ghost", "jo", Joint<S>::fixed(), Transform<S>(), goodInertia());
  CHECK_THROWS_AS(b.build(), ModelError);
  CHECK_THROWS_WITH(b.build(), Contains("unknown parent 'ghost'"));
}

TEST_CASE("model look-ups name what is missing", "[builder]") {
  const Model<S> m = twoLinks().build();
  CHECK(m.bodyId("link2") == 2);
  CHECK(m.jointId("j1") == 1);
  CHECK_THROWS_WITH(m.bodyId("nope"), Contains("no body named 'nope'"));
  CHECK_THROWS_WITH(m.jointId("nope"), Contains("no joint named 'nope'"));
  CHECK_THROWS_WITH(m.frameId("nope"), Contains("no frame named 'nope'"));
}

TEST_CASE("linkTransform equals X_J(q) X_T for every joint type and axis", "[builder][joint]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<S> U(-3.0, 3.0);
  std::vector<Joint<S>> joints{Joint<S>::fixed(), Joint<S>::spherical(), Joint<S>::planar(), Joint<S>::free(),
                               Joint<S>::revolute(Vector3<S>(1, 2, 3).normalized()),
                               Joint<S>::prismatic(Vector3<S>(-1, 0.5, 2).normalized()),
                               Joint<S>::helical(Vector3<S>::UnitZ(), 0.3)};
  for (int k = 0; k < 3; ++k)
    for (S sign : {S(1), S(-1)}) {
      joints.push_back(Joint<S>::revolute(sign * Vector3<S>::Unit(k)));
      joints.push_back(Joint<S>::prismatic(sign * Vector3<S>::Unit(k)));
      CHECK(joints.back().axis_index == k);
      CHECK(joints.back().axis_sign == sign);
    }
  CHECK(Joint<S>::revolute(Vector3<S>(1, 2, 3).normalized()).axis_index == -1);
  // mode_index: Φ = axis_sign · e_k exactly where it is set (the recursions' column selection), −1 elsewhere
  for (const Joint<S>& j : joints) {
    INFO("joint type " << toString(j.type) << ", axis " << j.axis.transpose());
    if (j.mode_index >= 0) {
      REQUIRE(j.nv == 1);
      CHECK((j.Phi.col(0) - j.axis_sign * Vector6<S>::Unit(j.mode_index)).norm() == 0.0);
    }
    const bool aligned_one_mode = (j.type == JointType::Revolute || j.type == JointType::Prismatic) && j.axis_index >= 0;
    CHECK((j.mode_index >= 0) == aligned_one_mode);
  }
  for (const Joint<S>& j : joints)
    for (int trial = 0; trial < 10; ++trial) {
      VectorX<S> qj = VectorX<S>::NullaryExpr(j.nq, [&] { return U(rng); });
      if (j.type == JointType::Spherical) qj.normalize();
      if (j.type == JointType::Free) qj.tail<4>().normalize();
      const Transform<S> X_T(expSO3<S>(Vector3<S>(U(rng), U(rng), U(rng))), Vector3<S>(U(rng), U(rng), U(rng)));
      const Transform<S> fast = linkTransform(j, qj, X_T), ref = jointTransform(j, qj) * X_T;
      INFO(toString(j.type) << " axis " << j.axis.transpose());
      CHECK((fast.E - ref.E).norm() < 1e-14);
      CHECK((fast.r - ref.r).norm() < 1e-14);
    }
}

TEST_CASE("inertia checks are relative to the inertia's trace; inconsistent ones on request", "[builder][inertia]") {
  const auto add = [](ModelBuilder<S>& b, const RigidInertia<S>& I) {
    b.addBody("body", "link2", "jb", Joint<S>::revolute(Vector3<S>::UnitZ()), Transform<S>(), I);
  };
  // a small body's real violation counts (the old absolute 1e-12 let this one through)
  {
    ModelBuilder<S> b = twoLinks();
    b.allowDegenerateInertias();
    CHECK_THROWS_WITH(add(b, RigidInertia<S>::fromMassComInertia(1e-3, Vector3<S>::Zero(), Vector3<S>(-1e-13, 1e-9, 1e-9).asDiagonal())),
                      Contains("body 'body'") && Contains("not positive semi-definite"));
  }
  // a heavy point mass far from the origin: the parallel-axis shift leaves rounding at the scale of m |c|^2 in Ī,
  // never a violation
  {
    ModelBuilder<S> b = twoLinks();
    b.allowDegenerateInertias();
    const RigidInertia<S> point = RigidInertia<S>::fromMassComInertia(100, Vector3<S>(10.1, -3.3, 7.7), Matrix3<S>::Zero());
    const RigidInertia<S> moved = point.transformedBack(Transform<S>::fromPose(
        Eigen::AngleAxis<S>(0.7, Vector3<S>(1, 2, 3).normalized()).toRotationMatrix(), Vector3<S>(0.3, 0.2, -0.1)));
    CHECK_NOTHROW(add(b, moved));
    CHECK(validate::inertiaViolation(moved).empty());
  }
  // allowInconsistentInertias: as written, but still finite, symmetric, m ≥ 0
  {
    ModelBuilder<S> b = twoLinks();
    b.allowInconsistentInertias();
    const RigidInertia<S> bad = RigidInertia<S>::fromMassComInertia(1, Vector3<S>::Zero(), Vector3<S>(0.01, 0.01, 0.05).asDiagonal());
    CHECK_NOTHROW(add(b, bad));
    CHECK(b.build().inertia(3).I == bad.I);
    ModelBuilder<S> c = twoLinks();
    c.allowInconsistentInertias();
    CHECK_THROWS_WITH(add(c, RigidInertia<S>(-1.0, Vector3<S>::Zero(), Matrix3<S>::Identity())), Contains("mass must be positive"));
  }
  // the nearest consistent inertia and the bound (inertia_check.hpp)
  const RigidInertia<S> bad = RigidInertia<S>::fromMassComInertia(2, Vector3<S>(0.1, 0, 0), Vector3<S>(0.01, 0.01, 0.05).asDiagonal());
  const RigidInertia<S> near = nearestConsistentInertia(bad);
  CHECK(validate::inertiaViolation(near).empty());
  CHECK(near.mass == 2.0);
  CHECK((near.com() - bad.com()).norm() < 1e-15);
  const RigidInertia<S> bounded = boundInertia(RigidInertia<S>::Zero(), 1e-4, 1e-8);
  CHECK(bounded.mass == 1e-4);
  CHECK((bounded.I - 1e-8 * Matrix3<S>::Identity()).norm() < 1e-22);
}

TEST_CASE("a 20 000-body chain builds in linear time (no walk per body to the root)", "[builder][deep]") {
  ModelBuilder<S> b;
  b.setBase("b0", goodInertia(), BaseMode::Fixed);
  const int n = 20000;
  for (int k = 1; k <= n; ++k)
    b.addBody("b" + std::to_string(k), "b" + std::to_string(k - 1), "j" + std::to_string(k),
              Joint<S>::revolute(k % 2 ? Vector3<S>::UnitZ() : Vector3<S>::UnitY()),
              Transform<S>::translation(Vector3<S>(0, 0, 0.01)), goodInertia());
  b.addFrame("tip", "b" + std::to_string(n), Transform<S>(), /*end_effector=*/true);
  const Model<S> m = b.build();
  CHECK(m.bodies() == n + 1);
  CHECK(m.parent(n) == n - 1);
  CHECK(m.subtreeEnd(0) == n + 1);
  CHECK(m.frame(m.endEffectors()[0]).body == n);
}
