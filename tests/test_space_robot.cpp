// The space robot family (models/space_robot.hpp): the documented properties, and the committed URDF files in
// models/, which must load back to the identical model and be exactly what toUrdf writes today.
#include <catch2/catch.hpp>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "support/random_model.hpp"
#include "unidyn/io/urdf.hpp"
#include "unidyn/io/urdf_writer.hpp"
#include "unidyn/models/space_robot.hpp"

using namespace unidyn;
using Catch::Matchers::Contains;
using S = double;
using test::relErr;

namespace {

Model<S> robot(int arms, BaseMode base = BaseMode::FreeFloating) {
  models::SpaceRobotOptions opt;
  opt.arms = arms;
  opt.base = base;
  return models::spaceRobot<S>(opt);
}

std::string modelPath(int arms) { return std::string(UNIDYN_SOURCE_DIR) + "/models/" + models::spaceRobotName(arms) + ".urdf"; }

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in.good());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// limits are ±∞ or finite: equal if both are the same infinity, or relatively close
bool sameLimit(double a, double b, double tol) {
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::abs(a - b) <= tol * std::max(1.0, std::abs(b));
}

// a == b field by field, body by body in index order (the space robot's names sort in body order)
void expectSameModel(const Model<S>& a, const Model<S>& b, double tol) {
  REQUIRE(a.bodies() == b.bodies());
  REQUIRE(a.nq() == b.nq());
  REQUIRE(a.nv() == b.nv());
  CHECK(a.baseMode() == b.baseMode());
  for (Index i = 0; i < a.bodies(); ++i) {
    INFO("body " << i << " '" << b.bodyName(i) << "'");
    CHECK(a.bodyName(i) == b.bodyName(i));
    CHECK(a.jointName(i) == b.jointName(i));
    CHECK(a.parent(i) == b.parent(i));
    CHECK(a.qIndex(i) == b.qIndex(i));
    CHECK(a.vIndex(i) == b.vIndex(i));
    const Joint<S>&ja = a.joint(i), &jb = b.joint(i);
    CHECK(ja.type == jb.type);
    CHECK(ja.nq == jb.nq);
    CHECK(ja.nv == jb.nv);
    CHECK(relErr(ja.axis, jb.axis) <= tol);
    CHECK(relErr(ja.Phi, jb.Phi) <= tol);
    CHECK(relErr(a.jointPlacement(i).E, b.jointPlacement(i).E) <= tol);
    CHECK(relErr(a.jointPlacement(i).r, b.jointPlacement(i).r) <= tol);
    CHECK(std::abs(a.inertia(i).mass - b.inertia(i).mass) <= tol * b.inertia(i).mass);
    CHECK(relErr(a.inertia(i).h, b.inertia(i).h) <= tol);
    CHECK(relErr(a.inertia(i).I, b.inertia(i).I) <= tol);
  }
  for (Index k = 0; k < a.nq(); ++k) {
    INFO("q index " << k);
    CHECK(sameLimit(a.lowerLimits()[k], b.lowerLimits()[k], tol));
    CHECK(sameLimit(a.upperLimits()[k], b.upperLimits()[k], tol));
  }
  for (Index k = 0; k < a.nv(); ++k) {
    INFO("v index " << k);
    CHECK(sameLimit(a.velocityLimits()[k], b.velocityLimits()[k], tol));
    CHECK(sameLimit(a.effortLimits()[k], b.effortLimits()[k], tol));
    CHECK(a.forceLaw(k) == b.forceLaw(k));
  }
  REQUIRE(a.frames() == b.frames());
  for (Index f = 0; f < a.frames(); ++f) {
    INFO("frame '" << b.frame(f).name << "'");
    CHECK(a.frame(f).name == b.frame(f).name);
    CHECK(a.frame(f).body == b.frame(f).body);
    CHECK(relErr(a.frame(f).placement.E, b.frame(f).placement.E) <= tol);
    CHECK(relErr(a.frame(f).placement.r, b.frame(f).placement.r) <= tol);
  }
  CHECK(a.gravity() == b.gravity());
  CHECK(std::abs(a.totalMass() - b.totalMass()) <= tol * b.totalMass());
}

}  // namespace

