// URDF export (io/urdf_writer.hpp): toUrdf then loadModel gives back the model, field by field, on random trees of
// every URDF-representable joint; rpy extraction is exact to rounding, also at gimbal lock; what URDF cannot
// express is a ModelError naming the joint.
#include <catch2/catch.hpp>
#include <cstdio>
#include <limits>

#include "support/random_model.hpp"
#include "unidyn/io/urdf.hpp"
#include "unidyn/io/urdf_writer.hpp"

using namespace unidyn;
using Catch::Matchers::Contains;
using S = double;
using test::relErr;

namespace {

const S kInf = std::numeric_limits<S>::infinity();

VectorX<S> one(S x) { return VectorX<S>::Constant(1, x); }

std::string padded(const char* stem, int k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%s%02d", stem, k);
  return buf;
}

enum Kind { RevoluteLimited, RevoluteContinuousRates, RevoluteContinuous, Prismatic, Free, Planar, Fixed, kKinds };

/// A random tree of URDF-representable joints (revolute with and without limits, prismatic, free, planar and, with
/// `fixed`, fixed), branching at the base and at links, with extra frames (also on the base and on fixed bodies).
/// Names are zero-padded, so that sibling joints sort in declaration order and the loader keeps the body order.
Model<S> randomUrdfTree(unsigned seed, BaseMode mode, int links, bool fixed) {
  test::RandomTree<S> rt(seed);
  ModelBuilder<S> b;
  b.setBase("base", rt.inertia(S(10), S(50)), mode, Joint<S>::planar(), "root_joint");
  std::vector<std::string> names{"base"};
  const int kinds = fixed ? kKinds : Fixed;
  for (int i = 1; i <= links; ++i) {
    const std::string parent = i <= 2 ? std::string("base") : names[rt.integer(0, i - 1)];
    const std::string name = padded("link", i), joint = padded("joint", i);
    const int kind = i <= kinds ? i - 1 : rt.integer(0, kinds - 1);
    Joint<S> j;
    switch (kind) {
      case RevoluteLimited:
      case RevoluteContinuousRates:
      case RevoluteContinuous: j = Joint<S>::revolute(rt.unit()); break;
      case Prismatic: j = Joint<S>::prismatic(rt.unit()); break;
      case Free: j = Joint<S>::free(); break;
      case Planar: j = Joint<S>::planar(); break;
      default: j = Joint<S>::fixed();
    }
    b.addBody(name, parent, joint, j, rt.transform(), rt.inertia());
    if (kind == RevoluteLimited)
      b.setLimits(joint, one(rt.uniform(-3, -0.1)), one(rt.uniform(0.1, 3)), one(rt.uniform(0.5, 5)), one(rt.uniform(1, 100)));
    if (kind == RevoluteContinuousRates) b.setLimits(joint, one(-kInf), one(kInf), one(rt.uniform(0.5, 5)), one(rt.uniform(1, 100)));
    if (kind == Prismatic)
      b.setLimits(joint, one(rt.uniform(-1, 0)), one(rt.uniform(0.01, 1)), one(rt.uniform(0.1, 2)), one(rt.uniform(10, 500)));
    names.push_back(name);
  }
  b.addFrame("frame_on_base", "base", rt.transform());
  for (int f = 1; f <= 5; ++f) b.addFrame(padded("frame", f), names[rt.integer(1, links)], rt.transform(S(0.2)), f % 2 == 1);
  return b.build();
}

/// What the loader makes of bodies on fixed joints: merged into their moving ancestor (inertia lumped by the
/// parallel-axis rule, the body a frame), their children and frames re-attached with composed placements.
Model<S> mergeFixed(const Model<S>& m) {
  const Index N = m.bodies();
  std::vector<Index> host(N);
  std::vector<Transform<S>> X(N);  // host → body i
  std::vector<RigidInertia<S>> I(N, RigidInertia<S>::Zero());
  for (Index i = 0; i < N; ++i) {
    if (i == 0 || m.joint(i).type != JointType::Fixed) {
      host[i] = i;
      X[i] = Transform<S>();
    } else {
      host[i] = host[m.parent(i)];
      X[i] = m.jointPlacement(i) * X[m.parent(i)];
    }
    I[host[i]] += m.inertia(i).transformedBack(X[i]);
  }
  ModelBuilder<S> b;
  b.allowDegenerateInertias();
  b.setBase(m.bodyName(0), I[0], m.baseMode(), m.joint(0), "root_joint");
  for (Index i = 1; i < N; ++i) {
    const Joint<S>& j = m.joint(i);
    if (j.type == JointType::Fixed) continue;
    const Index p = m.parent(i);
    b.addBody(m.bodyName(i), m.bodyName(host[p]), m.jointName(i), j, m.jointPlacement(i) * X[p], I[i]);
    b.setLimits(m.jointName(i), m.lowerLimits().segment(m.qIndex(i), j.nq), m.upperLimits().segment(m.qIndex(i), j.nq),
                m.velocityLimits().segment(m.vIndex(i), j.nv), m.effortLimits().segment(m.vIndex(i), j.nv));
  }
  for (Index i = 1; i < N; ++i)
    if (m.joint(i).type == JointType::Fixed) b.addFrame(m.bodyName(i), m.bodyName(host[i]), X[i]);
  for (Index f = N; f < m.frames(); ++f) {
    const Frame<S>& fr = m.frame(f);
    b.addFrame(fr.name, m.bodyName(host[fr.body]), fr.placement * X[fr.body]);
  }
  b.setGravity(m.gravity());
  return b.build();
}

bool sameLimit(double a, double b, double tol) {
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::abs(a - b) <= tol * std::max(1.0, std::abs(b));
}

// Placements come back to ~1e-15: translations exactly (17 digits), rotations to a few units in the last place —
// each rpy angle rounded to a double is already off by up to ~3.5e-16 rad, so ~1e-15 is the floor of any rpy text.
struct Tolerance {
  double fields = 1e-12;      // inertias, limits, axes
  double placements = 2e-15;  // joint and frame placements: E and r, relative
};

/// `loaded` equals `expected` field by field, bodies and frames matched by name (with `same_order`, bodies also
/// by index). The base joint is compared by type only (its name is the loader's root_joint); end-effector flags
/// are not compared (URDF has none).
void expectSameModel(const Model<S>& loaded, const Model<S>& expected, bool same_order, Tolerance tol = {}) {
  const Model<S>&a = loaded, &b = expected;
  REQUIRE(a.bodies() == b.bodies());
  REQUIRE(a.nq() == b.nq());
  REQUIRE(a.nv() == b.nv());
  CHECK(a.baseMode() == b.baseMode());
  CHECK(a.jointName(0) == "root_joint");
  for (Index ib = 0; ib < b.bodies(); ++ib) {
    INFO("body '" << b.bodyName(ib) << "'");
    REQUIRE_NOTHROW(a.bodyId(b.bodyName(ib)));
    const Index ia = a.bodyId(b.bodyName(ib));
    if (same_order) CHECK(ia == ib);
    if (ib > 0) {
      CHECK(a.bodyName(a.parent(ia)) == b.bodyName(b.parent(ib)));
      CHECK(a.jointName(ia) == b.jointName(ib));
    }
    CHECK(a.children(ia).size() == b.children(ib).size());
    const Joint<S>&ja = a.joint(ia), &jb = b.joint(ib);
    CHECK(ja.type == jb.type);
    REQUIRE(ja.nq == jb.nq);
    REQUIRE(ja.nv == jb.nv);
    CHECK(relErr(ja.axis, jb.axis) <= tol.fields);
    CHECK(ja.pitch == jb.pitch);
    CHECK(relErr(ja.Phi, jb.Phi) <= tol.fields);
    CHECK(relErr(a.jointPlacement(ia).E, b.jointPlacement(ib).E) <= tol.placements);
    CHECK(relErr(a.jointPlacement(ia).r, b.jointPlacement(ib).r) <= tol.placements);
    const RigidInertia<S>&Ma = a.inertia(ia), &Mb = b.inertia(ib);
    CHECK(std::abs(Ma.mass - Mb.mass) <= tol.fields * std::max(1.0, Mb.mass));
    CHECK(relErr(Ma.h, Mb.h) <= tol.fields);
    CHECK(relErr(Ma.I, Mb.I) <= tol.fields);
    for (int k = 0; k < jb.nq; ++k) {
      CHECK(sameLimit(a.lowerLimits()[a.qIndex(ia) + k], b.lowerLimits()[b.qIndex(ib) + k], tol.fields));
      CHECK(sameLimit(a.upperLimits()[a.qIndex(ia) + k], b.upperLimits()[b.qIndex(ib) + k], tol.fields));
    }
    for (int k = 0; k < jb.nv; ++k) {
      CHECK(sameLimit(a.velocityLimits()[a.vIndex(ia) + k], b.velocityLimits()[b.vIndex(ib) + k], tol.fields));
      CHECK(sameLimit(a.effortLimits()[a.vIndex(ia) + k], b.effortLimits()[b.vIndex(ib) + k], tol.fields));
      CHECK(a.forceLaw(a.vIndex(ia) + k) == b.forceLaw(b.vIndex(ib) + k));
    }
  }
  REQUIRE(a.frames() == b.frames());
  for (Index fb = 0; fb < b.frames(); ++fb) {
    const Frame<S>& Fb = b.frame(fb);
    INFO("frame '" << Fb.name << "'");
    REQUIRE(a.hasFrame(Fb.name));
    const Frame<S>& Fa = a.frame(a.frameId(Fb.name));
    CHECK(a.bodyName(Fa.body) == b.bodyName(Fb.body));
    CHECK(relErr(Fa.placement.E, Fb.placement.E) <= tol.placements);
    CHECK(relErr(Fa.placement.r, Fb.placement.r) <= tol.placements);
  }
  CHECK(relErr(a.gravity(), b.gravity()) == 0.0);
  CHECK(std::abs(a.totalMass() - b.totalMass()) <= tol.fields * b.totalMass());
}

Model<S> roundTrip(const Model<S>& m, const std::string& name = "r") {
  unidyn::urdf::LoadOptions opt;
  opt.base = m.baseMode();
  opt.mobile_joint = m.joint(0).type == JointType::Fixed || m.baseDofs() == 6 ? Joint<S>::planar() : m.joint(0);
  opt.gravity = m.gravity();
  opt.warning = [](const std::string& w) { FAIL("unexpected warning: " << w); };
  return unidyn::urdf::loadModelFromString(unidyn::urdf::toUrdf(m, name), opt, nullptr, "roundtrip.urdf");
}

}  // namespace

