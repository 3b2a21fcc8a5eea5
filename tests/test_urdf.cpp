// URDF import: the mapping to the unified model, and every error case naming the file and the culprit.
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <random>
#include <sstream>

#include "support/random_model.hpp"
#include "unidyn/io/urdf.hpp"

using namespace unidyn;
using Catch::Matchers::Contains;
using S = double;
using test::relErr;

namespace {
std::string robot(const std::string& links, const std::string& joints) {
  return "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n" + links + joints + "</robot>\n";
}
std::string link(const std::string& name, const std::string& inertial =
    "<inertial><origin xyz=\"0.1 0 0\" rpy=\"0 0 0\"/><mass value=\"2\"/>"
    "<inertia ixx=\"0.02\" ixy=\"0\" ixz=\"0\" iyy=\"0.03\" iyz=\"0\" izz=\"0.04\"/></inertial>") {
  return "  <link name=\"" + name + "\">" + inertial + "</link>\n";
}
std::string joint(const std::string& name, const std::string& type, const std::string& parent, const std::string& child,
                  const std::string& extra = "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/>",
                  const std::string& origin = "<origin xyz=\"0 0 0.5\" rpy=\"0 0 0\"/>") {
  return "  <joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" + child +
         "\"/>" + origin + extra + "</joint>\n";
}
Model<S> load(const std::string& xml, unidyn::urdf::LoadOptions opt = {}, unidyn::urdf::LoadReport* rep = nullptr) {
  if (!opt.warning) opt.warning = [](const std::string&) {};
  return unidyn::urdf::loadModelFromString(xml, opt, rep, "test.urdf");
}
}  // namespace

TEST_CASE("URDF joints, limits, fixed-joint merging and frames", "[urdf]") {
  const std::string xml = robot(link("base") + link("l1") + link("l2") + link("tool", "") + link("cam") + link("slider") +
                                    link("float") + link("plane"),
                                joint("j1", "revolute", "base", "l1") +
                                    joint("j2", "continuous", "l1", "l2", "<axis xyz=\"0 2 0\"/><limit effort=\"5\" velocity=\"3\"/>") +
                                    joint("j_tool", "fixed", "l2", "tool", "", "<origin xyz=\"0 0 0.1\" rpy=\"0.1 0.2 0.3\"/>") +
                                    joint("j_cam", "fixed", "tool", "cam", "", "<origin xyz=\"0.05 0 0\" rpy=\"0 0 1\"/>") +
                                    joint("j3", "prismatic", "base", "slider", "<axis xyz=\"1 0 0\"/><limit lower=\"0\" upper=\"0.3\" effort=\"100\" velocity=\"1\"/>") +
                                    joint("j4", "floating", "slider", "float", "") + joint("j5", "planar", "float", "plane", "<axis xyz=\"0 0 1\"/>"));
  unidyn::urdf::LoadReport rep;
  const Model<S> m = load(xml, {}, &rep);
  REQUIRE(m.bodies() == 6);  // tool and cam merged into l2
  // depth first, children by joint name: j1 (l1, l2) before j3 (slider, float, plane)
  CHECK(m.bodyName(1) == "l1");
  CHECK(m.bodyName(2) == "l2");
  CHECK(m.bodyName(3) == "slider");
  CHECK(m.jointName(0) == "root_joint");
  CHECK(m.joint(1).type == JointType::Revolute);
  CHECK(m.joint(2).type == JointType::Revolute);
  CHECK(m.joint(2).axis == Vector3<S>::UnitY());  // normalised
  CHECK(m.joint(3).type == JointType::Prismatic);
  CHECK(m.joint(4).type == JointType::Free);
  CHECK(m.joint(5).type == JointType::Planar);
  CHECK(m.nq() == 1 + 1 + 1 + 7 + 3);
  CHECK(rep.warnings.size() == 1);
  CHECK_THAT(rep.warnings[0], Contains("joint 'j2'") && Contains("normalised"));
  CHECK(rep.merged_links == std::vector<std::string>{"tool", "cam"});
  // limits
  CHECK(m.lowerLimits()[m.qIndex(1)] == -1);
  CHECK(m.upperLimits()[m.qIndex(1)] == 1);
  CHECK(m.effortLimits()[m.vIndex(1)] == 10);
  CHECK(std::isinf(m.lowerLimits()[m.qIndex(2)]));  // continuous
  CHECK(m.velocityLimits()[m.vIndex(2)] == 3);
  CHECK(m.upperLimits()[m.qIndex(3)] == 0.3);
  // mass: 7 links with inertial of 2 kg (tool has none)
  CHECK(m.totalMass() == Approx(14.0));
  // merged links keep their placement as frames: cam = l2 · X(j_tool) · X(j_cam)
  const Index cam = m.frameId("cam");
  CHECK(m.frame(cam).body == 2);
  const Transform<S> X_tool = Transform<S>::fromPose(
      Matrix3<S>(Eigen::AngleAxisd(0.3, Vector3<S>::UnitZ()) * Eigen::AngleAxisd(0.2, Vector3<S>::UnitY()) *
                 Eigen::AngleAxisd(0.1, Vector3<S>::UnitX())), Vector3<S>(0, 0, 0.1));
  const Transform<S> X_cam = Transform<S>::fromPose(Matrix3<S>(Eigen::AngleAxisd(1.0, Vector3<S>::UnitZ())), Vector3<S>(0.05, 0, 0));
  CHECK(relErr(m.frame(cam).placement.toMatrix(), (X_cam * X_tool).toMatrix()) < 1e-15);
  // the lumped inertia of l2 is exact: l2 + cam (tool is massless), by the parallel-axis rule
  const RigidInertia<S> I_link = RigidInertia<S>::fromMassComInertia(2, Vector3<S>(0.1, 0, 0), Vector3<S>(0.02, 0.03, 0.04).asDiagonal());
  const RigidInertia<S> expected = I_link + I_link.transformedBack(X_cam * X_tool);
  CHECK(relErr(m.inertia(2).toMatrix(), expected.toMatrix()) < 1e-15);
}

