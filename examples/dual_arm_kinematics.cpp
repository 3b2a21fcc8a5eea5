// A dual-arm space robot on a free-floating base: build it, move it, print its kinematics.
//   build/examples/dual_arm_kinematics
#include <cstdio>
#include <random>

#include "unidyn/unidyn.hpp"

using namespace unidyn;
using S = double;

namespace {

// Two 6-DoF arms (alternating z / y axes) mounted on opposite faces of a 1 m cube base.
Model<S> dualArmSpaceRobot() {
  ModelBuilder<S> b;
  b.setBase("base", RigidInertia<S>::fromMassComInertia(500.0, Vector3<S>::Zero(), Matrix3<S>::Identity() * 83.3),
            BaseMode::FreeFloating);
  for (int arm = 0; arm < 2; ++arm) {
    const std::string a = arm == 0 ? "left" : "right";
    std::string parent = "base";
    for (int k = 1; k <= 6; ++k) {
      const std::string link = a + "_link" + std::to_string(k);
      const Vector3<S> axis = k % 2 ? Vector3<S>::UnitZ() : Vector3<S>::UnitY();
      const Transform<S> X_T = k == 1 ? Transform<S>::translation(Vector3<S>(0.0, arm == 0 ? 0.5 : -0.5, 0.5))
                                      : Transform<S>::translation(Vector3<S>(0.0, 0.0, 0.4));
      Matrix3<S> I;
      I << 0.12, 0.001, 0.0, 0.001, 0.11, 0.002, 0.0, 0.002, 0.02;
      b.addBody(link, parent, a + "_joint" + std::to_string(k), Joint<S>::revolute(axis), X_T,
                RigidInertia<S>::fromMassComInertia(8.0 - k, Vector3<S>(0.0, 0.01, 0.2), I));
      parent = link;
    }
    b.addFrame(a + "_tool", parent, Transform<S>::translation(Vector3<S>(0.0, 0.0, 0.15)), /*end_effector=*/true);
  }
  return b.build();
}

void print(const char* name, const Eigen::Ref<const MatrixX<S>>& m) {
  std::printf("%s (%ld x %ld)\n", name, static_cast<long>(m.rows()), static_cast<long>(m.cols()));
  for (Index r = 0; r < m.rows(); ++r) {
    std::printf("  ");
    for (Index c = 0; c < m.cols(); ++c) std::printf("%9.4f", m(r, c));
    std::printf("\n");
  }
}

}  // namespace

int main() {
  const Model<S> model = dualArmSpaceRobot();
  Data<S> data(model);
  std::printf("dual-arm space robot: %ld bodies, nq = %ld, nv = %ld, base %s, mass %.1f kg, gravity off\n",
              static_cast<long>(model.bodies()), static_cast<long>(model.nq()), static_cast<long>(model.nv()),
              toString(model.baseMode()), model.totalMass());

  std::mt19937 rng(7);
  VectorX<S> q = randomConfiguration(model, rng);
  q.head<3>().setZero();  // base at the world origin, random attitude
  VectorX<S> v = VectorX<S>::LinSpaced(model.nv(), -0.3, 0.3);

  forwardKinematics(model, data, q, v);
  updateFramePlacements(model, data);
  endEffectorJacobians(model, data, ReferenceFrame::WorldAligned);
  centerOfMass(model, data);

  std::printf("\ncentre of mass (world): %.6f %.6f %.6f\n", data.com.x(), data.com.y(), data.com.z());
  for (Index f : model.endEffectors()) {
    const Transform<S>& X = data.X_world_frame[f];
    std::printf("\n%s position (world): %.6f %.6f %.6f\n", model.frame(f).name.c_str(), X.r.x(), X.r.y(), X.r.z());
    print("rotation (world from frame)", X.rotationMatrix());
  }
  const Index db = model.baseDofs();
  print("\nbase Jacobian Jb (world-aligned, both end-effectors stacked)", baseJacobian(data.J_ee, db));
  print("\nlink Jacobian Jq (world-aligned)", linkJacobian(data.J_ee, db));
  print("\nend-effector twists Ve = Jb Vb + Jq q_dot (angular first)", data.V_ee.transpose());
  print("\ndrift Jdot q_dot", data.drift_ee.transpose());
  return 0;
}
