// Cross-check of unidyn's closed-chain forward dynamics (cooperative/forward_dynamics.hpp: a robot whose grasp
// frames rigidly hold a free object) against Pinocchio 4.1's constraintDynamics (header-only, our flags), on
//   (a) the 2-arm space robot (unidyn::models::spaceRobot({2})), free-floating and fixed base, grasping arm1_ee and
//       arm2_ee, an object of 20 kg, COM at its origin, inertia 0.5 I about it;
//   (b) Baxter from example-robot-data (our URDF loader, unidyn::urdf), fixed and free-floating base, grasping its
//       left_gripper and right_gripper frames, the same object;
// each with gravity zero and (0, 0, −9.81).
//
// The Pinocchio model: the robot's mirror (support/pinocchio/mirror.hpp), the object appended as a second
// free-flyer joint under the universe carrying Inertia(mass, com, inertia about the com), and per grasp one
//   RigidConstraintModel(CONTACT_6D, joint1 = the arm frame's parent joint, placement1 = the frame's placement in
//                        it, joint2 = the object's free-flyer, placement2 = Grasp::placement⁻¹ (the arm frame's pose
//                        in the object frame), LOCAL),
// solved by constraintDynamics with ProximalSettings(accuracy 1e-13, mu 1e-12, 100 iterations) (not lcaba).
// The object's Pinocchio state is the one unidyn derives through grasp 0: q = (X.r, quaternion of
// X.rotationMatrix()) with X = CooperativeSystem::objectPlacement(data, 0) (world → object), v = objectTwist(data, 0)
// linear first (the body twist); τ of the object zero.
// Compared, to 1e-8 relative (max |ours − Pinocchio| / max(1, max |Pinocchio|)):
//   q̈ of the robot's joints       Pinocchio's ddq through the mirror's velocity mapping
//   base acceleration (free base) the same, the free joint's halves swapped (derivative of the LOCAL twist)
//   V̇o                            Pinocchio's ddq of the object's free-flyer (derivative of its LOCAL twist),
//                                 [a_lin; a_ang] → [a_ang; a_lin]
//   fe                            −λ: Pinocchio's lambda_c is the wrench on the arm tip in frame c1 (LOCAL,
//                                 linear first); fe is the wrench the arm frame exerts on the object, its own axes,
//                                 moment first
// at kClosedSamples closed states per system: random q, τ and grasp 0's placement; grasp 1's placement chosen so
// that its loop is closed at q (placement_1 = X_world→object · X_world→frame1⁻¹) and v projected onto the null space
// of the velocity constraint (J_1 − W_1 placement_0 J_0) v = 0, so both loops are closed in pose and velocity.
// Where a loop is not closed the two formulations differ by design: unidyn imposes V̇e = W V̇o with the constant
// grasp matrix W (rigid grasps in body coordinates), Pinocchio the derivative of its relative twist in c1, with the
// actual c1Mc2 and the term (velocity error) × (c1Xc2 v2). kOpenSamples states with random placements and v
// measure that difference; it is printed, not checked.
// The largest disagreement per system and overall is printed.
// Baxter's test case exists where the build has unidyn::urdf and example-robot-data (else a skipped notice); with
// it, one more case checks that the process holds one urdfdom (Debian's: header-only Pinocchio brings none) and one
// console_bridge.

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/constrained-dynamics.hpp>

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "compare.hpp"
#include "support/pinocchio/mirror.hpp"
#include "unidyn/algorithm/cooperative.hpp"
#include "unidyn/algorithm/jacobian.hpp"
#include "unidyn/models/space_robot.hpp"
#ifdef UNIDYN_PIN_ROBOTS
#include <link.h>

#include "unidyn/io/urdf.hpp"
#endif

namespace {

using namespace unidyn::test::cross_check;
using unidyn::pin::fromPinV;
using unidyn::pin::toSE3;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using UTransform = unidyn::Transform<double>;
using UGrasp = unidyn::Grasp<double>;
using USystem = unidyn::CooperativeSystem<double>;

constexpr double kTol = 1e-8;
constexpr int kClosedSamples = 20;
constexpr int kOpenSamples = 5;
const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);

