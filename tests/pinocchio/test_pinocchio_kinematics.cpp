// Cross-check of unidyn's kinematics against Pinocchio (header-only, built with our flags).
//
// The same multibody tree is built in both libraries (the Pinocchio mirror, support/pinocchio/mirror.hpp): random trees from
// tests/support/random_model.hpp (every joint type, several arms, branches hanging from links, fixed / mobile
// (planar) / free-floating / free-flying bases) and a hand-made tree with chains of fixed joints, also on mobile
// bases with other joints (compare.hpp). At random (q, v, q̈) the test compares body and frame placements, LOCAL
// and LOCAL_WORLD_ALIGNED frame Jacobians, frame twists, spatial and classical frame accelerations, J̇ q̇, the
// stacked end-effector quantities and the centre of mass, to 1e-12 relative (max |ours − Pinocchio| /
// max(1, max |Pinocchio|)); errors are ~1e-15. The conversions between the two libraries are the mirror's.
//
// Pinocchio's centerOfMass leaves out model.inertias[0] (bodies welded to the universe, here a fixed base and
// what is fixed to it); unidyn counts every body, so the reference adds them back.
// The dynamics (RNEA, ABA, CRBA, energies, momentum) are checked in test_pinocchio_dynamics.cpp.

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>

#include <iostream>
#include <string>
#include <utility>

#include "compare.hpp"
#include "support/pinocchio/mirror.hpp"

