#pragma once
/// Joints: the closed set of joint types and their kinematics, the one home of every rule that depends on the joint
/// type (with model/joint_configuration.hpp for the configuration manifold): jointTransform (Featherstone's jcalc),
/// linkTransform and its in-place form with the aligned-joint fast paths, jointMotion (Φ x), jointProject (Φ^T f),
/// jointFreeModesIn (Φ in another body's coordinates). Algorithms and tools call these; none tests Joint::type.
///
/// A joint connects its predecessor frame (fixed in the parent body) to the child body frame. Every joint's
/// free-mode matrix Φ is constant in child coordinates, so the relative twist is Φ v and Φ̇ = 0:
///   revolute    q = θ,                       v = θ̇,                Φ = [a; 0]
///   prismatic   q = d,                       v = ḋ,                Φ = [0; a]
///   helical     q = θ, translation p θ a,    v = θ̇,                Φ = [a; p a]
///   spherical   q = quaternion (x y z w),    v = ω (child coords),  Φ = [1; 0]
///   planar      q = (x, y, θ) in the xy plane of the predecessor, v = (vx, vy, ω) in child coords
///   free        q = (position in parent, quaternion x y z w),  v = [ω; v] twist in child coords, Φ = 1
///   general     q ∈ ℝ^d with constant Φ (6 × d) whose columns commute (translations, and rotations or screws
///               about one common axis), pose exp(Φ q)
///   fixed       no coordinates.
/// Φᶜ (6 × (6 − d)) spans the constrained modes: Φᶜ^T Φ = 0 and [Φ Φᶜ] has full rank.

#include <cmath>
#include <string>

#include "unidyn/spatial/exp_log.hpp"
#include "unidyn/spatial/sincos.hpp"

namespace unidyn {

enum class JointType { Fixed, Revolute, Prismatic, Helical, Spherical, Planar, Free, General };

inline const char* toString(JointType t) {
  switch (t) {
    case JointType::Fixed: return "fixed";
    case JointType::Revolute: return "revolute";
    case JointType::Prismatic: return "prismatic";
    case JointType::Helical: return "helical";
    case JointType::Spherical: return "spherical";
    case JointType::Planar: return "planar";
    case JointType::Free: return "free";
    case JointType::General: return "general";
  }
  return "unknown";
}

template <typename S>
struct Joint {
  JointType type = JointType::Fixed;
  int nq = 0;                             // configuration coordinates
  int nv = 0;                             // degrees of freedom d
  Vector3<S> axis = Vector3<S>::Zero();   // revolute, prismatic, helical (unit, joint-frame coordinates)
  S pitch = S(0);                         // helical: translation per radian
  Matrix6<S> Phi = Matrix6<S>::Zero();    // free modes Φ, first nv columns (child coordinates)
  Matrix6<S> PhiC = Matrix6<S>::Zero();   // constrained modes Φᶜ, first 6 − nv columns (set by the builder)
  int axis_index = -1;                    // revolute, prismatic: 0, 1, 2 when axis = ±x, ±y, ±z exactly, else −1
  S axis_sign = S(1);                     // the sign of that axis
  int mode_index = -1;                    // one-DoF joints with Φ = axis_sign · e_k: k (aligned revolute: the axis,
                                          // aligned prismatic: 3 + the axis), else −1; the recursions' column selection

  /// A revolute joint about ±x, ±y or ±z of its child frame (mode_index 0–2): the link transform's rotation is an
  /// elementary one, the joint's sin and cos all it needs.
  bool isAlignedRevolute() const { return static_cast<unsigned>(mode_index) < 3u; }

  /// Recomputes axis_index and axis_sign from axis (the builder calls it after normalising the axis).
  void classifyAxis() {
    axis_index = -1;
    axis_sign = S(1);
    mode_index = -1;
    if (!hasAxis()) return;
    for (int k = 0; k < 3; ++k)
      if ((axis[k] == S(1) || axis[k] == S(-1)) && axis[(k + 1) % 3] == S(0) && axis[(k + 2) % 3] == S(0)) {
        axis_index = k;
        axis_sign = axis[k];
      }
    if (axis_index >= 0 && type == JointType::Revolute) mode_index = axis_index;
    if (axis_index >= 0 && type == JointType::Prismatic) mode_index = 3 + axis_index;
  }