TEST_CASE("URDF base modes, passive joints, mimic joints, gravity", "[urdf]") {
  const std::string xml = robot(link("base") + link("l1") + link("l2"),
                                joint("j1", "revolute", "base", "l1") +
                                    joint("j2", "revolute", "l1", "l2", "<axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/><mimic joint=\"j1\" multiplier=\"2\" offset=\"0.1\"/>"));
  unidyn::urdf::LoadOptions opt;
  opt.base = BaseMode::FreeFloating;
  opt.passive.push_back({"j2", ForceLaw::SpringDamper, 3.0, 0.2, -1});
  opt.gravity = Vector3<S>(0, 0, -9.81);
  std::vector<std::string> warnings;
  opt.warning = [&](const std::string& w) { warnings.push_back(w); };
  unidyn::urdf::LoadReport rep;
  const Model<S> m = unidyn::urdf::loadModelFromString(xml, opt, &rep, "mimic.urdf");
  CHECK(m.baseMode() == BaseMode::FreeFloating);
  CHECK(m.nv() == 8);
  CHECK(m.forceLaw(7) == ForceLaw::SpringDamper);
  CHECK(m.stiffness()[7] == 3.0);
  CHECK(m.gravity().z() == -9.81);
  REQUIRE(rep.mimics.size() == 1);
  CHECK(rep.mimics[0].mimicked == "j1");
  CHECK(rep.mimics[0].multiplier == 2.0);
  REQUIRE(warnings.size() == 1);
  CHECK_THAT(warnings[0], Contains("mimic.urdf") && Contains("joint 'j2' mimics 'j1'"));

  unidyn::urdf::LoadOptions bad = opt;
  bad.passive = {{"nope", ForceLaw::Free, 0, 0, -1}};
  CHECK_THROWS_WITH(unidyn::urdf::loadModelFromString(xml, bad, nullptr, "mimic.urdf"), Contains("mimic.urdf") && Contains("'nope'"));
}