namespace {

using namespace unidyn::test::cross_check;
using UTransform = unidyn::Transform<double>;
using unidyn::pin::toU;
using unidyn::pin::toUJacobian;
using unidyn::test::weldedTree;

constexpr double kTol = 1e-12;

// ---- the comparison ----------------------------------------------------------------------------------------

void compare(const UModel& um, const std::string& name, int samples, unsigned seed) {
  const Mirror mir = unidyn::pin::mirror(um);
  const pinocchio::Model& pm = mir.model;
  pinocchio::Data pd(pm), pd0(pm);
  UData ud(um);
  unidyn::test::RandomTree<double> rnd(seed);
  Errors err;

  REQUIRE(pm.nv == um.nv());
  const Index nv = um.nv(), N = um.bodies();
  const auto& ee = um.endEffectors();
  pinocchio::Data::Matrix6x Jp(6, nv);
  MatrixXd Ju(6, nv);

  for (int s = 0; s < samples; ++s) {
    const VectorXd q = rnd.config(um), v = rnd.velocity(um), a = rnd.velocity(um);
    const VectorXd qp = toPinQ(um, mir, q), vp = toPinV(mir, v), ap = toPinV(mir, a), zero = VectorXd::Zero(nv);
    const std::string at = name + ", sample " + std::to_string(s);

    // placements
    pinocchio::forwardKinematics(pm, pd, qp);
    pinocchio::updateFramePlacements(pm, pd);
    unidyn::forwardKinematics(um, ud, q);
    unidyn::updateFramePlacements(um, ud);
    for (Index i = 0; i < N; ++i) {
      const pinocchio::SE3 oMb = pd.oMi[mir.joint_of_body[i]] * mir.body_in_joint[i];
      err.add("body rotation", ud.X_world[i].rotationMatrix(), oMb.rotation(), at + ", body " + um.bodyName(i));
      err.add("body position", ud.X_world[i].r, oMb.translation(), at + ", body " + um.bodyName(i));
    }
    for (Index f = 0; f < um.frames(); ++f) {
      const pinocchio::SE3& oMf = pd.oMf[mir.frame_id[f]];
      const UTransform Xf = unidyn::framePlacement(um, ud, f);  // the one-frame variant
      const std::string where = at + ", frame " + um.frame(f).name;
      err.add("frame rotation", ud.X_world_frame[f].rotationMatrix(), oMf.rotation(), where);
      err.add("frame position", ud.X_world_frame[f].r, oMf.translation(), where);
      err.add("framePlacement() position", Xf.r, oMf.translation(), where);
    }

    // centre of mass. Pinocchio's centerOfMass leaves out model.inertias[0], the bodies welded to the
    // universe (here: a fixed base and what is fixed to it); unidyn counts every body. Add them back.
    {
      const Eigen::Vector3d c_moving = pinocchio::centerOfMass(pm, pd, qp);
      const double m_moving = pd.mass[0], m0 = pm.inertias[0].mass();
      const Eigen::Vector3d c_ref = (m_moving * c_moving + m0 * pm.inertias[0].lever()) / (m_moving + m0);
      const Eigen::Vector3d c = unidyn::centerOfMass(um, ud);
      err.add("centre of mass", c, c_ref, at);
      err.add("total mass", Eigen::Matrix<double, 1, 1>(ud.mass), Eigen::Matrix<double, 1, 1>(m_moving + m0), at);
    }

    // Jacobians
    pinocchio::computeJointJacobians(pm, pd, qp);
    pinocchio::updateFramePlacements(pm, pd);
    for (Index f = 0; f < um.frames(); ++f) {
      const std::string where = at + ", frame " + um.frame(f).name;
      Jp.setZero();
      pinocchio::getFrameJacobian(pm, pd, mir.frame_id[f], pinocchio::LOCAL, Jp);
      unidyn::frameJacobian(um, ud, f, unidyn::ReferenceFrame::Local, Ju);
      err.add("Jacobian LOCAL", Ju, toUJacobian(mir, Jp), where);
      Jp.setZero();
      pinocchio::getFrameJacobian(pm, pd, mir.frame_id[f], pinocchio::LOCAL_WORLD_ALIGNED, Jp);
      unidyn::frameJacobian(um, ud, f, unidyn::ReferenceFrame::WorldAligned, Ju);
      err.add("Jacobian LOCAL_WORLD_ALIGNED", Ju, toUJacobian(mir, Jp), where);
    }

    // twists and accelerations; the drift J̇ q̇ is the acceleration at q̈ = 0
    pinocchio::forwardKinematics(pm, pd, qp, vp, ap);
    pinocchio::updateFramePlacements(pm, pd);
    pinocchio::forwardKinematics(pm, pd0, qp, vp, zero);
    unidyn::forwardKinematics(um, ud, q, v, a);
    using RF = unidyn::ReferenceFrame;
    for (Index f = 0; f < um.frames(); ++f) {
      const std::string where = at + ", frame " + um.frame(f).name;
      const pinocchio::FrameIndex pf = mir.frame_id[f];
      err.add("velocity LOCAL", unidyn::frameVelocity(um, ud, f, RF::Local).data,
              toU(pinocchio::getFrameVelocity(pm, pd, pf, pinocchio::LOCAL)), where);
      err.add("velocity LOCAL_WORLD_ALIGNED", unidyn::frameVelocity(um, ud, f, RF::WorldAligned).data,
              toU(pinocchio::getFrameVelocity(pm, pd, pf, pinocchio::LOCAL_WORLD_ALIGNED)), where);
      err.add("spatial acceleration LOCAL", unidyn::frameAcceleration(um, ud, f, RF::Local).data,
              toU(pinocchio::getFrameAcceleration(pm, pd, pf, pinocchio::LOCAL)), where);
      err.add("classical acceleration LOCAL_WORLD_ALIGNED", unidyn::frameAcceleration(um, ud, f, RF::WorldAligned).data,
              toU(pinocchio::getFrameClassicalAcceleration(pm, pd, pf, pinocchio::LOCAL_WORLD_ALIGNED)), where);
      err.add("drift LOCAL", unidyn::frameJacobianDrift(um, ud, f, RF::Local).data,
              toU(pinocchio::getFrameAcceleration(pm, pd0, pf, pinocchio::LOCAL)), where);
      err.add("drift LOCAL_WORLD_ALIGNED (classical)", unidyn::frameJacobianDrift(um, ud, f, RF::WorldAligned).data,
              toU(pinocchio::getFrameClassicalAcceleration(pm, pd0, pf, pinocchio::LOCAL_WORLD_ALIGNED)), where);
    }

    // the stacked end-effector quantities (Eq. 14), both reference frames
    for (RF rf : {RF::Local, RF::WorldAligned}) {
      const pinocchio::ReferenceFrame prf = rf == RF::Local ? pinocchio::LOCAL : pinocchio::LOCAL_WORLD_ALIGNED;
      const std::string tag = rf == RF::Local ? " LOCAL" : " LOCAL_WORLD_ALIGNED";
      unidyn::endEffectorJacobians(um, ud, rf);  // pd.J still holds the joint Jacobians at q
      for (size_t e = 0; e < ee.size(); ++e) {
        const Index row = 6 * static_cast<Index>(e);
        const pinocchio::FrameIndex pf = mir.frame_id[ee[e]];
        const std::string where = at + ", end-effector " + um.frame(ee[e]).name;
        Jp.setZero();
        pinocchio::getFrameJacobian(pm, pd, pf, prf, Jp);
        err.add("J_ee" + tag, ud.J_ee.middleRows(row, 6), toUJacobian(mir, Jp), where);
        err.add("V_ee" + tag, ud.V_ee.segment<6>(row), toU(pinocchio::getFrameVelocity(pm, pd, pf, prf)), where);
        const pinocchio::Motion drift = rf == RF::Local
                                            ? pinocchio::getFrameAcceleration(pm, pd0, pf, prf)
                                            : pinocchio::getFrameClassicalAcceleration(pm, pd0, pf, prf);
        err.add("drift_ee" + tag, ud.drift_ee.segment<6>(row), toU(drift), where);
      }
    }
  }
  err.check(name, kTol);
}

constexpr int kSamples = 50;

void runRandomTrees(unidyn::BaseMode mode, unsigned seed0) {
  for (const unidyn::test::RandomTreeCase& t : unidyn::test::randomTreeCases(mode, seed0)) {
    const UModel um = t.build(mode);
    std::cout << t.name << ": " << describe(um) << "\n";
    compare(um, t.name, kSamples, t.seed + 1000u);
  }
}

}  // namespace