TEST_CASE("space robot: names, sizes, masses, axes, limits", "[space_robot]") {
  CHECK(models::spaceRobotName(1) == "space_robot_1arm");
  CHECK(models::spaceRobotName(2) == "space_robot_2arms");
  CHECK(models::spaceRobotName(8) == "space_robot_8arms");
  for (int m = 1; m <= 8; ++m) {
    INFO(m << " arms");
    const Model<S> r = robot(m);
    CHECK(r.bodies() == 1 + 7 * m);
    CHECK(r.nq() == 7 + 7 * m);
    CHECK(r.nv() == 6 + 7 * m);
    CHECK(r.baseMode() == BaseMode::FreeFloating);
    CHECK(r.gravity() == Vector3<S>::Zero());
    CHECK(r.totalMass() == Approx(500.0 + 60.0 * m).epsilon(1e-14));
    CHECK(r.bodyName(0) == "base");
    CHECK(r.jointName(0) == "root_joint");
    CHECK(r.joint(0).type == JointType::Free);
    CHECK(r.inertia(0).mass == 500.0);
    CHECK(relErr(r.inertia(0).I, Matrix3<S>(Matrix3<S>::Identity() * (500.0 * 2.0 / 12.0))) < 1e-15);
    CHECK(r.inertia(0).h == Vector3<S>::Zero());
    REQUIRE(r.endEffectors().size() == size_t(m));
    for (int i = 1; i <= m; ++i) {
      const std::string arm = "arm" + std::to_string(i) + "_";
      const Frame<S>& ee = r.frame(r.endEffectors()[i - 1]);
      CHECK(ee.name == arm + "ee");
      CHECK(r.bodyName(ee.body) == arm + "link7");
      CHECK(ee.placement.E == Matrix3<S>::Identity());
      CHECK(ee.placement.r == Vector3<S>(0, 0, 0.1));
      double arm_mass = 0.0, prev_mass = std::numeric_limits<double>::infinity();
      for (int k = 1; k <= 7; ++k) {
        const Index b = r.bodyId(arm + "link" + std::to_string(k));
        INFO(r.bodyName(b));
        CHECK(b == 1 + 7 * (i - 1) + (k - 1));  // depth first, arm by arm
        CHECK(r.jointName(b) == arm + "joint" + std::to_string(k));
        CHECK(r.bodyName(r.parent(b)) == (k == 1 ? std::string("base") : arm + "link" + std::to_string(k - 1)));
        CHECK(r.joint(b).type == JointType::Revolute);
        CHECK(r.joint(b).axis == (k % 2 ? Vector3<S>::UnitZ() : Vector3<S>::UnitY()));  // z, y, z, y, z, y, z
        const RigidInertia<S>& M = r.inertia(b);
        CHECK(M.mass < prev_mass);  // decreasing toward the tip
        CHECK(M.mass >= 4.0);
        CHECK(M.mass <= 12.0);
        prev_mass = M.mass;
        arm_mass += M.mass;
        const Matrix3<S> Ic = M.inertiaAboutCom();
        CHECK(Ic(0, 1) != 0.0);  // full, non-diagonal
        CHECK(Ic(0, 2) != 0.0);
        CHECK(Ic(1, 2) != 0.0);
        CHECK(M.com().head<2>().norm() > 0.0);  // COM off the link axis
        if (k > 1) {
          const double L = r.jointPlacement(b).r.z();
          CHECK(L >= 0.3);
          CHECK(L <= 0.5);
        }
        // finite limits, symmetric, within ±π
        const double lo = r.lowerLimits()[r.qIndex(b)], hi = r.upperLimits()[r.qIndex(b)];
        CHECK(lo == -hi);
        CHECK(hi > 0.0);
        CHECK(hi < M_PI);
        CHECK(std::isfinite(r.velocityLimits()[r.vIndex(b)]));
        CHECK(std::isfinite(r.effortLimits()[r.vIndex(b)]));
        CHECK(r.isActive(r.vIndex(b)));
      }
      CHECK(arm_mass == Approx(60.0).epsilon(1e-15));
    }
    for (Index b = 0; b < r.bodies(); ++b) {
      INFO(r.bodyName(b));
      CHECK_NOTHROW(validate::inertia(r.inertia(b), r.bodyName(b)));  // strict: positive definite, triangle inequality
    }
  }
}

TEST_CASE("space robot: the arms point outward from distinct mount points", "[space_robot]") {
  const Model<S> r = robot(8);
  Data<S> data(r);
  forwardKinematics(r, data, neutral(r));  // base at the origin, axes aligned with the world
  updateFramePlacements(r, data);
  std::vector<Vector3<S>> mounts;
  std::set<int> faces;
  for (int i = 1; i <= 8; ++i) {
    const std::string arm = "arm" + std::to_string(i) + "_";
    INFO(arm);
    const Transform<S>& X1 = data.X_world[r.bodyId(arm + "link1")];
    const Vector3<S> p = X1.r, n = X1.rotationMatrix().col(2);  // mount point, joint 1's z axis
    // on a face: one coordinate ±0.5, the others inside; the normal is that face's
    Index axis;
    CHECK(p.cwiseAbs().maxCoeff(&axis) == 0.5);
    for (int c = 0; c < 3; ++c)
      if (c != axis) CHECK(std::abs(p[c]) < 0.5);
    CHECK(n == Vector3<S>::Unit(axis) * (p[axis] > 0 ? 1.0 : -1.0));
    faces.insert(int(axis) * 2 + (p[axis] > 0));
    for (const Vector3<S>& q : mounts) CHECK((q - p).norm() > 0.3);
    mounts.push_back(p);
    // every later joint and the end-effector straight out along the normal; the end-effector 2.4 m out
    for (int k = 2; k <= 7; ++k) {
      const Vector3<S> d = data.X_world[r.bodyId(arm + "link" + std::to_string(k))].r - p;
      CHECK((d - d.dot(n) * n).norm() < 1e-15);
      CHECK(d.dot(n) > 0.29);
    }
    const Vector3<S> ee = data.X_world_frame[r.frameId(arm + "ee")].r;
    CHECK(relErr(ee, Vector3<S>(p + 2.4 * n)) < 1e-15);
    CHECK(ee.cwiseAbs().maxCoeff() > 0.5);  // outside the cube
  }
  CHECK(faces.size() == 6);  // all faces used
}