unidyn::RigidObject<double> theObject() {
  unidyn::RigidObject<double> o;
  o.mass = 20.0;
  o.com.setZero();
  o.inertia = 0.5 * Eigen::Matrix3d::Identity();
  return o;
}

// The robot's mirror with the object as a second free-flyer under the universe.
struct PinSystem {
  Mirror mir;
  pinocchio::JointIndex object = 0;
  PinSystem(const UModel& um, const unidyn::RigidObject<double>& obj) : mir(unidyn::pin::mirror(um)) {
    object = mir.model.addJoint(0, pinocchio::JointModelFreeFlyer(), pinocchio::SE3::Identity(), "object_joint");
    mir.model.appendBodyToJoint(object, pinocchio::Inertia(obj.mass, obj.com, obj.inertia), pinocchio::SE3::Identity());
  }
};

struct Tally {
  Errors closed, open;
};

// One state: unidyn's closedChainForwardDynamics against Pinocchio's constraintDynamics, errors into `err`.
void compareState(const USystem& sys, PinSystem& ps, const VectorXd& q, const VectorXd& v, const VectorXd& tau,
                  Errors& err, const std::string& at) {
  const UModel& um = sys.robot();
  const Index nv = um.nv(), m = sys.grasps();
  UData ud(um);
  unidyn::ClosedChainWorkspace<double> ws(sys);
  unidyn::closedChainForwardDynamics(sys, ud, ws, q, v, tau);
  REQUIRE(ws.qdd.allFinite());

  // the object's state through grasp 0
  UData uk(um);
  unidyn::forwardKinematics(um, uk, q, v);
  const UTransform X_o = sys.objectPlacement(uk, 0);
  const unidyn::Motion<double> V_o = sys.objectTwist(uk, 0);

  const pinocchio::Model& pm = ps.mir.model;
  const auto& oj = pm.joints[ps.object];
  VectorXd qp(pm.nq), vp(pm.nv), taup = VectorXd::Zero(pm.nv);
  qp.head(oj.idx_q()) = toPinQ(um, ps.mir, q);
  qp.segment<3>(oj.idx_q()) = X_o.r;
  qp.segment<4>(oj.idx_q() + 3) = Eigen::Quaterniond(X_o.rotationMatrix()).normalized().coeffs();  // x y z w
  vp.head(nv) = toPinV(ps.mir, v);
  vp.segment<3>(oj.idx_v()) = V_o.linear();
  vp.segment<3>(oj.idx_v() + 3) = V_o.angular();
  taup.head(nv) = toPinV(ps.mir, tau);

  std::vector<pinocchio::RigidConstraintModel> models;
  std::vector<pinocchio::RigidConstraintData> datas;
  for (Index e = 0; e < m; ++e) {
    const Index f = sys.frames()[static_cast<size_t>(e)];
    const pinocchio::Frame& pf = pm.frames[ps.mir.frame_id[static_cast<size_t>(f)]];
    models.emplace_back(pinocchio::CONTACT_6D, pm, pf.parentJoint, pf.placement, ps.object,
                        toSE3(sys.grasp(e).placement).inverse(), pinocchio::LOCAL);
  }
  for (const auto& cm : models) datas.emplace_back(cm);
  pinocchio::Data pd(pm);
  pinocchio::initConstraintDynamics(pm, pd, models, datas);
  pinocchio::ProximalSettings settings(1e-13, 1e-12, 100);
  // deprecated in 4.1 ("The API will change towards more flexibility"), still the documented way
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  pinocchio::constraintDynamics(pm, pd, qp, vp, taup, models, datas, settings);
#pragma GCC diagnostic pop
  REQUIRE(pd.ddq.allFinite());

  const VectorXd qdd_pin = fromPinV(ps.mir, pd.ddq.head(nv));
  const Index nb = um.joint(0).type == unidyn::JointType::Free ? 6 : 0;
  if (nb > 0) err.add("base acceleration", ws.qdd.head(nb), qdd_pin.head(nb), at);
  err.add("qdd (joints)", ws.qdd.tail(nv - nb), qdd_pin.tail(nv - nb), at);
  Vector6d Vdot_o_pin;
  Vdot_o_pin << pd.ddq.segment<3>(oj.idx_v() + 3), pd.ddq.segment<3>(oj.idx_v());
  err.add("object acceleration Vdot_o", ws.Vdot_o.data, Vdot_o_pin, at);
  VectorXd fe_pin(6 * m);
  for (Index e = 0; e < m; ++e) {
    fe_pin.segment<3>(6 * e) = -pd.lambda_c.segment<3>(6 * e + 3);
    fe_pin.segment<3>(6 * e + 3) = -pd.lambda_c.segment<3>(6 * e);
  }
  err.add("grasp wrenches fe = -lambda", ws.fe, fe_pin, at);
}

