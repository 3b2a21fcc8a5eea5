#pragma once
// The Pinocchio mirror of a unidyn model: the same multibody tree built programmatically in Pinocchio (no URDF
// parser, so it works with the header-only pinocchio::pinocchio_headers), and the conversions of states, spatial
// vectors, generalized forces, mass matrices and external wrenches between the two libraries' conventions.
// Here, outside tests/ and bench/, because both use it: the Pinocchio cross-checks (tests/pinocchio) and the
// comparison benchmark (bench/pinocchio.cpp). It depends on unidyn and Pinocchio only (no test framework); a model
// it cannot mirror throws MirrorError. Include it as "support/pinocchio/mirror.hpp" (the project root on the path).
//
// Include the Pinocchio algorithm headers you need before or after this one; this header brings in
// pinocchio/multibody.hpp only.
//
// Conversions (unidyn → Pinocchio):
//   spatial vectors   [ω; v] → [v; ω] (motions), [n; f] → [f; n] (forces)
//   Transform X_AB    SE3(R = X.rotationMatrix(), p = X.r), the pose of B in A
//   RigidInertia      Inertia(m, com(), inertiaAboutCom())
//   revolute / prismatic  JointModel{RX,RY,RZ,PX,PY,PZ} for an axis along +x, +y, +z (as Pinocchio's URDF parser),
//                     else JointModel{Revolute,Prismatic}Unaligned(axis)
//   helical           JointModelHelicalUnaligned(axis, pitch)
//   spherical         JointModelSpherical (q = quaternion x y z w, v = ω local: identical)
//   planar            JointModelPlanar: q = (x, y, θ) → (x, y, cos θ, sin θ); v = (vx, vy, ω) identical
//   free              JointModelFreeFlyer: q identical; v = [ω; v] → [v; ω]
//   general           JointModelComposite of one unaligned revolute / prismatic / helical joint per column of Φ,
//                     identity placements. Exact because the builder requires the columns to commute:
//                     exp(Σ Φk qk) = Π exp(Φk qk), and each column is unchanged by the later sub-joints'
//                     motion, so the composite's motion subspace in the child frame is Φ itself.
//   fixed             no Pinocchio joint: the body is appended (appendBodyToJoint) to the joint carrying its
//                     parent, at the composed placement (body_in_joint); a fixed base is welded to the universe
//                     (joint 0, whose inertia model.inertias[0] Pinocchio leaves out of centerOfMass and
//                     computePotentialEnergy: see universeInertia()).
//   gravity           model.gravity = the unidyn model's gravity (Pinocchio's default (0, 0, −9.81) is replaced,
//                     zero included).
// Generalized vectors (v, q̈, τ) and M: unidyn's velocity index k is Pinocchio's v_to_pin[k] (the same order up to
// the free joints' halves: τ[0:6] of a free base is [n; f] in unidyn, [f; n] in Pinocchio, both in base coordinates).
// External wrenches: unidyn takes one per body (body coordinates, about the body origin), Pinocchio one per joint
// (the joint's LOCAL frame): toPinFext sums the bodies a joint carries, each moved by body_in_joint.
// Pinocchio needs joints in depth-first order with parents first: unidyn's body order is exactly that.

#include <pinocchio/multibody.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "unidyn/model/data.hpp"

