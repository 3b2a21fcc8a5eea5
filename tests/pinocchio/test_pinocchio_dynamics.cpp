// Cross-check of unidyn's dynamics against Pinocchio (header-only, built with our flags), on the Pinocchio mirror
// (support/pinocchio/mirror.hpp) of programmatic models: random trees from tests/support/random_model.hpp (every joint type,
// general/cylindrical and 3-translation joints included; fixed, mobile (planar), free-floating bases), a hand-made
// tree with chains of fixed joints (compare.hpp; fixed, free-floating and mobile bases on six joint types) and the
// project's space robots (unidyn::models::spaceRobot, 1, 2, 4 and 8 arms, fixed and free-floating bases). Each
// model with gravity zero and (0, 0, −9.81), at kSamples random states (q, v, q̈, τ, one random wrench per body):
//   rnea, rnea with external wrenches     τ from q̈                 pinocchio::rnea(q, v, a[, fext])
//   aba, aba with external wrenches       q̈ from τ                 pinocchio::aba(q, v, tau[, fext])
//   crba                                  M                        pinocchio::crba (upper triangle, symmetrised)
//   nonLinearEffects, generalized gravity C q̇ + g, g               nonLinearEffects, computeGeneralizedGravity
//   momentum                              Σ Xᵢ^T Mᵢ Vᵢ, world coordinates about the world origin: from
//                                         computeCentroidalMomentum's hg (about Pinocchio's COM c, world axes),
//                                         angular part k_G + c × p
//   centroidal momentum                   unidyn::centroidalMomentum against hg (only where nothing is welded to the
//                                         universe: unidyn's COM counts every body, Pinocchio's com[0] the moving ones)
//   kinetic energy                        computeKineticEnergy
//   potential energy                      computePotentialEnergy: −Σ m g·c over the joints (same sign and zero as
//                                         unidyn's −Σ m g·c), plus −m₀ g·c₀ of model.inertias[0], which Pinocchio
//                                         leaves out and unidyn counts
//   centre of mass                        centerOfMass, with model.inertias[0] added back
// to 1e-9 relative (max |ours − Pinocchio| / max(1, max |Pinocchio|)); errors are ~1e-13.
// External wrenches: unidyn's per body (body coordinates) become Pinocchio's per joint (LOCAL frame) by
// toPinFext: the bodies a joint carries (fixed-joint bodies appended to it included) moved by their placement in the
// joint frame and summed. τ, q̈ and M follow the mirror's velocity mapping (free joints: halves swapped, M's rows
// and columns both). UNIDYN_VERBOSE=1 prints every quantity's error with its place.
//
// The reduced operators (algorithm/reduced.hpp) on the free-floating space robots (1, 2, 4, 8 arms, kReducedSamples
// random configurations each), against dense algebra on Pinocchio's quantities, with the default partition
// (p: the base's 6 DoFs, a: the arms' joints) applied to Pinocchio's crba M (symmetrised, converted by fromPinM):
//   Mp, Map, Ma                            the blocks M[p, p], M[p, a], M[a, a]
//   JD                                     M[p, p]^{-1} M[p, a] (LU)
//   M (reduced inertia)                    the Schur complement M[a, a] − M[p, a]^T M[p, p]^{-1} M[p, a]
//   J (generalized Jacobians, LOCAL)       J_q − J_b M_bb^{-1} M_ba of each end-effector, from Pinocchio's LOCAL
//                                          frame Jacobian (computeJointJacobians + getFrameJacobian, toUJacobian)
//                                          split into its base (p) and joint (a) columns: ws.J, reduced.hpp's default
//                                          ReferenceFrame::Local
//   J LOCAL_WORLD_ALIGNED                  the same from LOCAL_WORLD_ALIGNED, against generalizedJacobian(WorldAligned)
// to 1e-9 relative, as above.

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/energy.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "compare.hpp"
#include "support/pinocchio/mirror.hpp"
#include "unidyn/algorithm/reduced.hpp"
#include "unidyn/models/space_robot.hpp"

namespace {

using namespace unidyn::test::cross_check;
using UForce = unidyn::Force<double>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using unidyn::pin::fromPinM;
using unidyn::pin::fromPinV;

constexpr double kTol = 1e-9;
constexpr int kSamples = 100;
constexpr int kReducedSamples = 50;
const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);

