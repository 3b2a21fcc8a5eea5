// Cross-check of unidyn's kinematics against Pinocchio (header-only, built with our flags).
//
// The same multibody tree is built in both libraries: random trees from tests/support/random_model.hpp (every
// joint type, several arms, branches hanging from links, fixed / mobile (planar) / free-floating / free-flying
// bases) and a hand-made tree with chains of fixed joints, also on mobile bases with other joints. At random
// (q, v, q̈) the test compares body and frame placements, LOCAL and LOCAL_WORLD_ALIGNED frame Jacobians, frame
// twists, spatial and classical frame accelerations, J̇ q̇, the stacked end-effector quantities and the centre of
// mass, to 1e-12 relative (max |ours − Pinocchio| / max(1, max |Pinocchio|)); errors are ~1e-15.
//
// Pinocchio's centerOfMass leaves out model.inertias[0] (bodies welded to the universe, here a fixed base and
// what is fixed to it); unidyn counts every body, so the reference adds them back.
//
// Conversions (unidyn → Pinocchio):
//   spatial vectors   [ω; v] → [v; ω]
//   Transform X_AB    SE3(R = X.rotationMatrix(), p = X.r), the pose of B in A
//   RigidInertia      Inertia(m, com(), inertiaAboutCom())
//   revolute / prismatic / helical  JointModel{Revolute,Prismatic,Helical}Unaligned(axis[, pitch])
//   spherical         JointModelSpherical (q = quaternion x y z w, v = ω local: identical)
//   planar            JointModelPlanar: q = (x, y, θ) → (x, y, cos θ, sin θ); v = (vx, vy, ω) identical
//   free              JointModelFreeFlyer: q identical; v = [ω; v] → [v; ω]
//   general           JointModelComposite of one unaligned revolute / prismatic / helical joint per column of Φ,
//                     identity placements. Exact because the builder requires the columns to commute:
//                     exp(Σ Φk qk) = Π exp(Φk qk), and each column is unchanged by the later sub-joints'
//                     motion, so the composite's motion subspace in the child frame is Φ itself.
//   fixed             no Pinocchio joint: the body is appended (appendBodyToJoint) to the joint carrying its
//                     parent, at the composed placement; a fixed base is welded to the universe (joint 0).
// Pinocchio needs joints in depth-first order with parents first: unidyn's body order is exactly that.

#include <catch2/catch.hpp>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "support/random_model.hpp"