namespace unidyn::pin {

class MirrorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Mirror {
  pinocchio::Model model;
  std::vector<pinocchio::JointIndex> joint_of_body;  // Pinocchio joint carrying unidyn body i (0: the universe)
  std::vector<pinocchio::SE3> body_in_joint;         // pose of body i in that joint's frame
  std::vector<pinocchio::FrameIndex> frame_id;       // Pinocchio frame of unidyn frame f
  std::vector<Index> v_to_pin;                       // unidyn velocity index → Pinocchio velocity index
};

inline pinocchio::SE3 toSE3(const Transform<double>& X) { return pinocchio::SE3(X.rotationMatrix(), X.r); }

/// A Pinocchio motion [v; ω] as a unidyn 6-vector [ω; v].
inline Vector6<double> toU(const pinocchio::Motion& m) {
  Vector6<double> x;
  x << m.angular(), m.linear();
  return x;
}
/// A Pinocchio force [f; n] as a unidyn 6-vector [n; f].
inline Vector6<double> toU(const pinocchio::Force& f) {
  Vector6<double> x;
  x << f.angular(), f.linear();
  return x;
}
inline pinocchio::Force toPinForce(const Force<double>& f) { return pinocchio::Force(f.linear(), f.angular()); }

namespace internal {

[[noreturn]] inline void mirrorFail(const std::string& msg) { throw MirrorError("unidyn mirror: " + msg); }

inline std::string str(const Eigen::MatrixXd& x) {
  std::ostringstream os;
  os << x.transpose();
  return os.str();
}

// One unaligned screw joint for a column [ω; v] of a general joint's Φ: [a; 0], [0; a] or [a; p a], |a| = 1.
inline void addScrewColumn(pinocchio::JointModelComposite& c, const Vector6<double>& col, const std::string& what) {
  const Eigen::Vector3d w = col.head<3>(), v = col.tail<3>();
  if (w.norm() == 0.0) {
    if (std::abs(v.norm() - 1.0) > 1e-14) mirrorFail(what + ": translation column is not a unit vector: " + str(v));
    c.addJoint(pinocchio::JointModelPrismaticUnaligned(v));
    return;
  }
  if (std::abs(w.norm() - 1.0) > 1e-14) mirrorFail(what + ": rotation column is not a unit vector: " + str(w));
  const double pitch = w.dot(v);
  if ((v - pitch * w).norm() > 1e-14)
    mirrorFail(what + ": screw column whose axis does not pass through the joint origin: " + str(col));
  if (pitch == 0.0) c.addJoint(pinocchio::JointModelRevoluteUnaligned(w));
  else c.addJoint(pinocchio::JointModelHelicalUnaligned(w, pitch));
}

inline pinocchio::JointModel toPinocchio(const Joint<double>& j, const std::string& what) {
  switch (j.type) {
    // an axis along +x, +y or +z gets Pinocchio's aligned joint, as its URDF parser does (faster than unaligned)
    case JointType::Revolute:
      if (j.axis == Eigen::Vector3d::UnitX()) return pinocchio::JointModelRX();
      if (j.axis == Eigen::Vector3d::UnitY()) return pinocchio::JointModelRY();
      if (j.axis == Eigen::Vector3d::UnitZ()) return pinocchio::JointModelRZ();
      return pinocchio::JointModelRevoluteUnaligned(j.axis);
    case JointType::Prismatic:
      if (j.axis == Eigen::Vector3d::UnitX()) return pinocchio::JointModelPX();
      if (j.axis == Eigen::Vector3d::UnitY()) return pinocchio::JointModelPY();
      if (j.axis == Eigen::Vector3d::UnitZ()) return pinocchio::JointModelPZ();
      return pinocchio::JointModelPrismaticUnaligned(j.axis);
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
  mirrorFail(what + ": no Pinocchio joint for type " + toString(j.type));
}

}  // namespace internal

/// The Pinocchio model of `um`: joints, inertias, frames (unidyn's, in unidyn's order: the body frames as BODY,
/// the declared ones as OP_FRAME) and gravity.
inline Mirror mirror(const Model<double>& um) {
  using internal::mirrorFail;
  Mirror m;
  const Index N = um.bodies();
  m.joint_of_body.resize(static_cast<size_t>(N));
  m.body_in_joint.resize(static_cast<size_t>(N));
  for (Index i = 0; i < N; ++i) {
    const Joint<double>& j = um.joint(i);
    const Index p = um.parent(i);
    if (!(p < i)) mirrorFail("body '" + um.bodyName(i) + "' comes before its parent");  // Pinocchio's order too
    // pose of the joint's predecessor frame in the Pinocchio joint frame carrying the parent
    const pinocchio::JointIndex pj = p < 0 ? 0 : m.joint_of_body[static_cast<size_t>(p)];
    const pinocchio::SE3 pred =
        (p < 0 ? pinocchio::SE3::Identity() : m.body_in_joint[static_cast<size_t>(p)]) * toSE3(um.jointPlacement(i));
    if (j.type == JointType::Fixed) {
      m.joint_of_body[static_cast<size_t>(i)] = pj;
      m.body_in_joint[static_cast<size_t>(i)] = pred;
    } else {
      const std::string what = "joint '" + um.jointName(i) + "'";
      const pinocchio::JointIndex id = m.model.addJoint(pj, internal::toPinocchio(j, what), pred, um.jointName(i));
      m.joint_of_body[static_cast<size_t>(i)] = id;
      m.body_in_joint[static_cast<size_t>(i)] = pinocchio::SE3::Identity();
      if (m.model.joints[id].nv() != j.nv)
        mirrorFail(what + ": Pinocchio joint has nv " + std::to_string(m.model.joints[id].nv()) + ", unidyn " +
                   std::to_string(j.nv));
    }
    const RigidInertia<double>& I = um.inertia(i);
    if (!(I.mass > 0.0) && !I.h.isZero(0.0))
      mirrorFail("body '" + um.bodyName(i) + "': massless with a first moment of mass");
    const pinocchio::Inertia Ip = I.mass > 0.0 ? pinocchio::Inertia(I.mass, I.com(), I.inertiaAboutCom())
                                               : pinocchio::Inertia(0.0, Eigen::Vector3d::Zero(), I.I);
    m.model.appendBodyToJoint(m.joint_of_body[static_cast<size_t>(i)], Ip, m.body_in_joint[static_cast<size_t>(i)]);
  }
  // frames: unidyn's (one per body, identity placement, then the declared ones), in unidyn's order
  for (Index f = 0; f < um.frames(); ++f) {
    const Frame<double>& fr = um.frame(f);
    const pinocchio::FrameType type = f < N ? pinocchio::BODY : pinocchio::OP_FRAME;
    const size_t b = static_cast<size_t>(fr.body);
    m.frame_id.push_back(m.model.addFrame(
        pinocchio::Frame(fr.name, m.joint_of_body[b], m.body_in_joint[b] * toSE3(fr.placement), type), false));
  }
  m.model.gravity = pinocchio::Motion(um.gravity(), Eigen::Vector3d::Zero());
  // velocity indices
  if (m.model.nv != um.nv())
    mirrorFail("Pinocchio nv " + std::to_string(m.model.nv) + ", unidyn " + std::to_string(um.nv()));
  m.v_to_pin.assign(static_cast<size_t>(um.nv()), -1);
  for (Index i = 0; i < N; ++i) {
    const Joint<double>& j = um.joint(i);
    if (j.nv == 0) continue;
    const Index iv = m.model.joints[m.joint_of_body[static_cast<size_t>(i)]].idx_v();
    for (int k = 0; k < j.nv; ++k)  // free joints: [ω; v] → [v; ω]
      m.v_to_pin[static_cast<size_t>(um.vIndex(i) + k)] = j.type == JointType::Free ? iv + (k + 3) % 6 : iv + k;
  }
  std::vector<Index> sorted = m.v_to_pin;
  std::sort(sorted.begin(), sorted.end());
  for (Index k = 0; k < um.nv(); ++k)
    if (sorted[static_cast<size_t>(k)] != k) mirrorFail("the velocity mapping is not a permutation");
  return m;
}

/// unidyn configuration → Pinocchio's.
inline VectorX<double> toPinQ(const Model<double>& um, const Mirror& m, const VectorX<double>& q) {
  VectorX<double> qp(m.model.nq);
  for (Index i = 0; i < um.bodies(); ++i) {
    const Joint<double>& j = um.joint(i);
    if (j.nq == 0) continue;
    const auto& pj = m.model.joints[m.joint_of_body[static_cast<size_t>(i)]];
    const Index at = pj.idx_q(), iq = um.qIndex(i);
    if (j.type == JointType::Planar) {
      qp.segment<4>(at) << q[iq], q[iq + 1], std::cos(q[iq + 2]), std::sin(q[iq + 2]);
    } else {
      if (pj.nq() != j.nq) internal::mirrorFail("joint '" + um.jointName(i) + "': nq differs");
      qp.segment(at, j.nq) = q.segment(iq, j.nq);  // quaternions x y z w in both
    }
  }
  return qp;
}

/// A unidyn generalized vector (v, q̈ or τ) in Pinocchio's layout.
template <typename Derived>
VectorX<double> toPinV(const Mirror& m, const Eigen::MatrixBase<Derived>& x) {
  VectorX<double> xp(x.size());
  for (Index k = 0; k < x.size(); ++k) xp[m.v_to_pin[static_cast<size_t>(k)]] = x[k];
  return xp;
}

/// A Pinocchio generalized vector (v, q̈ or τ) in unidyn's layout.
template <typename Derived>
VectorX<double> fromPinV(const Mirror& m, const Eigen::MatrixBase<Derived>& xp) {
  VectorX<double> x(xp.size());
  for (Index k = 0; k < xp.size(); ++k) x[k] = xp[m.v_to_pin[static_cast<size_t>(k)]];
  return x;
}

/// A Pinocchio nv × nv matrix (the mass matrix, both triangles filled) in unidyn's layout: rows and columns.
template <typename Derived>
MatrixX<double> fromPinM(const Mirror& m, const Eigen::MatrixBase<Derived>& Mp) {
  const Index n = Mp.rows();
  MatrixX<double> M(n, n);
  for (Index r = 0; r < n; ++r)
    for (Index c = 0; c < n; ++c) M(r, c) = Mp(m.v_to_pin[static_cast<size_t>(r)], m.v_to_pin[static_cast<size_t>(c)]);
  return M;
}

/// A Pinocchio 6 × nv Jacobian ([v; ω] rows, Pinocchio columns) in unidyn's layout.
inline MatrixX<double> toUJacobian(const Mirror& m, const pinocchio::Data::Matrix6x& Jp) {
  MatrixX<double> J(6, Jp.cols());
  for (Index k = 0; k < J.cols(); ++k) {
    J.col(k).head<3>() = Jp.col(m.v_to_pin[static_cast<size_t>(k)]).tail<3>();
    J.col(k).tail<3>() = Jp.col(m.v_to_pin[static_cast<size_t>(k)]).head<3>();
  }
  return J;
}

/// unidyn's per-body external wrenches (body coordinates, about the body origin) as Pinocchio's per-joint ones
/// (each joint's LOCAL frame): the wrenches of the bodies a joint carries, moved into its frame and summed.
/// Entry 0 (the universe: bodies welded to it) is filled too; Pinocchio's rnea and aba read from entry 1 on.
inline std::vector<pinocchio::Force> toPinFext(const Model<double>& um, const Mirror& m,
                                              const std::vector<Force<double>>& fext) {
  if (static_cast<Index>(fext.size()) != um.bodies())
    internal::mirrorFail("toPinFext: " + std::to_string(fext.size()) + " wrenches for " + std::to_string(um.bodies()) +
                       " bodies");
  std::vector<pinocchio::Force> fp(static_cast<size_t>(m.model.njoints), pinocchio::Force::Zero());
  for (Index i = 0; i < um.bodies(); ++i) {
    const size_t b = static_cast<size_t>(i);
    fp[m.joint_of_body[b]] += m.body_in_joint[b].act(toPinForce(fext[b]));
  }
  return fp;
}

/// What Pinocchio welds to the universe (model.inertias[0], about the world origin in world axes): the mass that
/// centerOfMass and computePotentialEnergy leave out and unidyn counts.
inline const pinocchio::Inertia& universeInertia(const Mirror& m) { return m.model.inertias[0]; }

}  // namespace unidyn::pin