  static Joint fixed() { return Joint(); }
  static Joint revolute(const Vector3<S>& a) { return screw(JointType::Revolute, a, S(0), S(1), S(0)); }
  static Joint prismatic(const Vector3<S>& a) { return screw(JointType::Prismatic, a, S(0), S(0), S(1)); }
  static Joint helical(const Vector3<S>& a, S pitch) { return screw(JointType::Helical, a, pitch, S(1), pitch); }
  static Joint spherical() {
    Joint j = withDofs(JointType::Spherical, 4, 3);
    j.Phi.template topLeftCorner<3, 3>().setIdentity();
    return j;
  }
  static Joint planar() {
    Joint j = withDofs(JointType::Planar, 3, 3);
    j.Phi(3, 0) = S(1);  // vx
    j.Phi(4, 1) = S(1);  // vy
    j.Phi(2, 2) = S(1);  // ω about z
    return j;
  }
  static Joint free() {
    Joint j = withDofs(JointType::Free, 7, 6);
    j.Phi.setIdentity();
    return j;
  }
  /// Custom joint with a constant free-mode matrix (6 × d, d ≤ 6); checked by the builder.
  template <typename Derived>
  static Joint general(const Eigen::MatrixBase<Derived>& Phi) {
    const int d = static_cast<int>(Phi.cols());
    Joint j = withDofs(JointType::General, d, d);
    if (Phi.rows() == 6 && d <= 6) j.Phi.leftCols(d) = Phi.template cast<S>();
    else j.nv = j.nq = -1;  // rejected by the builder with the offending size
    return j;
  }

  bool hasAxis() const {
    return type == JointType::Revolute || type == JointType::Prismatic || type == JointType::Helical;
  }
  /// Helical joints carry a pitch (translation per radian); no other joint has one.
  bool hasPitch() const { return type == JointType::Helical; }
  /// Where the joint's unit quaternion (x y z w) starts in its nq coordinates: 0 (spherical), 3 (free, after the
  /// position), or −1 when it has none.
  int quaternionOffset() const {
    return type == JointType::Spherical ? 0 : type == JointType::Free ? 3 : -1;
  }
  /// The same joint in scalar T (Model::cast): every field converted, the axis class kept as it was classified in S
  /// (an axis that is exactly ±e_k stays so in any scalar wide enough for double's values).
  template <typename T>
  Joint<T> cast() const {
    Joint<T> j;
    j.type = type;
    j.nq = nq;
    j.nv = nv;
    j.axis = axis.template cast<T>();
    j.pitch = T(pitch);
    j.Phi = Phi.template cast<T>();
    j.PhiC = PhiC.template cast<T>();
    j.axis_index = axis_index;
    j.axis_sign = T(axis_sign);
    j.mode_index = mode_index;
    return j;
  }

  /// Sets the axis of a revolute, prismatic or helical joint (normalised) and the free mode and axis class that
  /// follow from it.
  void setAxis(const Vector3<S>& a) {
    axis = a.normalized();
    const S rot = type == JointType::Prismatic ? S(0) : S(1);
    const S lin = type == JointType::Revolute ? S(0) : type == JointType::Prismatic ? S(1) : pitch;
    Phi.col(0) << rot * axis, lin * axis;
    classifyAxis();
  }