TEST_CASE("toUrdf → loadModel reproduces random trees field by field", "[urdf_writer]") {
  const BaseMode modes[] = {BaseMode::Fixed, BaseMode::Mobile, BaseMode::FreeFloating, BaseMode::FreeFlying, BaseMode::Flexible};
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const BaseMode mode = modes[seed % 5];
    const int links = 6 + int(seed % 4) * 4;
    INFO("seed " << seed << ", " << toString(mode) << " base, " << links << " links");
    const Model<S> m = randomUrdfTree(seed, mode, links, /*fixed=*/false);
    const Model<S> loaded = roundTrip(m);
    expectSameModel(loaded, m, /*same_order=*/true);
  }
}

TEST_CASE("toUrdf → loadModel with fixed joints gives the merged model", "[urdf_writer]") {
  for (unsigned seed = 100; seed < 130; ++seed) {
    const BaseMode mode = seed % 2 ? BaseMode::FreeFloating : BaseMode::Fixed;
    INFO("seed " << seed);
    const Model<S> m = randomUrdfTree(seed, mode, 14, /*fixed=*/true);
    const Model<S> expected = mergeFixed(m);
    REQUIRE(expected.bodies() < m.bodies());  // some fixed bodies were merged
    const Model<S> loaded = roundTrip(m);
    // composed placements: products of rounded rotations; lumped inertias are summed in another order by the loader
    expectSameModel(loaded, expected, /*same_order=*/true, Tolerance{1e-12, 4e-15});
  }
}

