#pragma once
/// Rigid-body coordinate transforms, kept as rotation + translation (never as 6×6 in the fast path).
///
/// A Transform X_AB ("from A to B") describes frame B relative to frame A:
///   E : rotates A-coordinates into B-coordinates (E = R_AB^T, R_AB the axes of B in A),
///   r : position of B's origin in A-coordinates.
/// As a 6×6 motion transform it is X = [E 0; −E r̃  E] (the paper's X, Featherstone's Plücker transform);
/// forces transform with X* = X^{-T}; X^T carries a force from B back to A.

#include <cmath>

#include "unidyn/spatial/motion.hpp"

namespace unidyn {

template <typename S>
struct Transform {
  Matrix3<S> E = Matrix3<S>::Identity();
  Vector3<S> r = Vector3<S>::Zero();

  Transform() = default;
  Transform(const Matrix3<S>& E_, const Vector3<S>& r_) : E(E_), r(r_) {}
  static Transform Identity() { return Transform(); }
  /// From the pose of B in A: axes R (B→A rotation) and origin p (in A).
  static Transform fromPose(const Matrix3<S>& R, const Vector3<S>& p) { return Transform(R.transpose(), p); }
  static Transform translation(const Vector3<S>& p) { return Transform(Matrix3<S>::Identity(), p); }
  static Transform rotation(const Matrix3<S>& R) { return Transform(R.transpose(), Vector3<S>::Zero()); }

  /// Pose of B in A: rotation (axes of B in A-coordinates) and origin.
  Matrix3<S> rotationMatrix() const { return E.transpose(); }
  const Vector3<S>& position() const { return r; }

  /// X V: motion from A- to B-coordinates.
  Motion<S> apply(const Motion<S>& m) const {
    const Vector3<S> w = m.angular();
    return Motion<S>(Vector3<S>(E * w), Vector3<S>(E * (m.linear() - r.cross(w))));
  }
  /// X^{-1} V: motion from B- to A-coordinates.
  Motion<S> applyInverse(const Motion<S>& m) const {
    const Vector3<S> w = E.transpose() * m.angular();
    return Motion<S>(w, Vector3<S>(E.transpose() * m.linear() + r.cross(w)));
  }
  /// X* f = X^{-T} f: force from A- to B-coordinates.
  Force<S> applyForce(const Force<S>& f) const {
    const Vector3<S> fl = f.linear();
    return Force<S>(Vector3<S>(E * (f.angular() - r.cross(fl))), Vector3<S>(E * fl));
  }
  /// X^T f: force from B- back to A-coordinates.
  Force<S> applyTranspose(const Force<S>& f) const {
    const Vector3<S> fl = E.transpose() * f.linear();
    return Force<S>(Vector3<S>(E.transpose() * f.angular() + r.cross(fl)), fl);
  }

  /// X M, column by column, for a 6×k block of motion vectors (Jacobian columns, free modes).
  template <typename In, typename Out>
  void applyColumns(const Eigen::MatrixBase<In>& in, const Eigen::MatrixBase<Out>& out_) const {
    Eigen::MatrixBase<Out>& out = const_cast<Eigen::MatrixBase<Out>&>(out_);
    for (Index k = 0; k < in.cols(); ++k) {
      const Vector3<S> w = in.col(k).template head<3>();
      const Vector3<S> v = in.col(k).template tail<3>();
      out.col(k).template head<3>() = E * w;
      out.col(k).template tail<3>() = E * (v - r.cross(w));
    }
  }

  /// Composition: (X_BC * X_AB) = X_AC.
  Transform operator*(const Transform& X_AB) const {
    return Transform(mul33(E, X_AB.E), Vector3<S>(X_AB.r + X_AB.E.transpose() * r));
  }
  /// X_BA.
  Transform inverse() const { return Transform(E.transpose(), Vector3<S>(-(E * r))); }

  /// 6×6 motion transform [E 0; −E r̃  E].
  Matrix6<S> toMatrix() const {
    Matrix6<S> X = Matrix6<S>::Zero();
    X.template topLeftCorner<3, 3>() = E;
    X.template bottomRightCorner<3, 3>() = E;
    X.template bottomLeftCorner<3, 3>() = -E * skew<S>(r);
    return X;
  }
  /// 6×6 force transform X* = [E  −E r̃; 0 E] = X^{-T}.
  Matrix6<S> toForceMatrix() const {
    Matrix6<S> X = Matrix6<S>::Zero();
    X.template topLeftCorner<3, 3>() = E;
    X.template bottomRightCorner<3, 3>() = E;
    X.template topRightCorner<3, 3>() = -E * skew<S>(r);
    return X;
  }

  template <typename T>
  Transform<T> cast() const { return Transform<T>(E.template cast<T>(), r.template cast<T>()); }
};

}  // namespace unidyn