TEST_CASE("URDF errors name the file and the culprit", "[urdf]") {
  const auto expectError = [](const std::string& xml, const std::string& culprit) {
    INFO(xml);
    CHECK_THROWS_AS(load(xml), unidyn::urdf::UrdfError);
    CHECK_THROWS_WITH(load(xml), Contains("test.urdf") && Contains(culprit));
  };
  const auto expectRejected = [](const std::string& xml, const std::string& culprit) {  // InertiaPolicy::Reject
    INFO(xml);
    unidyn::urdf::LoadOptions opt;
    opt.inertia = InertiaPolicy::Reject;
    CHECK_THROWS_WITH(load(xml, opt), Contains("test.urdf") && Contains(culprit));
  };
  const std::string two = link("base") + link("l1");
  expectError("<robot name=\"r\"><link name=\"a\"></robot>", "invalid URDF");                        // malformed XML
  expectError("this is not xml", "invalid URDF");
  expectError(robot(link("a") + link("b"), ""), "invalid URDF");                                     // several roots
  expectError(robot(two, joint("j1", "revolute", "base", "ghost")), "ghost");                          // missing link
  expectError(robot(two, joint("j1", "hinge", "base", "l1")), "hinge");                                // unknown type
  expectError(robot(two, joint("j1", "revolute", "base", "l1", "<axis xyz=\"0 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>")),
              "joint 'j1': axis is zero");
  expectError(robot(link("base") + link("l1", "<inertial><mass value=\"-1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>"),
                    joint("j1", "revolute", "base", "l1")),
              "link 'l1': mass must not be negative");
  expectRejected(robot(link("base") + link("l1", "<inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"-1\" iyz=\"0\" izz=\"1\"/></inertial>"),
                    joint("j1", "revolute", "base", "l1")),
              "link 'l1': rotational inertia about the centre of mass is not positive semi-definite");
  expectRejected(robot(link("base") + link("l1", "<inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"1\"/></inertial>"),
                    joint("j1", "revolute", "base", "l1")),
              "link 'l1': principal moments");
  expectError(robot(link("base") + link("l1", "<inertial><mass value=\"nan\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>"),
                    joint("j1", "revolute", "base", "l1")),
              "l1");
  expectError(robot(two, joint("j1", "revolute", "base", "l1", "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>",
                               "<origin xyz=\"0 inf 0\"/>")),
              "j1");
  expectError(robot(two, joint("j1", "planar", "base", "l1", "<axis xyz=\"1 0 0\"/>")), "joint 'j1': planar joints are supported with axis (0 0 1) only");
  // a massless link moved by a joint with nothing below it: singular dynamics
  expectError(robot(link("base") + link("l1", ""), joint("j1", "revolute", "base", "l1")),
              "joint 'j1' (body 'l1'): the bodies it moves have no inertia");
  // a point mass on the axis of its revolute joint: also singular
  expectError(robot(link("base") + link("l1", "<inertial><mass value=\"1\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial>"),
                    joint("j1", "revolute", "base", "l1")),
              "joint 'j1'");
  // duplicate link names
  expectError(robot(link("base") + link("base"), ""), "base");

  CHECK_THROWS_WITH(unidyn::urdf::loadModel("/nonexistent/robot.urdf"), Contains("/nonexistent/robot.urdf") && Contains("cannot open file"));
}

TEST_CASE("massless links that keep the dynamics regular are accepted", "[urdf]") {
  // two orthogonal joints through a massless link: the massive child makes both DoF move inertia
  const std::string xml = robot(link("base") + link("mid", "") + link("l2"),
                                joint("j1", "revolute", "base", "mid") +
                                    joint("j2", "revolute", "mid", "l2", "<axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"));
  const Model<S> m = load(xml);
  CHECK(m.bodies() == 3);
  CHECK(m.inertia(1).mass == 0.0);
}