TEST_CASE("rpy: exact to rounding everywhere, including at and near pitch = ±π/2", "[urdf_writer]") {
  test::RandomTree<S> rt(7);
  std::vector<Matrix3<S>> Rs;
  for (int k = 0; k < 200; ++k) Rs.push_back(rt.rotation());
  Rs.push_back(Matrix3<S>::Identity());
  for (int ax = 0; ax < 3; ++ax) {
    Rs.push_back(Matrix3<S>(Eigen::AngleAxisd(M_PI, Vector3<S>::Unit(ax))));
    Rs.push_back(Matrix3<S>(Eigen::AngleAxisd(M_PI / 2, Vector3<S>::Unit(ax))));
  }
  Rs.push_back(Matrix3<S>(Eigen::AngleAxisd(M_PI, Vector3<S>(1, 1, 0).normalized())));
  Matrix3<S> Ry90;  // exact ±π/2 about y, and composed with exact quarter turns
  Ry90 << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  Rs.push_back(Ry90);
  Rs.push_back(Ry90.transpose());
  Matrix3<S> Rz90;
  Rz90 << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  Rs.push_back(Rz90 * Ry90);
  Rs.push_back(Ry90 * Rz90);
  Rs.push_back(Rz90 * Ry90.transpose() * Rz90);
  for (double sign : {1.0, -1.0})
    for (double delta : {0.0, 1e-16, 1e-12, 1e-8, 1e-4})
      for (int k = 0; k < 10; ++k)
        Rs.push_back(unidyn::urdf::rpyToRotation(Vector3<S>(rt.uniform(-M_PI, M_PI), sign * (M_PI / 2 - delta), rt.uniform(-M_PI, M_PI))));

  // directly, and through URDF text and urdfdom: one frame on the base per rotation
  ModelBuilder<S> b;
  b.setBase("base", rt.inertia(), BaseMode::FreeFloating);
  for (size_t k = 0; k < Rs.size(); ++k) {
    INFO("rotation " << k << ":\n" << Rs[k]);
    const Vector3<S> rpy = unidyn::urdf::rotationToRpy(Rs[k]);
    CHECK(std::abs(rpy.y()) <= M_PI / 2);
    CHECK(rpy.cwiseAbs().maxCoeff() <= M_PI);
    CHECK(relErr(unidyn::urdf::rpyToRotation(rpy), Rs[k]) < 2e-15);
    b.addFrame("f" + std::to_string(k), "base", Transform<S>::fromPose(Rs[k], rt.vec()));
  }
  const Model<S> m = b.build();
  expectSameModel(roundTrip(m), m, true);  // placements to 2e-15
}