// kClosedSamples closed states (checked) and kOpenSamples open ones (printed) of `um` grasping `frames`.
void compareSystem(const UModel& um, const std::vector<std::string>& frame_names, const std::string& name,
                   unsigned seed, Tally& tally) {
  INFO(name);
  const auto obj = theObject();
  PinSystem ps(um, obj);
  REQUIRE(ps.mir.model.nv == um.nv() + 6);
  std::vector<Index> frames;
  for (const std::string& f : frame_names) frames.push_back(um.frameId(f));
  REQUIRE(frames.size() == 2);
  unidyn::test::RandomTree<double> rnd(seed);
  UData ud(um);
  Errors closed, open;
  MatrixXd J0 = MatrixXd::Zero(6, um.nv()), J1 = MatrixXd::Zero(6, um.nv());
  double worst_closure = 0.0;
  std::cout << name << ": " << describe(um) << "\n";
  for (int s = 0; s < kClosedSamples + kOpenSamples; ++s) {
    const bool is_closed = s < kClosedSamples;
    const std::string at = name + ", sample " + std::to_string(s);
    const VectorXd q = rnd.config(um), tau = rnd.velocity(um);
    VectorXd v = rnd.velocity(um);
    const UTransform P0 = rnd.transform(0.3);
    UTransform P1 = rnd.transform(0.3);
    unidyn::forwardKinematics(um, ud, q);
    if (is_closed) {
      // grasp 1 placed where the object through grasp 0 is: placement_1 · X_world→frame1 = X_world→object
      const auto& f0 = um.frame(frames[0]);
      const auto& f1 = um.frame(frames[1]);
      const UTransform X_wf0 = f0.placement * ud.X_world[f0.body], X_wf1 = f1.placement * ud.X_world[f1.body];
      P1 = (P0 * X_wf0) * X_wf1.inverse();
      // v in the null space of (J_1 − W_1 P_0 J_0), W_1 = P_1⁻¹: both loops closed in velocity
      unidyn::frameJacobian(um, ud, frames[0], unidyn::ReferenceFrame::Local, J0);
      unidyn::frameJacobian(um, ud, frames[1], unidyn::ReferenceFrame::Local, J1);
      const Matrix6d W1P0 = P1.inverse().toMatrix() * P0.toMatrix();
      const MatrixXd C = J1 - W1P0 * J0;
      v -= C.transpose() * (C * C.transpose()).ldlt().solve(C * v);
      worst_closure = std::max(worst_closure, (C * v).cwiseAbs().maxCoeff());
    }
    const USystem sys(um, obj, {UGrasp{frames[0], P0}, UGrasp{frames[1], P1}});
    if (is_closed) {  // the set-up: loop 1 closed in pose and twist
      unidyn::forwardKinematics(um, ud, q, v);
      const UTransform X0 = sys.objectPlacement(ud, 0), X1 = sys.objectPlacement(ud, 1);
      CHECK((X0.toMatrix() - X1.toMatrix()).cwiseAbs().maxCoeff() < 1e-12);
      CHECK((sys.objectTwist(ud, 0).data - sys.objectTwist(ud, 1).data).cwiseAbs().maxCoeff() < 1e-10);
    }
    compareState(sys, ps, q, v, tau, is_closed ? closed : open, at);
  }
  INFO("largest velocity-closure residual " << worst_closure);
  CHECK(worst_closure < 1e-10);
  closed.check(name + ", closed states", kTol, true);
  open.print("  " + name + ", states off the loops (not checked: the formulations differ there by design)");
  tally.closed.merge(closed);
  tally.open.merge(open);
}