TEST_CASE("URDF end-effectors, flexible base springs, planar axis sign, directories", "[urdf]") {
  const std::string xml = robot(link("base") + link("l1") + link("l2") + link("tool", ""),
                                joint("j1", "revolute", "base", "l1") + joint("j2", "revolute", "l1", "l2") +
                                    joint("jt", "fixed", "l2", "tool", "", "<origin xyz=\"0 0 0.1\"/>"));
  unidyn::urdf::LoadOptions opt;
  opt.end_effectors = {"tool", "l1"};
  opt.base = BaseMode::Flexible;
  opt.base_stiffness = Matrix6<S>::Identity() * 1e4;
  opt.base_damping = Matrix6<S>::Identity() * 10;
  opt.base_rest = Transform<S>::translation(Vector3<S>(0, 0, 2));
  const Model<S> m = load(xml, opt);
  REQUIRE(m.endEffectors().size() == 2);
  CHECK(m.frame(m.endEffectors()[0]).name == "tool");
  CHECK(m.frame(m.endEffectors()[1]).name == "l1");
  CHECK(m.baseStiffness()(0, 0) == 1e4);
  CHECK(m.baseDamping()(5, 5) == 10);
  CHECK(m.restConfiguration()[2] == 2.0);
  opt.end_effectors = {"gripper"};
  CHECK_THROWS_WITH(load(xml, opt), Contains("test.urdf") && Contains("unknown frame 'gripper'"));
  opt.end_effectors = {"tool", "tool"};
  CHECK_THROWS_WITH(load(xml, opt), Contains("'tool' is declared an end-effector twice"));
  CHECK_THROWS_WITH(load(robot(link("base") + link("l1"), joint("j1", "planar", "base", "l1", "<axis xyz=\"0 0 -1\"/>"))),
                    Contains("joint 'j1': planar joints are supported with axis (0 0 1) only"));
  CHECK_THROWS_WITH(unidyn::urdf::loadModel(UNIDYN_SOURCE_DIR), Contains("is a directory"));
}

// ---- the inertia policy (io/inertia_policy.hpp) ---------------------------------------------------------------

namespace {
std::string inertial(const std::string& mass, const std::string& xyz, const std::string& rpy, const Vector3<S>& d,
                     const Vector3<S>& off = Vector3<S>::Zero()) {
  std::ostringstream os;
  os.precision(17);
  os << "<inertial><origin xyz=\"" << xyz << "\" rpy=\"" << rpy << "\"/><mass value=\"" << mass << "\"/><inertia ixx=\""
     << d[0] << "\" ixy=\"" << off[0] << "\" ixz=\"" << off[1] << "\" iyy=\"" << d[1] << "\" iyz=\"" << off[2]
     << "\" izz=\"" << d[2] << "\"/></inertial>";
  return os.str();
}
std::string oneJoint(const std::string& l1_inertial) {
  return robot(link("base") + link("l1", l1_inertial), joint("j1", "revolute", "base", "l1"));
}
unidyn::urdf::LoadOptions policy(InertiaPolicy p) {
  unidyn::urdf::LoadOptions opt;
  opt.inertia = p;
  return opt;
}

// Dykstra's alternating projections onto the three half-spaces x_i + x_j ≥ x_k: converges to the Euclidean
// projection onto their intersection, independently of the loader's active-set solution.
Vector3<S> dykstra(const Vector3<S>& l) {
  const Matrix3<S> a = (Matrix3<S>() << -1, 1, 1, 1, -1, 1, 1, 1, -1).finished();
  Vector3<S> x = l;
  Matrix3<S> p = Matrix3<S>::Zero();  // column k: the correction of half-space k
  for (int it = 0; it < 20000; ++it)
    for (int k = 0; k < 3; ++k) {
      const Vector3<S> y = x + p.col(k);
      const Vector3<S> ak = a.row(k).transpose();
      const S viol = ak.dot(y);
      x = viol < 0 ? Vector3<S>(y - viol / ak.squaredNorm() * ak) : y;
      p.col(k) = y - x;
    }
  return x;
}
}  // namespace