TEST_CASE("toUrdf: the text, continuous joints, massless links, escaped names", "[urdf_writer]") {
  test::RandomTree<S> rt(3);
  ModelBuilder<S> b;
  b.allowDegenerateInertias();
  b.setBase("base & <co>", rt.inertia(), BaseMode::Fixed);
  b.addBody("mid", "base & <co>", "j1 \"quoted\"", Joint<S>::revolute(Vector3<S>::UnitZ()), Transform<S>(), RigidInertia<S>::Zero());
  b.addBody("tip", "mid", "j2", Joint<S>::revolute(Vector3<S>::UnitY()), Transform<S>::translation(Vector3<S>(0, 0, 0.3)),
            rt.inertia());
  b.setLimits("j2", one(-kInf), one(kInf), one(2.0), one(5.0));
  b.addFrame("it's", "tip", rt.transform());
  const Model<S> m = b.build();
  const std::string xml = unidyn::urdf::toUrdf(m, "a&b");
  CHECK_THAT(xml, Contains("<robot name=\"a&amp;b\">"));
  CHECK_THAT(xml, Contains("<link name=\"base &amp; &lt;co&gt;\">"));
  CHECK_THAT(xml, Contains("<link name=\"mid\"/>"));  // massless: no <inertial>
  CHECK_THAT(xml, Contains("name=\"j1 &quot;quoted&quot;\" type=\"continuous\""));
  CHECK_THAT(xml, Contains("<limit effort=\"5\" velocity=\"2\"/>"));
  CHECK_THAT(xml, Contains("<joint name=\"it&apos;s_joint\" type=\"fixed\">"));
  CHECK(xml.find("-0 ") == std::string::npos);
  CHECK(xml.find("-0\"") == std::string::npos);
  const Model<S> loaded = roundTrip(m);
  expectSameModel(loaded, m, true);
  CHECK(loaded.inertia(1).mass == 0.0);
  // a continuous joint without rates: no <limit> at all
  ModelBuilder<S> c;
  c.setBase("base", rt.inertia(), BaseMode::FreeFloating);
  c.addBody("l1", "base", "j1", Joint<S>::revolute(Vector3<S>::UnitX()), rt.transform(), rt.inertia());
  const std::string xc = unidyn::urdf::toUrdf(c.build(), "c");
  CHECK_THAT(xc, Contains("type=\"continuous\""));
  CHECK(xc.find("<limit") == std::string::npos);
  // a frame whose "<name>_joint" is taken by a joint gets a suffix
  c.addFrame("l2", "l1", rt.transform());
  c.addBody("l3", "l1", "l2_joint", Joint<S>::revolute(Vector3<S>::UnitX()), rt.transform(), rt.inertia());
  const Model<S> mc = c.build();
  CHECK_THAT(unidyn::urdf::toUrdf(mc, "c"), Contains("<joint name=\"l2_joint_1\" type=\"fixed\">"));
  expectSameModel(roundTrip(mc), mc, true);
}