namespace {

using unidyn::Index;
using unidyn::JointType;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using UModel = unidyn::Model<double>;
using UData = unidyn::Data<double>;
using UJoint = unidyn::Joint<double>;
using UTransform = unidyn::Transform<double>;

constexpr double kTol = 1e-12;

pinocchio::SE3 toSE3(const UTransform& X) { return pinocchio::SE3(X.rotationMatrix(), X.r); }

// Pinocchio motion [v; ω] as a unidyn 6-vector [ω; v].
Eigen::Matrix<double, 6, 1> toU(const pinocchio::Motion& m) {
  Eigen::Matrix<double, 6, 1> x;
  x << m.angular(), m.linear();
  return x;
}

// ---- the Pinocchio mirror of a unidyn model ---------------------------------------------------------------

struct Mirror {
  pinocchio::Model model;
  std::vector<pinocchio::JointIndex> joint_of_body;  // Pinocchio joint carrying unidyn body i
  std::vector<pinocchio::SE3> body_in_joint;         // pose of body i in that joint's frame
  std::vector<pinocchio::FrameIndex> frame_id;       // Pinocchio frame of unidyn frame f
  std::vector<Index> v_to_pin;                       // unidyn velocity index → Pinocchio velocity index
};

// One unaligned screw joint for a column [ω; v] of a general joint's Φ: [a; 0], [0; a] or [a; p a], |a| = 1.
template <typename Composite>
void addScrewColumn(Composite& c, const Eigen::Matrix<double, 6, 1>& col, const std::string& what) {
  const Eigen::Vector3d w = col.head<3>(), v = col.tail<3>();
  if (w.norm() == 0.0) {
    if (std::abs(v.norm() - 1.0) > 1e-14) FAIL(what << ": translation column is not a unit vector: " << v.transpose());
    c.addJoint(pinocchio::JointModelPrismaticUnaligned(v));
    return;
  }
  if (std::abs(w.norm() - 1.0) > 1e-14) FAIL(what << ": rotation column is not a unit vector: " << w.transpose());
  const double pitch = w.dot(v);
  if ((v - pitch * w).norm() > 1e-14)
    FAIL(what << ": screw column whose axis does not pass through the joint origin: " << col.transpose());
  if (pitch == 0.0) c.addJoint(pinocchio::JointModelRevoluteUnaligned(w));
  else c.addJoint(pinocchio::JointModelHelicalUnaligned(w, pitch));
}

pinocchio::JointModel toPinocchio(const UJoint& j, const std::string& what) {
  switch (j.type) {
    case JointType::Revolute: return pinocchio::JointModelRevoluteUnaligned(j.axis);
    case JointType::Prismatic: return pinocchio::JointModelPrismaticUnaligned(j.axis);
    case JointType::Helical: return pinocchio::JointModelHelicalUnaligned(j.axis, j.pitch);
    case JointType::Spherical: return pinocchio::JointModelSpherical();
    case JointType::Planar: return pinocchio::JointModelPlanar();
    case JointType::Free: return pinocchio::JointModelFreeFlyer();
    case JointType::General: {
      pinocchio::JointModelComposite c;
      for (int k = 0; k < j.nv; ++k) addScrewColumn(c, j.Phi.col(k), what + ", column " + std::to_string(k));
      return c;
    }
    case JointType::Fixed: break;
  }
  FAIL(what << ": no Pinocchio joint for type " << unidyn::toString(j.type));
  return pinocchio::JointModelFreeFlyer();
}

Mirror mirror(const UModel& um) {
  Mirror m;
  const Index N = um.bodies();
  m.joint_of_body.resize(N);
  m.body_in_joint.resize(N);
  for (Index i = 0; i < N; ++i) {
    const UJoint& j = um.joint(i);
    const Index p = um.parent(i);
    REQUIRE((p < i));  // depth-first, parents first: Pinocchio's order too
    // pose of the joint's predecessor frame in the Pinocchio joint frame carrying the parent
    const pinocchio::JointIndex pj = p < 0 ? 0 : m.joint_of_body[p];
    const pinocchio::SE3 pred = (p < 0 ? pinocchio::SE3::Identity() : m.body_in_joint[p]) * toSE3(um.jointPlacement(i));
    if (j.type == JointType::Fixed) {
      m.joint_of_body[i] = pj;
      m.body_in_joint[i] = pred;
    } else {
      const std::string what = "joint '" + um.jointName(i) + "'";
      m.joint_of_body[i] = m.model.addJoint(pj, toPinocchio(j, what), pred, um.jointName(i));
      m.body_in_joint[i] = pinocchio::SE3::Identity();
      REQUIRE(m.model.joints[m.joint_of_body[i]].nv() == j.nv);
    }
    const unidyn::RigidInertia<double>& I = um.inertia(i);
    m.model.appendBodyToJoint(m.joint_of_body[i], pinocchio::Inertia(I.mass, I.com(), I.inertiaAboutCom()),
                              m.body_in_joint[i]);
  }
  // frames: unidyn's (one per body, identity placement, then the declared ones), in unidyn's order
  for (Index f = 0; f < um.frames(); ++f) {
    const unidyn::Frame<double>& fr = um.frame(f);
    const pinocchio::FrameType type = f < N ? pinocchio::BODY : pinocchio::OP_FRAME;
    m.frame_id.push_back(m.model.addFrame(
        pinocchio::Frame(fr.name, m.joint_of_body[fr.body], m.body_in_joint[fr.body] * toSE3(fr.placement), type),
        false));
  }
  // velocity indices
  REQUIRE(m.model.nv == um.nv());
  m.v_to_pin.assign(um.nv(), -1);
  for (Index i = 0; i < N; ++i) {
    const UJoint& j = um.joint(i);
    if (j.nv == 0) continue;
    const Index iv = m.model.joints[m.joint_of_body[i]].idx_v();
    for (int k = 0; k < j.nv; ++k)
      m.v_to_pin[um.vIndex(i) + k] = j.type == JointType::Free ? iv + (k + 3) % 6 : iv + k;  // [ω; v] → [v; ω]
  }
  std::vector<Index> sorted = m.v_to_pin;
  std::sort(sorted.begin(), sorted.end());
  for (Index k = 0; k < um.nv(); ++k) REQUIRE(sorted[k] == k);  // a permutation
  return m;
}

VectorXd toPinQ(const UModel& um, const Mirror& m, const VectorXd& q) {
  VectorXd qp(m.model.nq);
  for (Index i = 0; i < um.bodies(); ++i) {
    const UJoint& j = um.joint(i);
    if (j.nq == 0) continue;
    const Index at = m.model.joints[m.joint_of_body[i]].idx_q(), iq = um.qIndex(i);
    if (j.type == JointType::Planar) {
      qp.segment<4>(at) << q[iq], q[iq + 1], std::cos(q[iq + 2]), std::sin(q[iq + 2]);
    } else {
      REQUIRE(m.model.joints[m.joint_of_body[i]].nq() == j.nq);
      qp.segment(at, j.nq) = q.segment(iq, j.nq);  // quaternions x y z w in both
    }
  }
  return qp;
}

VectorXd toPinV(const Mirror& m, const VectorXd& v) {
  VectorXd vp(v.size());
  for (Index k = 0; k < v.size(); ++k) vp[m.v_to_pin[k]] = v[k];
  return vp;
}

// A Pinocchio 6 × nv Jacobian ([v; ω] rows, Pinocchio columns) in unidyn's layout.
MatrixXd toUJacobian(const Mirror& m, const pinocchio::Data::Matrix6x& Jp) {
  MatrixXd J(6, Jp.cols());
  for (Index k = 0; k < J.cols(); ++k) {
    J.col(k).head<3>() = Jp.col(m.v_to_pin[k]).tail<3>();
    J.col(k).tail<3>() = Jp.col(m.v_to_pin[k]).head<3>();
  }
  return J;
}

// ---- error bookkeeping -------------------------------------------------------------------------------------

struct Worst {
  double err = 0.0;
  std::string where;
};

class Errors {
 public:
  template <typename A, typename B>
  void add(const std::string& what, const Eigen::MatrixBase<A>& ours, const Eigen::MatrixBase<B>& ref,
           const std::string& where) {
    const double e = unidyn::test::relErr(ours, ref);
    Worst& w = worst_[what];
    if (std::isnan(w.err)) return;  // a NaN stays the worst
    if (!(e <= w.err) || w.where.empty()) {
      w.err = e;
      w.where = where;
    }
  }
  // One CHECK per quantity; prints the largest error of the model (and every quantity's with UNIDYN_VERBOSE set).
  void check(const std::string& model_name) const {
    const bool verbose = std::getenv("UNIDYN_VERBOSE") != nullptr;
    std::string worst_what;
    double worst = -1.0;
    for (const auto& [what, w] : worst_) {
      if (verbose) std::cout << "    " << what << ": " << w.err << "\n";
      if (!(w.err <= worst)) {
        worst = w.err;
        worst_what = what;
      }
      INFO(model_name << ", " << what << ": max rel. error " << w.err << " at " << w.where);
      CHECK(w.err <= kTol);
    }
    std::cout << "  " << worst_.size() << " quantities, max rel. error " << worst << " (" << worst_what << ")\n";
    std::cout.flush();
  }