TEST_CASE("inertia policy keep: loads an inconsistent link as written, one warning naming file and link", "[urdf][inertia]") {
  const std::string xml = oneJoint(inertial("1", "0.1 0 0", "0 0 0", {0.1, 0.1, 1}));  // 0.1 + 0.1 < 1
  std::vector<std::string> seen;
  unidyn::urdf::LoadOptions opt;
  opt.warning = [&](const std::string& w) { seen.push_back(w); };
  unidyn::urdf::LoadReport rep;
  const Model<S> m = unidyn::urdf::loadModelFromString(xml, opt, &rep, "test.urdf");
  const RigidInertia<S> written = RigidInertia<S>::fromMassComInertia(1, {0.1, 0, 0}, Vector3<S>(0.1, 0.1, 1).asDiagonal());
  CHECK(relErr(m.inertia(1).toMatrix(), written.toMatrix()) < 1e-15);
  REQUIRE(seen.size() == 1);
  CHECK_THAT(seen[0], Contains("test.urdf") && Contains("link 'l1'") && Contains("triangle inequality") &&
                          Contains("as written") && Contains("'repair'") && Contains("'reject'"));
  REQUIRE(rep.inertia.size() == 1);
  CHECK(rep.inertia[0].link == "l1");
  CHECK(rep.inertia[0].body == "l1");
  CHECK(rep.inertia[0].action == "kept as written");
  // the default is keep
  CHECK(unidyn::urdf::LoadOptions().inertia == InertiaPolicy::Keep);
  // reject: today's strict error, naming the link
  CHECK_THROWS_WITH(load(xml, policy(InertiaPolicy::Reject)),
                    Contains("test.urdf") && Contains("link 'l1'") && Contains("triangle inequality"));
}