Eigen::Matrix<double, 1, 1> scalar(double x) { return Eigen::Matrix<double, 1, 1>(x); }

Errors compare(const UModel& um, const std::string& name, unsigned seed) {
  const Mirror mir = unidyn::pin::mirror(um);
  const pinocchio::Model& pm = mir.model;
  pinocchio::Data pd(pm);
  UData ud(um);
  unidyn::test::RandomTree<double> rnd(seed);
  Errors err;
  REQUIRE(pm.nv == um.nv());
  REQUIRE(pm.gravity.linear() == um.gravity());
  const pinocchio::Inertia& I0 = unidyn::pin::universeInertia(mir);  // welded to the universe
  const double m0 = I0.mass();
  const Eigen::Vector3d c0 = m0 > 0.0 ? Eigen::Vector3d(I0.lever()) : Eigen::Vector3d::Zero();
  std::cout << name << ": " << describe(um) << "; Pinocchio " << pm.njoints - 1 << " joints"
            << (m0 > 0.0 ? ", mass welded to the universe " + std::to_string(m0) : std::string()) << "\n";

  for (int s = 0; s < kSamples; ++s) {
    const VectorXd q = rnd.config(um), v = rnd.velocity(um), a = rnd.velocity(um), tau = rnd.velocity(um);
    std::vector<UForce> fext(static_cast<size_t>(um.bodies()));
    for (UForce& f : fext) f = rnd.force();
    const VectorXd qp = toPinQ(um, mir, q), vp = toPinV(mir, v), ap = toPinV(mir, a), taup = toPinV(mir, tau);
    const auto fextp = unidyn::pin::toPinFext(um, mir, fext);
    const std::string at = name + ", sample " + std::to_string(s);

    // inverse dynamics
    err.add("rnea", unidyn::rnea(um, ud, q, v, a), fromPinV(mir, pinocchio::rnea(pm, pd, qp, vp, ap)), at);
    err.add("rnea + fext", unidyn::rnea(um, ud, q, v, a, &fext),
            fromPinV(mir, pinocchio::rnea(pm, pd, qp, vp, ap, fextp)), at);
    err.add("nonLinearEffects", unidyn::nonLinearEffects(um, ud, q, v),
            fromPinV(mir, pinocchio::nonLinearEffects(pm, pd, qp, vp)), at);
    err.add("generalized gravity", unidyn::gravityVector(um, ud, q),
            fromPinV(mir, pinocchio::computeGeneralizedGravity(pm, pd, qp)), at);

    // forward dynamics
    err.add("aba", unidyn::aba(um, ud, q, v, tau), fromPinV(mir, pinocchio::aba(pm, pd, qp, vp, taup)), at);
    err.add("aba + fext", unidyn::aba(um, ud, q, v, tau, &fext),
            fromPinV(mir, pinocchio::aba(pm, pd, qp, vp, taup, fextp)), at);

    // mass matrix: Pinocchio fills the upper triangle
    {
      pinocchio::crba(pm, pd, qp);
      MatrixXd Mp = pd.M;
      Mp.triangularView<Eigen::StrictlyLower>() = Mp.transpose().triangularView<Eigen::StrictlyLower>();
      err.add("crba (M)", unidyn::crba(um, ud, q), fromPinM(mir, Mp), at);
    }

    // momentum, energies, centre of mass
    unidyn::forwardKinematics(um, ud, q, v);
    {
      const pinocchio::Force hg = pinocchio::computeCentroidalMomentum(pm, pd, qp, vp);
      const Eigen::Vector3d c = pd.com[0], p = hg.linear();
      Vector6d h_origin;
      h_origin << hg.angular() + c.cross(p), p;
      err.add("momentum (world, about the origin)", unidyn::spatialMomentum(um, ud).data, h_origin, at);
      unidyn::centerOfMass(um, ud);
      if (m0 == 0.0) err.add("centroidal momentum", unidyn::centroidalMomentum(ud).data, unidyn::pin::toU(hg), at);
    }
    err.add("kinetic energy", scalar(unidyn::kineticEnergy(um, ud)),
            scalar(pinocchio::computeKineticEnergy(pm, pd, qp, vp)), at);
    {
      const double U_pin = pinocchio::computePotentialEnergy(pm, pd, qp) - m0 * pm.gravity.linear().dot(c0);
      err.add("potential energy", scalar(unidyn::potentialEnergy(um, ud)), scalar(U_pin), at);
    }
    {
      const Eigen::Vector3d c_moving = pinocchio::centerOfMass(pm, pd, qp);
      const double m_moving = pd.mass[0];
      const Eigen::Vector3d c_ref = (m_moving * c_moving + m0 * c0) / (m_moving + m0);
      err.add("centre of mass", unidyn::centerOfMass(um, ud), c_ref, at);
    }
  }
  err.check(name, kTol);
  return err;
}