 private:
  std::map<std::string, Worst> worst_;
};

// ---- the comparison ----------------------------------------------------------------------------------------

void compare(const UModel& um, const std::string& name, int samples, unsigned seed) {
  const Mirror mir = mirror(um);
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
  err.check(name);
}

std::string describe(const UModel& um) {
  std::map<std::string, int> count;
  for (Index i = 1; i < um.bodies(); ++i) {
    const UJoint& j = um.joint(i);
    std::string t = unidyn::toString(j.type);
    if (j.type == JointType::General) t += "(" + std::to_string(j.nv) + " DoF)";
    ++count[t];
  }
  std::ostringstream os;
  os << unidyn::toString(um.baseMode()) << " base (" << unidyn::toString(um.joint(0).type) << "), " << um.bodies() - 1
     << " links, nq " << um.nq() << ", nv " << um.nv() << ", joints:";
  for (const auto& [t, n] : count) os << " " << t << " ×" << n;
  return os.str();
}

// A fixed base with a bracket welded to it, a chain of two fixed joints, and arms hanging from welded bodies:
// exercises the folding of fixed joints into Pinocchio's joints (and into the universe's inertia).
UModel weldedTree(unsigned seed, unidyn::BaseMode mode, const UJoint& mobile_joint = UJoint::planar()) {
  unidyn::test::RandomTree<double> r(seed);
  unidyn::ModelBuilder<double> b;
  b.setBase("base", r.inertia(10, 50), mode, mobile_joint);
  b.addBody("bracket", "base", "weld0", UJoint::fixed(), r.transform(), r.inertia());
  b.addBody("plate", "bracket", "weld1", UJoint::fixed(), r.transform(), r.inertia());
  b.addBody("a1", "plate", "ja1", UJoint::revolute(r.unit()), r.transform(), r.inertia());
  b.addBody("a2", "a1", "ja2", UJoint::helical(r.unit(), 0.15), r.transform(), r.inertia());
  b.addBody("a3", "a2", "ja3", UJoint::fixed(), r.transform(), r.inertia());
  b.addBody("a4", "a3", "ja4", UJoint::spherical(), r.transform(), r.inertia());
  b.addBody("b1", "bracket", "jb1", UJoint::prismatic(r.unit()), r.transform(), r.inertia());
  b.addBody("b2", "b1", "jb2", r.joint(6), r.transform(), r.inertia());  // cylindrical
  b.addBody("b3", "b2", "jb3", r.joint(7), r.transform(), r.inertia());  // 3 translations
  b.addBody("b4", "b3", "jb4", UJoint::free(), r.transform(), r.inertia());
  b.addBody("c1", "base", "jc1", UJoint::planar(), r.transform(), r.inertia());
  b.addFrame("tool_a", "a4", r.transform(0.2), true);
  b.addFrame("tool_b", "b4", r.transform(0.2), true);
  b.addFrame("tool_c", "c1", r.transform(0.2), true);
  b.addFrame("on_plate", "plate", r.transform(0.2), true);
  b.addFrame("on_a3", "a3", r.transform(0.2));
  return b.build();
}

constexpr int kSamples = 50;

void runRandomTrees(unidyn::BaseMode mode, unsigned seed0) {
  const int links[] = {9, 12, 16};
  const int arms[] = {2, 3, 4};
  for (int t = 0; t < 3; ++t) {
    const unsigned seed = seed0 + 17u * static_cast<unsigned>(t);
    unidyn::test::RandomTree<double> rnd(seed);
    const UModel um = rnd.tree(mode, links[t], arms[t]);
    const std::string name = std::string(unidyn::toString(mode)) + " tree " + std::to_string(t);
    std::cout << name << ": " << describe(um) << "\n";
    compare(um, name, kSamples, seed + 1000u);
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
  unidyn::test::RandomTree<double> r(3u);
  const std::pair<const char*, UJoint> bases[] = {
      {"spherical", UJoint::spherical()},
      {"revolute", UJoint::revolute(r.unit())},
      {"helical", UJoint::helical(r.unit(), -0.1)},
      {"prismatic", UJoint::prismatic(r.unit())},
      {"cylindrical", r.joint(6)},
      {"3 translations", r.joint(7)},
  };
  unsigned seed = 7u;
  for (const auto& [what, joint] : bases) {
    const UModel um = weldedTree(seed++, unidyn::BaseMode::Mobile, joint);
    const std::string name = std::string("welded tree, mobile base on a ") + what + " joint";
    std::cout << name << ": " << describe(um) << "\n";
    compare(um, name, kSamples, 100u + seed);
  }
}