TEST_CASE("inertia policy repair: the nearest consistent inertia, checked against an eigen-decomposition", "[urdf][inertia]") {
  struct Case {
    Vector3<S> moments, off;  // as written (diagonal, then ixy ixz iyz), about the COM in the inertial frame
    std::string rpy;
  };
  const Case cases[] = {
      {{0.1, 0.1, 1}, {0, 0, 0}, "0 0 0"},           // triangle inequality only
      {{-1, 2, 3}, {0, 0, 0}, "0.3 -0.2 0.5"},        // a negative moment and the triangle: two constraints active
      {{1, -0.5, 1}, {0.2, 0, 0.1}, "1 0.5 -0.7"},   // not positive semi-definite, off-diagonal terms
      {{0.02, 0.03, 0.2}, {0.01, -0.02, 0.005}, "0 1.2 0"},
  };
  for (const Case& c : cases) {
    const std::string xml = oneJoint(inertial("2", "0.1 -0.2 0.3", c.rpy, c.moments, c.off));
    unidyn::urdf::LoadReport rep_keep, rep;
    const Model<S> kept = load(xml, {}, &rep_keep);
    const Model<S> m = load(xml, policy(InertiaPolicy::Repair), &rep);
    INFO(xml);
    REQUIRE(rep.inertia.size() == 1);
    CHECK_THAT(rep.inertia[0].action, Contains("repaired"));
    CHECK_THAT(rep.warnings.back(), Contains("link 'l1'") && Contains("repaired"));
    const RigidInertia<S>& before = kept.inertia(1);
    const RigidInertia<S>& after = m.inertia(1);
    CHECK(after.mass == before.mass);
    CHECK(relErr(after.com(), before.com()) < 1e-15);
    CHECK(inertiaViolation(after).empty());
    // independent: the eigen-decomposition of Ī as written; the repaired Ī is diagonal in the same axes, its moments
    // the Euclidean projection of the written ones onto the triangle cone (Dykstra)
    const Matrix3<S> Ib = before.inertiaAboutCom(), Ia = after.inertiaAboutCom();
    const Eigen::SelfAdjointEigenSolver<Matrix3<S>> es(Ib);
    const Matrix3<S> D = es.eigenvectors().transpose() * Ia * es.eigenvectors();
    CHECK(relErr(Matrix3<S>(D.diagonal().asDiagonal()), D) < 1e-12);
    const Vector3<S> expected = dykstra(es.eigenvalues());
    CHECK(relErr(D.diagonal(), expected) < 1e-9);
    // nearest: no random consistent inertia with these axes or others is closer (Frobenius)
    std::mt19937 rng(7);
    std::uniform_real_distribution<S> U(-1, 1);
    const S d_best = (Ia - Ib).norm();
    for (int k = 0; k < 2000; ++k) {
      const Matrix3<S> R = Eigen::Quaternion<S>(U(rng), U(rng), U(rng), U(rng)).normalized().toRotationMatrix();
      Vector3<S> l = (expected + 0.3 * Vector3<S>(U(rng), U(rng), U(rng))).cwiseAbs();
      if (l[0] + l[1] < l[2] || l[0] + l[2] < l[1] || l[1] + l[2] < l[0]) continue;
      const Matrix3<S> Rm = k % 2 ? Matrix3<S>(es.eigenvectors()) : Matrix3<S>(es.eigenvectors() * R);
      CHECK((Rm * l.asDiagonal() * Rm.transpose() - Ib).norm() >= d_best * (1 - 1e-12));
    }
  }
  // the first case by hand: principal moments (0.1, 0.1, 1), 0.8 short of the triangle inequality → 0.8 / 3 moved
  // from the largest to each of the others; the other half-spaces inactive
  const Model<S> m = load(oneJoint(inertial("1", "0 0 0", "0 0 0", {0.1, 0.1, 1})), policy(InertiaPolicy::Repair));
  const S t = 0.8 / 3;
  CHECK(relErr(m.inertia(1).I, Matrix3<S>(Vector3<S>(0.1 + t, 0.1 + t, 1 - t).asDiagonal())) < 1e-15);
  // (-1, 2, 3) → (0, 2.5, 2.5): two constraints active
  const Model<S> m2 = load(oneJoint(inertial("1", "0 0 0", "0 0 0", {-1, 2, 3})), policy(InertiaPolicy::Repair));
  CHECK(relErr(m2.inertia(1).I, Matrix3<S>(Vector3<S>(0, 2.5, 2.5).asDiagonal())) < 1e-15);
}

TEST_CASE("an explicit zero mass is a massless link; with rotational inertia, the policy decides", "[urdf][inertia]") {
  // mass 0 and no inertia: the same model as no <inertial>, no warning
  unidyn::urdf::LoadReport rep;
  const std::string zero = inertial("0", "0 0 0.1", "0 0 0", Vector3<S>::Zero());
  const std::string two = robot(link("base") + link("mid", zero) + link("l2"),
                                joint("j1", "revolute", "base", "mid") +
                                    joint("j2", "revolute", "mid", "l2", "<axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"));
  const Model<S> m = load(two, policy(InertiaPolicy::Reject), &rep);
  CHECK(m.inertia(1).mass == 0.0);
  CHECK(m.inertia(1).I.isZero(0.0));
  CHECK(rep.warnings.empty());
  // Bolt's FL_FOOT: mass 0 with rotational inertia. keep: as written (as Pinocchio); repair: massless; reject: error
  const std::string foot = inertial("0.00000000", "0 0 0.00035767", "0 0 0", {0.00000057, 0.00000084, 0.00000053});
  const std::string bolt = robot(link("base") + link("mid", foot) + link("l2"),
                                 joint("j1", "revolute", "base", "mid") +
                                     joint("j2", "revolute", "mid", "l2", "<axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"));
  const Model<S> kept = load(bolt, {}, &rep);
  CHECK(kept.inertia(1).mass == 0.0);
  CHECK(kept.inertia(1).I(1, 1) == 0.00000084);
  REQUIRE(rep.inertia.size() == 1);
  CHECK_THAT(rep.warnings[0], Contains("link 'mid'") && Contains("mass 0"));
  const Model<S> repaired = load(bolt, policy(InertiaPolicy::Repair), &rep);
  CHECK(repaired.inertia(1).I.isZero(0.0));
  CHECK_THAT(rep.warnings[0], Contains("link 'mid'") && Contains("massless"));
  CHECK_THROWS_WITH(load(bolt, policy(InertiaPolicy::Reject)), Contains("link 'mid'") && Contains("mass 0"));
}