// Each model with gravity zero and kGravity; a summary per quantity over all of them.
struct Family {
  std::string title;
  Errors all;
  void run(const UModel& um, const std::string& name, unsigned seed) { all.merge(compare(um, name, seed)); }
  ~Family() { all.print(title); }
};

// The reduced operators of the default partition against the Schur complement and J_q − J_b M_bb^{-1} M_ba built
// from Pinocchio's crba and frame Jacobians (see the header).
Errors compareReduced(const UModel& um, const std::string& name, unsigned seed) {
  const Mirror mir = unidyn::pin::mirror(um);
  const pinocchio::Model& pm = mir.model;
  pinocchio::Data pd(pm);
  UData ud(um);
  const unidyn::Partition<double> part(um);
  unidyn::ReducedWorkspace<double> ws(um, part);
  const std::vector<Index>&p = part.passive(), &a = part.active();
  const auto& ee = um.endEffectors();
  REQUIRE(part.isBaseOnly(6));
  REQUIRE(!ee.empty());
  unidyn::test::RandomTree<double> rnd(seed);
  Errors err;
  pinocchio::Data::Matrix6x Jp(6, pm.nv);
  MatrixXd Jw(6, part.na());
  std::cout << name << ": reduced operators, np " << part.np() << ", na " << part.na() << ", " << ee.size()
            << " end-effectors\n";
  for (int s = 0; s < kReducedSamples; ++s) {
    const VectorXd q = rnd.config(um), qp = toPinQ(um, mir, q);
    const std::string at = name + ", sample " + std::to_string(s);
    unidyn::reducedInertia(um, ud, ws, q);  // ReferenceFrame::Local

    pinocchio::crba(pm, pd, qp);
    MatrixXd Mpin = pd.M;
    Mpin.triangularView<Eigen::StrictlyLower>() = Mpin.transpose().triangularView<Eigen::StrictlyLower>();
    const MatrixXd Mfull = fromPinM(mir, Mpin);
    const MatrixXd Mbb = Mfull(p, p), Mba = Mfull(p, a), Maa = Mfull(a, a);
    const MatrixXd JD = Mbb.partialPivLu().solve(Mba);  // M_bb^{-1} M_ba
    const MatrixXd M = Maa - Mba.transpose() * JD;
    err.add("reduced: Mp", ws.Mp, Mbb, at);
    err.add("reduced: Map", ws.Map, Mba, at);
    err.add("reduced: Ma", ws.Ma, Maa, at);
    err.add("reduced: JD = Mbb^-1 Mba", ws.JD, JD, at);
    err.add("reduced: M (Schur complement)", ws.M, M, at);

    pinocchio::computeJointJacobians(pm, pd, qp);
    pinocchio::updateFramePlacements(pm, pd);
    for (size_t e = 0; e < ee.size(); ++e) {
      const std::string where = at + ", frame " + um.frame(ee[e]).name;
      for (const auto prf : {pinocchio::LOCAL, pinocchio::LOCAL_WORLD_ALIGNED}) {
        Jp.setZero();
        pinocchio::getFrameJacobian(pm, pd, mir.frame_id[static_cast<size_t>(ee[e])], prf, Jp);
        const MatrixXd Ju = unidyn::pin::toUJacobian(mir, Jp);
        const MatrixXd Jb = Ju(Eigen::all, p), Jq = Ju(Eigen::all, a);
        const MatrixXd J = Jq - Jb * JD;
        if (prf == pinocchio::LOCAL) {
          err.add("reduced: J = Jq - Jb JD, LOCAL", ws.J.middleRows(6 * static_cast<Index>(e), 6), J, where);
        } else {
          unidyn::generalizedJacobian(um, ud, ws, ee[e], unidyn::ReferenceFrame::WorldAligned, Jw);
          err.add("reduced: J = Jq - Jb JD, LOCAL_WORLD_ALIGNED", Jw, J, where);
        }
      }
    }
  }
  err.check(name + " (reduced)", kTol, true);
  return err;
}

