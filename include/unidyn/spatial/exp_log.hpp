#pragma once
/// Exponential and logarithm maps of SO(3) and SE(3), for joint transforms and configuration arithmetic.
/// A twist ξ = [ω; v] (angular first) is in body coordinates: pose(t) = pose(0) · exp(t ξ).

#include <cmath>

#include "unidyn/spatial/transform.hpp"

namespace unidyn {

namespace detail {
// Coefficients of Rodrigues' formula and its relatives, with Taylor series near θ = 0.
template <typename S>
struct RodriguesCoefficients {
  S a, b, c;  // sinθ/θ, (1 − cosθ)/θ², (θ − sinθ)/θ³
  explicit RodriguesCoefficients(S theta2) {
    using std::cos;
    using std::sin;
    using std::sqrt;
    if (theta2 < S(1e-8)) {
      a = S(1) - theta2 / S(6);
      b = S(0.5) - theta2 / S(24);
      c = S(1) / S(6) - theta2 / S(120);
    } else {
      const S t = sqrt(theta2);
      a = sin(t) / t;
      b = (S(1) - cos(t)) / theta2;
      c = (t - sin(t)) / (theta2 * t);
    }
  }
};
}  // namespace detail

/// Rotation matrix exp(ω̃).
template <typename S>
Matrix3<S> expSO3(const Vector3<S>& w) {
  const detail::RodriguesCoefficients<S> k(w.squaredNorm());
  const Matrix3<S> W = skew<S>(w);
  return Matrix3<S>::Identity() + k.a * W + k.b * W * W;
}

/// Rotation vector ω with exp(ω̃) = R, |ω| ≤ π; robust near 0 and π (through the quaternion).
template <typename S>
Vector3<S> logSO3(const Matrix3<S>& R) {
  using std::atan2;
  Quaternion<S> q(R);
  if (q.w() < S(0)) q.coeffs() = -q.coeffs();
  const Vector3<S> u = q.vec();
  const S n2 = u.squaredNorm();
  if (n2 < S(1e-16)) return (S(2) / q.w()) * (S(1) - n2 / (S(3) * q.w() * q.w())) * u;
  using std::sqrt;
  const S n = sqrt(n2);
  return (S(2) * atan2(n, q.w()) / n) * u;
}

/// Pose exp(ξ) of a body twist ξ = [ω; v] applied for unit time, as a Transform (parent → moved frame).
template <typename S>
Transform<S> expSE3(const Vector6<S>& xi) {
  const Vector3<S> w = xi.template head<3>(), v = xi.template tail<3>();
  const detail::RodriguesCoefficients<S> k(w.squaredNorm());
  const Matrix3<S> W = skew<S>(w);
  const Matrix3<S> R = Matrix3<S>::Identity() + k.a * W + k.b * W * W;
  const Matrix3<S> V = Matrix3<S>::Identity() + k.b * W + k.c * W * W;
  return Transform<S>::fromPose(R, V * v);
}

/// Twist ξ with expSE3(ξ) = X (X seen as the pose of its target frame in its source frame).
template <typename S>
Vector6<S> logSE3(const Transform<S>& X) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const Matrix3<S> R = X.rotationMatrix();
  const Vector3<S> w = logSO3<S>(R);
  const S t2 = w.squaredNorm();
  const Matrix3<S> W = skew<S>(w);
  // V^{-1} = 1 − W/2 + γ W², γ = (1 − θ sinθ / (2(1 − cosθ))) / θ²
  S gamma;
  if (t2 < S(1e-8)) {
    gamma = S(1) / S(12) + t2 / S(720);
  } else {
    const S t = sqrt(t2);
    gamma = (S(1) - t * sin(t) / (S(2) * (S(1) - cos(t)))) / t2;
  }
  const Matrix3<S> Vinv = Matrix3<S>::Identity() - S(0.5) * W + gamma * W * W;
  Vector6<S> xi;
  xi << w, Vinv * X.r;
  return xi;
}

}  // namespace unidyn
