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
  os << detail::valueAsDouble(x);
  return os.str();
}

template <typename Derived>
std::string vec(const Eigen::MatrixBase<Derived>& v) {
  std::ostringstream os;
  os << "(";
  for (Index k = 0; k < v.size(); ++k) os << (k ? ", " : "") << detail::valueAsDouble(v[k]);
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
  // dynamic size on purpose: the 6 × 6 solver is another ~3 s of compile time wherever a model is built
  Eigen::SelfAdjointEigenSolver<MatrixX<S>> es(K);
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

/// Violations of physical consistency below this fraction of tr I are rounding (model/inertia_check.hpp).
constexpr double kInertiaTolerance = 1e-9;

/// What makes M (finite, m ≥ 0) physically inconsistent, "" if nothing: m > 0 and the rotational inertia about the
/// centre of mass positive definite, obeying the triangle inequality. With `degenerate`, the limits of physical
/// bodies also pass: exactly zero inertia (a massless body) and a positive semi-definite rotational inertia (a point
/// mass, a thin rod). Relative to the scale tr I (about the body origin, = tr Ī + 2 m |c|², what the parallel-axis
/// shifts round at): rounding never counts.
template <typename S>
std::string inertiaViolation(const RigidInertia<S>& M, bool degenerate = true) {
  using std::abs;
  if (M.mass == S(0)) {
    if (!degenerate) return "mass must be positive, got 0";
    if (M.h.isZero(S(0)) && M.I.isZero(S(0))) return "";
    return "mass 0 with rotational inertia " + vec(Vector3<S>(M.I.diagonal())) +
           " on the diagonal (a massless link has no inertia)";
  }
  const S scale = abs(M.I.trace());
  const Matrix3<S> Ic = M.inertiaAboutCom();
  Eigen::SelfAdjointEigenSolver<Matrix3<S>> es(Matrix3<S>(S(0.5) * (Ic + Ic.transpose())));
  const Vector3<S> l = es.eigenvalues();  // ascending
  if (degenerate ? l[0] < -S(kInertiaTolerance) * scale : !(l[0] > S(1e-12) * scale))
    return std::string("rotational inertia about the centre of mass is not positive ") + (degenerate ? "semi-" : "") +
           "definite (principal moments " + vec(l) + ")";
  if (l[0] + l[1] < l[2] - S(kInertiaTolerance) * scale)
    return "principal moments " + vec(l) + " violate the triangle inequality (" + num(l[0]) + " + " + num(l[1]) +
           " < " + num(l[2]) + ")";
  return "";
}

/// A rigid-body inertia: finite, m > 0 (m ≥ 0 with `degenerate`), symmetric, and unless `consistent` is false,
/// physically consistent (inertiaViolation).
template <typename S>
void inertia(const RigidInertia<S>& M, const std::string& what, bool degenerate = false, bool consistent = true) {
  using std::isfinite;
  if (degenerate && M.mass == S(0) && M.h.isZero(S(0)) && M.I.isZero(S(0))) return;
  if (!isfinite(M.mass)) fail(what + ": mass is not finite");
  if (M.mass < S(0) || (!degenerate && !(M.mass > S(0)))) fail(what + ": mass must be positive, got " + num(M.mass));
  finite(M.h, what + ": first moment of mass");
  finite(M.I, what + ": rotational inertia");
  if (!(M.I - M.I.transpose()).isZero(S(1e-9) * (S(1) + M.I.norm()))) fail(what + ": rotational inertia is not symmetric");
  if (!consistent) return;
  const std::string v = inertiaViolation(M, degenerate);
  if (!v.empty()) fail(what + ": " + v);
}

}  // namespace unidyn::validate