const char* gravityTag(bool g) { return g ? ", gravity" : ", no gravity"; }

void runRandomTrees(BaseMode mode, unsigned seed0) {
  Family fam{std::string("random trees, ") + unidyn::toString(mode) + " base", {}};
  for (const unidyn::test::RandomTreeCase& t : unidyn::test::randomTreeCases(mode, seed0))
    for (bool gravity : {false, true}) fam.run(t.build(mode, gravity), t.name + gravityTag(gravity), t.seed + 1000u);
}

}  // namespace

TEST_CASE("dynamics match Pinocchio: random trees, fixed base", "[pinocchio][dynamics]") {
  runRandomTrees(BaseMode::Fixed, 211u);
}

TEST_CASE("dynamics match Pinocchio: random trees, free-floating base", "[pinocchio][dynamics]") {
  runRandomTrees(BaseMode::FreeFloating, 223u);
}

TEST_CASE("dynamics match Pinocchio: random trees, mobile (planar) base", "[pinocchio][dynamics]") {
  runRandomTrees(BaseMode::Mobile, 241u);
}

TEST_CASE("dynamics match Pinocchio: fixed joints folded into their parents", "[pinocchio][dynamics]") {
  Family fam{"welded trees", {}};
  std::vector<std::pair<const char*, UJoint>> mobile{{"planar", UJoint::planar()}};
  for (const auto& j : unidyn::test::otherMobileBaseJoints()) mobile.push_back(j);
  for (bool gravity : {false, true}) {
    const Eigen::Vector3d g = gravity ? kGravity : Eigen::Vector3d::Zero();
    for (BaseMode mode : {BaseMode::Fixed, BaseMode::FreeFloating}) {
      const std::string name = std::string("welded tree, ") + unidyn::toString(mode) + " base" + gravityTag(gravity);
      fam.run(unidyn::test::weldedTree(5u, mode, UJoint::planar(), g), name, 99u);
    }
    unsigned seed = 7u;
    for (const auto& [what, joint] : mobile) {
      const std::string name = std::string("welded tree, mobile base on a ") + what + " joint" + gravityTag(gravity);
      fam.run(unidyn::test::weldedTree(seed, BaseMode::Mobile, joint, g), name, 100u + seed);
      ++seed;
    }
  }
}

TEST_CASE("dynamics match Pinocchio: the space robots", "[pinocchio][dynamics]") {
  Family fam{"space robots", {}};
  for (int arms : {1, 2, 4, 8}) {
    for (BaseMode mode : {BaseMode::FreeFloating, BaseMode::Fixed}) {
      for (bool gravity : {false, true}) {
        unidyn::models::SpaceRobotOptions opt;
        opt.arms = arms;
        opt.base = mode;
        if (gravity) opt.gravity = kGravity;
        const UModel um = unidyn::models::spaceRobot<double>(opt);
        const std::string name = unidyn::models::spaceRobotName(arms) + ", " + unidyn::toString(mode) + " base" +
                                 gravityTag(gravity);
        fam.run(um, name, 500u + static_cast<unsigned>(arms));
      }
    }
  }
}

TEST_CASE("reduced operators match Pinocchio: the free-floating space robots", "[pinocchio][dynamics][reduced]") {
  Family fam{"space robots, reduced operators (Schur complement of Pinocchio's crba, J_q - J_b M_bb^-1 M_ba)", {}};
  for (int arms : {1, 2, 4, 8}) {
    unidyn::models::SpaceRobotOptions opt;
    opt.arms = arms;
    opt.base = BaseMode::FreeFloating;
    const UModel um = unidyn::models::spaceRobot<double>(opt);
    const std::string name = unidyn::models::spaceRobotName(arms) + ", free-floating base";
    fam.all.merge(compareReduced(um, name, 700u + static_cast<unsigned>(arms)));
  }
}
