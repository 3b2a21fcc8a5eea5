// Cross-check of unidyn's dynamics against Pinocchio (header-only, built with our flags), on the Pinocchio mirror
// (mirror.hpp) of programmatic models: random trees from tests/support/random_model.hpp (every joint type,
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
// joint frame and summed. τ, q̈ and M follow mirror.hpp's velocity mapping (free joints: halves swapped, M's rows
// and columns both). UNIDYN_VERBOSE=1 prints every quantity's error with its place.

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/energy.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "compare.hpp"
#include "mirror.hpp"
#include "unidyn/models/space_robot.hpp"

namespace {

using unidyn::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using UModel = unidyn::Model<double>;
using UData = unidyn::Data<double>;
using UJoint = unidyn::Joint<double>;
using UForce = unidyn::Force<double>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using unidyn::BaseMode;
using unidyn::test::Errors;
using unidyn::test::Mirror;
using unidyn::test::describe;
using unidyn::test::fromPinM;
using unidyn::test::fromPinV;
using unidyn::test::toPinQ;
using unidyn::test::toPinV;

constexpr double kTol = 1e-9;
constexpr int kSamples = 100;
const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);

Eigen::Matrix<double, 1, 1> scalar(double x) { return Eigen::Matrix<double, 1, 1>(x); }

Errors compare(const UModel& um, const std::string& name, unsigned seed) {
  const Mirror mir = unidyn::test::mirror(um);
  const pinocchio::Model& pm = mir.model;
  pinocchio::Data pd(pm);
  UData ud(um);
  unidyn::test::RandomTree<double> rnd(seed);
  Errors err;
  REQUIRE(pm.nv == um.nv());
  REQUIRE(pm.gravity.linear() == um.gravity());
  const pinocchio::Inertia& I0 = unidyn::test::universeInertia(mir);  // welded to the universe
  const double m0 = I0.mass();
  const Eigen::Vector3d c0 = m0 > 0.0 ? Eigen::Vector3d(I0.lever()) : Eigen::Vector3d::Zero();
  std::cout << name << ": " << describe(um) << "; Pinocchio " << pm.njoints - 1 << " joints"
            << (m0 > 0.0 ? ", mass welded to the universe " + std::to_string(m0) : std::string()) << "\n";

  for (int s = 0; s < kSamples; ++s) {
    const VectorXd q = rnd.config(um), v = rnd.velocity(um), a = rnd.velocity(um), tau = rnd.velocity(um);
    std::vector<UForce> fext(static_cast<size_t>(um.bodies()));
    for (UForce& f : fext) f = rnd.force();
    const VectorXd qp = toPinQ(um, mir, q), vp = toPinV(mir, v), ap = toPinV(mir, a), taup = toPinV(mir, tau);
    const auto fextp = unidyn::test::toPinFext(um, mir, fext);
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
      if (m0 == 0.0) err.add("centroidal momentum", unidyn::centroidalMomentum(ud).data, unidyn::test::toU(hg), at);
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

const char* gravityTag(bool g) { return g ? ", gravity" : ", no gravity"; }

void runRandomTrees(BaseMode mode, unsigned seed0) {
  Family fam{std::string("random trees, ") + unidyn::toString(mode) + " base", {}};
  const int links[] = {9, 12, 16};
  const int arms[] = {2, 3, 4};
  for (int t = 0; t < 3; ++t) {
    for (bool gravity : {false, true}) {
      const unsigned seed = seed0 + 17u * static_cast<unsigned>(t);
      unidyn::test::RandomTree<double> rnd(seed);
      const UModel um = rnd.tree(mode, links[t], arms[t], gravity);
      const std::string name = std::string(unidyn::toString(mode)) + " tree " + std::to_string(t) + gravityTag(gravity);
      fam.run(um, name, seed + 1000u);
    }
  }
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
  unidyn::test::RandomTree<double> r(3u);
  const std::pair<const char*, UJoint> mobile[] = {
      {"planar", UJoint::planar()},
      {"spherical", UJoint::spherical()},
      {"revolute", UJoint::revolute(r.unit())},
      {"helical", UJoint::helical(r.unit(), -0.1)},
      {"prismatic", UJoint::prismatic(r.unit())},
      {"cylindrical", r.joint(6)},
      {"3 translations", r.joint(7)},
  };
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