const char* gravityTag(bool g) { return g ? ", gravity" : ", no gravity"; }

}  // namespace

TEST_CASE("closed-chain dynamics match Pinocchio's constraintDynamics: 2-arm space robot holding an object",
          "[pinocchio][closed_chain]") {
  Tally tally;
  for (BaseMode mode : {BaseMode::FreeFloating, BaseMode::Fixed})
    for (bool gravity : {false, true}) {
      unidyn::models::SpaceRobotOptions opt;
      opt.arms = 2;
      opt.base = mode;
      if (gravity) opt.gravity = kGravity;
      const UModel um = unidyn::models::spaceRobot<double>(opt);
      compareSystem(um, {"arm1_ee", "arm2_ee"},
                    "space robot 2 arms, " + std::string(unidyn::toString(mode)) + " base" + gravityTag(gravity),
                    900u + (gravity ? 1u : 0u) + (mode == BaseMode::Fixed ? 2u : 0u), tally);
    }
  tally.closed.print("space robot, closed states, overall");
  tally.open.print("space robot, states off the loops, overall (not checked)");
}

#ifdef UNIDYN_PIN_ROBOTS
namespace {
// The loaded shared objects whose name contains `part`.
std::vector<std::string> loaded(const std::string& part) {
  std::vector<std::string> libs;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* out) {
        if (info->dlpi_name && info->dlpi_name[0]) static_cast<std::vector<std::string>*>(out)->push_back(info->dlpi_name);
        return 0;
      },
      &libs);
  std::vector<std::string> hits;
  for (const std::string& l : libs)
    if (l.find(part) != std::string::npos) hits.push_back(l);
  return hits;
}
}  // namespace

// unidyn::urdf links Debian's urdfdom; header-only Pinocchio brings none of its own. The process must hold one
// urdfdom and one console_bridge (which copy of the latter depends on LD_LIBRARY_PATH: tests/pinocchio/CMakeLists.txt).
TEST_CASE("closed-chain cross-check process: one urdfdom, one console_bridge", "[pinocchio][closed_chain][urdf]") {
  const auto urdfdom = loaded("liburdfdom"), bridge = loaded("libconsole_bridge");
  for (const auto& l : urdfdom) std::cout << "loaded: " << l << "\n";
  for (const auto& l : bridge) std::cout << "loaded: " << l << "\n";
  CHECK(urdfdom.size() == 1);
  CHECK(bridge.size() == 1);
}

TEST_CASE("closed-chain dynamics match Pinocchio's constraintDynamics: Baxter holding an object with both grippers",
          "[pinocchio][closed_chain][urdf]") {
  Tally tally;
  for (BaseMode mode : {BaseMode::Fixed, BaseMode::FreeFloating})
    for (bool gravity : {false, true}) {
      unidyn::urdf::LoadOptions opt;
      opt.base = mode;
      if (gravity) opt.gravity = kGravity;
      opt.warning = [](const std::string&) {};  // mimic joints, inconsistent inertias: as the URDF cross-check
      const UModel um = unidyn::urdf::loadModel(std::string(UNIDYN_PIN_ROBOTS) + "/baxter_description/urdf/baxter.urdf", opt);
      compareSystem(um, {"left_gripper", "right_gripper"},
                    "Baxter, " + std::string(unidyn::toString(mode)) + " base" + gravityTag(gravity),
                    950u + (gravity ? 1u : 0u) + (mode == BaseMode::Fixed ? 2u : 0u), tally);
    }
  tally.closed.print("Baxter, closed states, overall");
  tally.open.print("Baxter, states off the loops, overall (not checked)");
}
#else
TEST_CASE("closed-chain dynamics match Pinocchio's constraintDynamics: Baxter (skipped)", "[pinocchio][closed_chain]") {
  WARN("SKIPPED: Baxter needs unidyn::urdf (urdfdom) and example-robot-data in the Pinocchio prefix");
}
#endif
