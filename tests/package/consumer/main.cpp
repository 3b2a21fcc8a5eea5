// A consumer of the installed unidyn package. Exit status 0 only if every check passes:
//  - unidyn: a planar 2-link arm on a fixed base, whose end-effector position and Jacobian are known in
//    closed form (link lengths l1 from the URDF below, l2 = 0.3);
//  - component urdf: urdfdom parses a small URDF string (and supplies l1);
//  - component cvode: a SUNDIALS 6 context, a serial N_Vector and a CVODE solver are created and freed.
#include <cmath>
#include <cstdio>
#include <string>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <urdf_parser/urdf_parser.h>

#include "unidyn/unidyn.hpp"

static_assert(UNIDYN_VERSION_MAJOR == UNIDYN_PACKAGE_VERSION_MAJOR && UNIDYN_VERSION_MINOR == UNIDYN_PACKAGE_VERSION_MINOR,
              "the installed headers and the package version file disagree");

namespace {

int failures = 0;

void check(bool ok, const char* what) {
  std::printf("%s %s\n", ok ? "ok  " : "FAIL", what);
  if (!ok) ++failures;
}

bool near(double a, double b, double tol = 1e-12) { return std::abs(a - b) <= tol; }

const char* const kUrdf = R"(<?xml version="1.0"?>
<robot name="planar_arm">
  <link name="base"/>
  <link name="link1"/>
  <link name="link2"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
</robot>
)";

// urdfdom: parse the arm; returns the length of link 1 (joint2's offset), or NaN on failure.
double urdfLink1Length() {
  const urdf::ModelInterfaceSharedPtr robot = urdf::parseURDF(kUrdf);
  check(robot != nullptr, "urdf::parseURDF parses the URDF string");
  if (!robot) return std::nan("");
  check(robot->getName() == "planar_arm", "URDF robot name");
  check(robot->links_.size() == 3 && robot->joints_.size() == 2, "URDF has 3 links and 2 joints");
  const urdf::JointConstSharedPtr j2 = robot->getJoint("joint2");
  check(j2 != nullptr && j2->type == urdf::Joint::REVOLUTE && j2->axis.z == 1.0, "URDF joint2 is revolute about z");
  return j2 ? j2->parent_to_joint_origin_transform.position.x : std::nan("");
}

// SUNDIALS 6 / CVODE: context, serial vector, solver memory.
void checkSundials() {
  SUNContext ctx = nullptr;
  check(SUNContext_Create(nullptr, &ctx) == 0 && ctx != nullptr, "SUNContext_Create");
  if (!ctx) return;
  N_Vector y = N_VNew_Serial(3, ctx);
  check(y != nullptr, "N_VNew_Serial(3, ctx)");
  if (y) {
    N_VConst(2.0, y);
    check(N_VGetLength(y) == 3 && near(N_VDotProd(y, y), 12.0), "N_Vector length and dot product");
    N_VDestroy(y);
  }
  void* cvode = CVodeCreate(CV_BDF, ctx);
  check(cvode != nullptr, "CVodeCreate(CV_BDF, ctx)");
  CVodeFree(&cvode);
  check(SUNContext_Free(&ctx) == 0 && ctx == nullptr, "SUNContext_Free");
}

}  // namespace

int main() {
  using namespace unidyn;
  using S = double;
  std::printf("unidyn %d.%d.%d consumer\n", UNIDYN_VERSION_MAJOR, UNIDYN_VERSION_MINOR, UNIDYN_VERSION_PATCH);

  const double l1 = urdfLink1Length();
  check(near(l1, 0.5), "URDF joint2 origin x = 0.5");
  checkSundials();
  if (failures) return 1;

  // planar arm: joint1 at the base origin, joint2 l1 along link 1's x, the tool l2 along link 2's x
  const double l2 = 0.3;
  const RigidInertia<S> inertia = RigidInertia<S>::fromMassComInertia(1.0, Vector3<S>(0.1, 0.0, 0.0),
                                                                      Matrix3<S>::Identity() * 0.01);
  ModelBuilder<S> b;
  b.setBase("base", inertia, BaseMode::Fixed);
  b.addBody("link1", "base", "joint1", Joint<S>::revolute(Vector3<S>::UnitZ()), Transform<S>::Identity(), inertia);
  b.addBody("link2", "link1", "joint2", Joint<S>::revolute(Vector3<S>::UnitZ()),
            Transform<S>::translation(Vector3<S>(l1, 0.0, 0.0)), inertia);
  b.addFrame("tool", "link2", Transform<S>::translation(Vector3<S>(l2, 0.0, 0.0)), /*end_effector=*/true);
  const Model<S> model = b.build();
  check(model.nq() == 2 && model.nv() == 2 && model.baseDofs() == 0, "model: nq = nv = 2, fixed base");
  Data<S> data(model);

  const double q1 = 0.3, q2 = -0.7;
  VectorX<S> q(2), v(2);
  q << q1, q2;
  v << 0.4, -1.1;
  forwardKinematics(model, data, q, v);
  updateFramePlacements(model, data);
  const Index tool = model.frameId("tool");

  // p = (l1 c1 + l2 c12, l1 s1 + l2 s12, 0)
  const double c1 = std::cos(q1), s1 = std::sin(q1), c12 = std::cos(q1 + q2), s12 = std::sin(q1 + q2);
  const Vector3<S> p_expected(l1 * c1 + l2 * c12, l1 * s1 + l2 * s12, 0.0);
  const Vector3<S> p = data.X_world_frame[tool].position();
  std::printf("tool position: %.12f %.12f %.12f (expected %.12f %.12f %.12f)\n", p.x(), p.y(), p.z(), p_expected.x(),
              p_expected.y(), p_expected.z());
  check((p - p_expected).norm() < 1e-12, "forward kinematics: tool position");
  const double yaw = std::atan2(data.X_world_frame[tool].rotationMatrix()(1, 0), data.X_world_frame[tool].rotationMatrix()(0, 0));
  check(near(yaw, q1 + q2), "forward kinematics: tool orientation q1 + q2 about z");

  // world-aligned Jacobian, angular rows first: w = (0, 0, 1 1), linear = d p / d q
  Matrix6X<S> J(6, model.nv());
  frameJacobian(model, data, tool, ReferenceFrame::WorldAligned, J);
  Matrix6X<S> J_expected = Matrix6X<S>::Zero(6, 2);
  J_expected(2, 0) = 1.0;
  J_expected(2, 1) = 1.0;
  J_expected(3, 0) = -(l1 * s1 + l2 * s12);
  J_expected(3, 1) = -l2 * s12;
  J_expected(4, 0) = l1 * c1 + l2 * c12;
  J_expected(4, 1) = l2 * c12;
  check((J - J_expected).norm() < 1e-12, "frameJacobian (world-aligned) matches the closed form");
  const Motion<S> V = frameVelocity(model, data, tool, ReferenceFrame::WorldAligned);
  check((V.data - J * v).norm() < 1e-12, "frame twist = J v");

  if (failures) {
    std::printf("%d check(s) failed\n", failures);
    return 1;
  }
  std::printf("all checks passed\n");
  return 0;
}