TEST_CASE("kinematics match Pinocchio: fixed base", "[pinocchio]") { runRandomTrees(unidyn::BaseMode::Fixed, 11u); }

TEST_CASE("kinematics match Pinocchio: free-floating base", "[pinocchio]") {
  runRandomTrees(unidyn::BaseMode::FreeFloating, 23u);
}

TEST_CASE("kinematics match Pinocchio: free-flying base", "[pinocchio]") {
  runRandomTrees(unidyn::BaseMode::FreeFlying, 37u);
}

TEST_CASE("kinematics match Pinocchio: mobile (planar) base", "[pinocchio]") {
  runRandomTrees(unidyn::BaseMode::Mobile, 41u);
}

TEST_CASE("kinematics match Pinocchio: fixed joints folded into their parents", "[pinocchio]") {
  for (unidyn::BaseMode mode : {unidyn::BaseMode::Fixed, unidyn::BaseMode::FreeFloating}) {
    const UModel um = weldedTree(5u, mode);
    const std::string name = std::string("welded tree, ") + unidyn::toString(mode);
    std::cout << name << ": " << describe(um) << "\n";
    compare(um, name, kSamples, 99u);
  }
}

TEST_CASE("kinematics match Pinocchio: mobile bases on other joints", "[pinocchio]") {
  unsigned seed = 7u;
  for (const auto& [what, joint] : unidyn::test::otherMobileBaseJoints()) {
    const UModel um = weldedTree(seed++, unidyn::BaseMode::Mobile, joint);
    const std::string name = std::string("welded tree, mobile base on a ") + what + " joint";
    std::cout << name << ": " << describe(um) << "\n";
    compare(um, name, kSamples, 100u + seed);
  }
}