TEST_CASE("space robot: base modes, gravity, options checked, other scalars", "[space_robot]") {
  const Model<S> fixed = robot(2, BaseMode::Fixed);
  CHECK(fixed.nq() == 14);
  CHECK(fixed.nv() == 14);
  CHECK(fixed.joint(0).type == JointType::Fixed);
  const Model<S> mobile = robot(4, BaseMode::Mobile);
  CHECK(mobile.joint(0).type == JointType::Planar);
  CHECK(mobile.nv() == 3 + 28);
  const Model<S> flying = robot(1, BaseMode::FreeFlying);
  CHECK(flying.forceLaw(0) == ForceLaw::Prescribed);

  models::SpaceRobotOptions opt;
  opt.arms = 2;
  opt.base = BaseMode::Flexible;
  opt.base_stiffness = Matrix6<S>::Identity() * 1e3;
  opt.base_damping = Matrix6<S>::Identity() * 10.0;
  opt.gravity = Vector3<S>(0, 0, -9.81);
  const Model<S> flex = models::spaceRobot<S>(opt);
  CHECK(flex.baseStiffness() == opt.base_stiffness);
  CHECK(flex.baseDamping() == opt.base_damping);
  CHECK(flex.forceLaw(0) == ForceLaw::SpringDamper);
  CHECK(flex.gravity() == opt.gravity);

  opt.base = BaseMode::FreeFloating;
  CHECK_THROWS_AS(models::spaceRobot<S>(opt), ModelError);
  CHECK_THROWS_WITH(models::spaceRobot<S>(opt), Contains("flexible"));
  for (int bad : {0, 9, -1}) {
    models::SpaceRobotOptions o;
    o.arms = bad;
    CHECK_THROWS_AS(models::spaceRobot<S>(o), ModelError);
    CHECK_THROWS_WITH(models::spaceRobot<S>(o), Contains("1 to 8") && Contains(std::to_string(bad)));
  }

  // templated on the scalar: the same numbers in long double
  const Model<long double> rl = models::spaceRobot<long double>({});
  const Model<S> rd = robot(2);
  REQUIRE(rl.bodies() == rd.bodies());
  for (Index i = 0; i < rd.bodies(); ++i) {
    CHECK(relErr(rl.inertia(i).I.cast<double>(), rd.inertia(i).I) < 1e-15);
    CHECK(relErr(rl.jointPlacement(i).toMatrix().cast<double>(), rd.jointPlacement(i).toMatrix()) < 1e-15);
  }
}

TEST_CASE("space robot URDF files: load back to the same model, and are what toUrdf writes", "[space_robot][urdf]") {
  for (int m : {1, 2, 4, 8}) {
    const std::string path = modelPath(m);
    INFO(path);
    const std::string committed = readFile(path);
    // byte-identical to the writer's output now: regenerate with examples/make_space_robot_urdfs if this fails
    CHECK(committed == unidyn::urdf::toUrdf(robot(m), models::spaceRobotName(m)));
    CHECK_THAT(committed, Contains("<robot name=\"" + models::spaceRobotName(m) + "\">"));
    for (BaseMode mode : {BaseMode::FreeFloating, BaseMode::Fixed, BaseMode::FreeFlying, BaseMode::Mobile}) {
      INFO(toString(mode));
      unidyn::urdf::LoadOptions opt;
      opt.base = mode;
      unidyn::urdf::LoadReport report;
      const Model<S> loaded = unidyn::urdf::loadModel(path, opt, &report);
      CHECK(report.warnings.empty());
      CHECK(report.merged_links.size() == size_t(m));  // the end-effector frames
      // everything but the end-effector flags, which URDF cannot carry (the frames themselves are compared)
      expectSameModel(loaded, robot(m, mode), 1e-12);
    }
  }
}