TEST_CASE("toUrdf: sibling joints that do not sort by name come back renumbered, same tree", "[urdf_writer]") {
  test::RandomTree<S> rt(11);
  ModelBuilder<S> b;
  b.setBase("base", rt.inertia(), BaseMode::FreeFloating);
  b.addBody("zeta", "base", "z_joint", Joint<S>::revolute(rt.unit()), rt.transform(), rt.inertia());
  b.addBody("zeta2", "zeta", "z2_joint", Joint<S>::prismatic(rt.unit()), rt.transform(), rt.inertia());
  b.setLimits("z2_joint", one(-0.5), one(0.5), one(1), one(100));
  b.addBody("alpha", "base", "a_joint", Joint<S>::revolute(rt.unit()), rt.transform(), rt.inertia());
  b.addFrame("tool", "zeta2", rt.transform());
  const Model<S> m = b.build();
  const Model<S> loaded = roundTrip(m);
  CHECK(m.bodyName(1) == "zeta");
  CHECK(loaded.bodyName(1) == "alpha");  // urdfdom orders child joints by name
  expectSameModel(loaded, m, /*same_order=*/false);
}

TEST_CASE("toUrdf: what URDF cannot express is an error naming the joint", "[urdf_writer]") {
  test::RandomTree<S> rt(5);
  const auto withJoint = [&](const Joint<S>& j, const std::string& name) {
    ModelBuilder<S> b;
    b.setBase("base", rt.inertia(), BaseMode::FreeFloating);
    b.addBody("l1", "base", "j1", Joint<S>::revolute(Vector3<S>::UnitZ()), rt.transform(), rt.inertia());
    b.addBody("l2", "l1", name, j, rt.transform(), rt.inertia());
    return b;
  };
  const auto expectError = [](const ModelBuilder<S>& b, const std::string& joint, const std::string& problem) {
    const Model<S> m = b.build();
    INFO(joint);
    CHECK_THROWS_AS(unidyn::urdf::toUrdf(m, "r"), ModelError);
    CHECK_THROWS_WITH(unidyn::urdf::toUrdf(m, "r"), Contains("joint '" + joint + "'") && Contains(problem));
  };
  expectError(withJoint(Joint<S>::spherical(), "shoulder_ball"), "shoulder_ball", "spherical, which has no URDF counterpart");
  expectError(withJoint(Joint<S>::helical(Vector3<S>::UnitZ(), 0.01), "screw"), "screw", "helical");
  Matrix6X<S> Phi = Matrix6X<S>::Zero(6, 2);
  Phi(2, 0) = 1;
  Phi(5, 1) = 1;
  expectError(withJoint(Joint<S>::general(Phi), "cylinder"), "cylinder", "general");
  // limits URDF cannot write
  expectError(withJoint(Joint<S>::prismatic(Vector3<S>::UnitX()), "slide"), "slide", "position limits");
  ModelBuilder<S> half = withJoint(Joint<S>::revolute(Vector3<S>::UnitX()), "half");
  half.setLimits("half", one(-1), one(kInf), one(1), one(1));
  expectError(half, "half", "position limits");
  ModelBuilder<S> rates = withJoint(Joint<S>::revolute(Vector3<S>::UnitX()), "rates");
  rates.setLimits("rates", one(-1), one(1), one(kInf), one(kInf));
  expectError(rates, "rates", "velocity and effort");
  ModelBuilder<S> mixed = withJoint(Joint<S>::revolute(Vector3<S>::UnitX()), "mixed");
  mixed.setLimits("mixed", one(-kInf), one(kInf), one(1), one(kInf));
  expectError(mixed, "mixed", "velocity and effort");
  ModelBuilder<S> floating = withJoint(Joint<S>::free(), "float");
  floating.setLimits("float", VectorX<S>::Constant(7, -1), VectorX<S>::Constant(7, 1), VectorX<S>::Constant(6, kInf),
                     VectorX<S>::Constant(6, kInf));
  expectError(floating, "float", "floating joints have no position limits");
  expectError(withJoint(Joint<S>::revolute(Vector3<S>::UnitZ()), "root_joint"), "root_joint", "base joint");
}