 private:
  static Joint withDofs(JointType t, int nq, int nv) {
    Joint j;
    j.type = t;
    j.nq = nq;
    j.nv = nv;
    return j;
  }
  static Joint screw(JointType t, const Vector3<S>& a, S pitch, S rot, S lin) {
    Joint j = withDofs(t, 1, 1);
    j.axis = a;
    j.pitch = pitch;
    j.Phi.col(0) << rot * a, lin * a;
    j.classifyAxis();
    return j;
  }
};

/// Φ x: the motion produced by the joint's velocities or accelerations x (nv values). Fixed-size paths for the
/// common joints; the general joint multiplies its free-mode matrix.
template <typename S, typename Derived>
Motion<S> jointMotion(const Joint<S>& j, const Eigen::MatrixBase<Derived>& x) {
  switch (j.nv) {
    case 0: return Motion<S>::Zero();
    case 1: return Motion<S>(Vector6<S>(j.Phi.col(0) * x[0]));
    case 6: return Motion<S>(Vector6<S>(x.template head<6>()));  // only the free joint has 6 DoF: Φ = 1
    default:
      if (j.type == JointType::Spherical) return Motion<S>(Vector3<S>(x[0], x[1], x[2]), Vector3<S>::Zero());
      Vector6<S> m = Vector6<S>::Zero();
      for (int k = 0; k < j.nv; ++k) m += j.Phi.col(k) * x[k];
      return Motion<S>(m);
  }
}

/// out = Φ^T f: a wrench projected onto the joint's free modes (nv values).
template <typename S, typename Out>
void jointProject(const Joint<S>& j, const Vector6<S>& f, const Eigen::MatrixBase<Out>& out_) {
  auto& out = const_cast<Eigen::MatrixBase<Out>&>(out_);
  switch (j.nv) {
    case 0: return;
    case 1: out[0] = j.Phi.col(0).dot(f); return;
    case 6: out = f; return;
    default:
      if (j.type == JointType::Spherical) {
        out = f.template head<3>();
        return;
      }
      for (int k = 0; k < j.nv; ++k) out[k] = j.Phi.col(k).dot(f);
  }
}

/// X_J(q): the joint's motion transform from its predecessor frame to the child frame (jcalc).
/// qj: the joint's nq coordinates.
template <typename S, typename Derived>
Transform<S> jointTransform(const Joint<S>& j, const Eigen::MatrixBase<Derived>& qj) {
  switch (j.type) {
    case JointType::Fixed:
      return Transform<S>::Identity();
    case JointType::Revolute:
    case JointType::Helical: {
      S s, c;
      sinCos(S(qj[0]), s, c);
      const Vector3<S>& a = j.axis;
      // R = c 1 + s ã + (1 − c) a a^T; E = R^T
      const Matrix3<S> R = c * Matrix3<S>::Identity() + s * skew<S>(a) + (S(1) - c) * a * a.transpose();
      return Transform<S>(R.transpose(), Vector3<S>(j.pitch * qj[0] * a));
    }
    case JointType::Prismatic:
      return Transform<S>::translation(Vector3<S>(qj[0] * j.axis));
    case JointType::Spherical: {
      const Quaternion<S> quat(qj[3], qj[0], qj[1], qj[2]);
      return Transform<S>(quat.toRotationMatrix().transpose(), Vector3<S>::Zero());
    }
    case JointType::Planar: {
      S s, c;
      sinCos(S(qj[2]), s, c);
      Matrix3<S> E;
      E << c, s, S(0), -s, c, S(0), S(0), S(0), S(1);
      return Transform<S>(E, Vector3<S>(qj[0], qj[1], S(0)));
    }
    case JointType::Free: {
      const Quaternion<S> quat(qj[6], qj[3], qj[4], qj[5]);
      return Transform<S>(quat.toRotationMatrix().transpose(), Vector3<S>(qj[0], qj[1], qj[2]));
    }
    case JointType::General: {
      Vector6<S> xi = Vector6<S>::Zero();
      for (int k = 0; k < j.nv; ++k) xi += j.Phi.col(k) * qj[k];
      return expSE3<S>(xi);
    }
  }
  return Transform<S>::Identity();
}

/// The link transform of a revolute joint about ±x, ±y or ±z (axis_index ≥ 0) from s = sin θ and c = cos θ: E_J =
/// R_a(θ)^T turns rows b and d of X_T's rotation (the two others, cyclic) by θ (by −θ for a negative axis) and keeps
/// its origin. out must not alias X_T.
template <typename S>
UNIDYN_INLINE void alignedRevoluteLinkTransformInto(const Joint<S>& j, const S& s_theta, const S& c,
                                                    const Transform<S>& X_T, Transform<S>& out) {
  const S s = s_theta * j.axis_sign;
  const int a = j.axis_index, b = (a + 1) % 3, d = (a + 2) % 3;
  for (int col = 0; col < 3; ++col) {
    out.E(a, col) = X_T.E(a, col);
    out.E(b, col) = c * X_T.E(b, col) + s * X_T.E(d, col);
    out.E(d, col) = c * X_T.E(d, col) - s * X_T.E(b, col);
  }
  out.r = X_T.r;
}

/// The paper's link transform ⁱ⁻¹ᵢX = X_J(q) X_T, parent → body, for joint j with placement X_T, into out (which
/// must not alias X_T), composed without a general 3 × 3 product where the joint allows it: a revolute joint about
/// ±x, ±y or ±z only mixes two rows of X_T's rotation and keeps its origin, a prismatic joint only moves the origin,
/// a fixed joint is X_T. Written in place: the recursions call it once per body, and a Transform returned by value
/// costs a copy there.
template <typename S, typename Derived>
void linkTransformInto(const Joint<S>& j, const Eigen::MatrixBase<Derived>& qj, const Transform<S>& X_T,
                       Transform<S>& out) {
  switch (j.type) {
    case JointType::Fixed:
      out = X_T;
      return;
    case JointType::Revolute:
      if (j.axis_index >= 0) {
        S s, c;
        sinCos(S(qj[0]), s, c);
        alignedRevoluteLinkTransformInto(j, s, c, X_T, out);
        return;
      }
      break;
    case JointType::Prismatic:
      out.E = X_T.E;
      out.r = X_T.r + X_T.E.transpose() * (qj[0] * j.axis);
      return;
    default:
      break;
  }
  out = jointTransform(j, qj) * X_T;
}

/// The same, returned.
template <typename S, typename Derived>
Transform<S> linkTransform(const Joint<S>& j, const Eigen::MatrixBase<Derived>& qj, const Transform<S>& X_T) {
  Transform<S> X;
  linkTransformInto(j, qj, X_T, X);
  return X;
}

namespace detail {
template <typename S, typename Out>
void jointFreeModesGeneral(const Joint<S>& j, const Transform<S>& X, Out& out) {
  for (int k = 0; k < j.nv; ++k) out.col(k) = X.applyInverse(Motion<S>(Vector6<S>(j.Phi.col(k)))).data;
}
}  // namespace detail

/// The joint's free modes in the coordinates of another frame A, at A's origin: out.col(k) = X^{-1} Φ_k, with X the
/// transform A → child body (crba's base-coordinate Φ', X = X_base). An aligned joint's mode (Φ = ±e_k) is a row of
/// E: [ω; r × ω] with ω = ±E.row(k) (revolute), [0; ±E.row(k − 3)] (prismatic), no 6 × 6 product; that case is
/// written out here and the general one kept apart, so that this stays small enough for GCC to inline (out of line,
/// the call was a tenth of Panda's CRBA).
template <typename S, typename Out>
void jointFreeModesIn(const Joint<S>& j, const Transform<S>& X, const Eigen::MatrixBase<Out>& out_) {
  auto& out = const_cast<Eigen::MatrixBase<Out>&>(out_);
  if (j.mode_index < 0) {
    detail::jointFreeModesGeneral(j, X, out);
    return;
  }
  const int a = j.mode_index % 3;
  const S w0 = j.axis_sign * X.E(a, 0), w1 = j.axis_sign * X.E(a, 1), w2 = j.axis_sign * X.E(a, 2);
  if (j.mode_index < 3) {
    out(0, 0) = w0, out(1, 0) = w1, out(2, 0) = w2;
    out(3, 0) = X.r[1] * w2 - X.r[2] * w1, out(4, 0) = X.r[2] * w0 - X.r[0] * w2, out(5, 0) = X.r[0] * w1 - X.r[1] * w0;
  } else {
    out(0, 0) = S(0), out(1, 0) = S(0), out(2, 0) = S(0);
    out(3, 0) = w0, out(4, 0) = w1, out(5, 0) = w2;
  }
}

}  // namespace unidyn
