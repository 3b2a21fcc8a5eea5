#pragma once
/// Input checks shared by the builder and the loaders. Each throws ModelError("unidyn: <what>: <problem>"),
/// with `what` naming the culprit (body, joint, frame, link, file).

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <string>

#include "unidyn/model/model.hpp"

namespace unidyn::validate {

[[noreturn]] inline void fail(const std::string& msg) { throw ModelError("unidyn: " + msg); }

template <typename S>
std::string num(S x) {
  std::ostringstream os;
  os << double(x);
  return os.str();
}

template <typename Derived>
std::string vec(const Eigen::MatrixBase<Derived>& v) {
  std::ostringstream os;
  os << "(";
  for (Index k = 0; k < v.size(); ++k) os << (k ? ", " : "") << double(v[k]);
  os << ")";
  return os.str();
}

template <typename Derived>
void finite(const Eigen::MatrixBase<Derived>& m, const std::string& what) {
  using std::isfinite;
  for (Index c = 0; c < m.cols(); ++c)
    for (Index r = 0; r < m.rows(); ++r)
      if (!isfinite(m(r, c))) fail(what + ": entry (" + std::to_string(r) + ", " + std::to_string(c) + ") is not finite");
}

/// Symmetric positive semi-definite (spring and damper matrices).
template <typename S>
void positiveSemiDefinite(const Matrix6<S>& K, const std::string& what) {
  finite(K, what);
  if (!(K - K.transpose()).isZero(S(1e-9) * (S(1) + K.norm()))) fail(what + " is not symmetric");
  Eigen::SelfAdjointEigenSolver<Matrix6<S>> es(K);
  if (es.eigenvalues().minCoeff() < -S(1e-9) * (S(1) + K.norm())) fail(what + " is not positive semi-definite");
}

/// A rigid transform: finite, rotation orthonormal with determinant +1.
template <typename S>
void transform(const Transform<S>& X, const std::string& what) {
  finite(X.E, what + " rotation");
  finite(X.r, what + " translation");
  const S err = (X.E * X.E.transpose() - Matrix3<S>::Identity()).norm();
  if (!(err <= S(1e-9)) || X.E.determinant() < S(0))
    fail(what + ": rotation is not orthonormal with determinant +1 (|E E^T − 1| = " + num(err) +
         ", det = " + num(X.E.determinant()) + ")");
}

/// A physical rigid-body inertia: finite, m > 0, symmetric, rotational inertia about the COM positive definite
/// and obeying the triangle inequality. With `degenerate`, the limits of physical bodies also pass: exactly zero
/// inertia (a massless body), and a positive semi-definite rotational inertia (a point mass, a thin rod).
template <typename S>
void inertia(const RigidInertia<S>& M, const std::string& what, bool degenerate = false) {
  using std::isfinite;
  if (degenerate && M.mass == S(0) && M.h.isZero(S(0)) && M.I.isZero(S(0))) return;
  if (!isfinite(M.mass)) fail(what + ": mass is not finite");
  if (!(M.mass > S(0))) fail(what + ": mass must be positive, got " + num(M.mass));
  finite(M.h, what + ": first moment of mass");
  finite(M.I, what + ": rotational inertia");
  const S scale = S(1) + M.I.norm();
  if (!(M.I - M.I.transpose()).isZero(S(1e-9) * scale)) fail(what + ": rotational inertia is not symmetric");
  const Matrix3<S> Ic = M.inertiaAboutCom();
  Eigen::SelfAdjointEigenSolver<Matrix3<S>> es(Matrix3<S>(S(0.5) * (Ic + Ic.transpose())));
  const Vector3<S> l = es.eigenvalues();  // ascending
  if (degenerate ? !(l[0] >= -S(1e-12) * scale) : !(l[0] > S(1e-12) * scale))
    fail(what + ": rotational inertia about the centre of mass is not positive " + (degenerate ? "semi-" : "") +
         "definite (principal moments " + vec(l) + ")");
  if (l[0] + l[1] < l[2] * (S(1) - S(1e-9)))
    fail(what + ": principal moments " + vec(l) + " violate the triangle inequality (" + num(l[0]) + " + " + num(l[1]) +
         " < " + num(l[2]) + ")");
}

}  // namespace unidyn::validate