TEST_CASE("rounding-level violations are not violations: tests relative to the inertia's trace", "[urdf][inertia]") {
  // iCub's l_ankle_2: a point mass off the origin whose written inertia is rounding (ixz = 1.35525e-20): principal
  // moments (-1.4e-20, 0, 1.4e-20) against tr I = 2 m |c|^2 = 1.7e-3
  unidyn::urdf::LoadReport rep;
  const std::string icub = "<inertial><mass value=\"0.2675\"/><origin xyz=\"0.008 0 0.0553\" rpy=\"0 -0 0\"/>"
                           "<inertia ixx=\"0\" ixy=\"0\" ixz=\"1.35525e-20\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial>";
  const std::string xml = robot(link("base") + link("l1") + link("ankle", icub),
                                joint("j1", "revolute", "base", "l1") + joint("jf", "fixed", "l1", "ankle", "", "<origin xyz=\"0.3 0.1 0\" rpy=\"0.3 0.2 0.1\"/>"));
  CHECK_NOTHROW(load(xml, policy(InertiaPolicy::Reject), &rep));
  CHECK(rep.warnings.empty());
  // while a small body's real violation, far above rounding at its own scale, still counts
  CHECK_THROWS_WITH(load(oneJoint(inertial("1", "0 0 0", "0 0 0", {1e-6, 1e-6, 2.1e-6})), policy(InertiaPolicy::Reject)),
                    Contains("triangle inequality"));
}

TEST_CASE("a joint that moves no inertia: an error under keep naming it and repair; repair bounds its body", "[urdf][inertia]") {
  const std::string xml = robot(link("base") + link("finger", ""), joint("j1", "revolute", "base", "finger"));
  CHECK_THROWS_WITH(load(xml), Contains("test.urdf") && Contains("joint 'j1' (body 'finger')") && Contains("no inertia") &&
                                   Contains("'repair'"));
  CHECK_THROWS_WITH(load(xml, policy(InertiaPolicy::Reject)), Contains("joint 'j1'"));
  unidyn::urdf::LoadOptions opt = policy(InertiaPolicy::Repair);
  unidyn::urdf::LoadReport rep;
  const Model<S> m = load(xml, opt, &rep);
  CHECK(m.inertia(1).mass == opt.bound_mass);
  CHECK(relErr(m.inertia(1).I, Matrix3<S>(opt.bound_inertia * Matrix3<S>::Identity())) < 1e-15);
  CHECK(jointsMovingNoInertia(m, neutral(m)).empty());
  REQUIRE(rep.inertia.size() == 1);
  CHECK(rep.inertia[0].joint == "j1");
  CHECK(rep.inertia[0].body == "finger");
  CHECK_THAT(rep.warnings.back(), Contains("joint 'j1'") && Contains("bounded"));
  // the bounds are the caller's; a point mass on the axis keeps its mass and gains the rotational bound
  opt.bound_mass = 0.5;
  opt.bound_inertia = 1e-3;
  CHECK(load(xml, opt).inertia(1).mass == 0.5);
  const Model<S> p = load(oneJoint(inertial("2", "0 0 0", "0 0 0", Vector3<S>::Zero())), opt);
  CHECK(p.inertia(1).mass == 2.0);
  CHECK(relErr(p.inertia(1).I, Matrix3<S>(1e-3 * Matrix3<S>::Identity())) < 1e-15);
}
