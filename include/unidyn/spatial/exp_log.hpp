#pragma once
/// Exponential and logarithm maps of SO(3) and SE(3), for joint transforms and configuration arithmetic, and their
/// Jacobians. A twist ξ = [ω; v] (angular first) is in body coordinates: pose(t) = pose(0) · exp(t ξ).
///
/// Jacobians (right, as the body-coordinate velocities of the joints need them): exp(ξ + δ) = exp(ξ) exp(J_r(ξ) δ)
/// to first order, so for Δx(t) = log(X₀⁻¹ X(t)) with Ẋ = X V̂ (V in body coordinates) d/dt Δx = J_r⁻¹(Δx) V. The
/// left ones are J_l(ξ) = J_r(−ξ). With Ω = ω̃, θ = |ω|: J_r(ω) = 1 − b Ω + c Ω², J_r⁻¹(ω) = 1 + ½ Ω + γ Ω²; for
/// SE(3) J_r(ξ) = [J_r(ω) 0; Q_r(ξ) J_r(ω)] (Barfoot, State Estimation for Robotics, §7.1.5, in our angular-first
/// order). Coefficients near θ = 0 come from their Taylor series (below θ = 1) to keep full precision.

#include <cmath>
#include <type_traits>

#include "unidyn/spatial/transform.hpp"

namespace unidyn {

namespace detail {
// atan2 in scalar S: std::atan2 for an arithmetic type; for an AutoDiffScalar the value's atan2 and the chain rule in
// S's own derivative type (Eigen's atan2 of an AutoDiffScalar returns one with a dynamic, heap-allocated derivative).
template <typename S>
S atan2Scalar(const S& y, const S& x) {
  if constexpr (std::is_arithmetic_v<S>) {
    return std::atan2(y, x);
  } else {
    const auto yv = y.value(), xv = x.value();
    using D = typename S::DerType;
    return S(atan2Scalar(yv, xv), D((y.derivatives() * xv - x.derivatives() * yv) / (xv * xv + yv * yv)));
  }
}

// Σ_{m<10} (−x)^m (m + 1)^k / (2m + p)! for x = θ² < 1, k = 0 or 1 (the first omitted term is < 1e-19 of the sum).
template <typename S>
S rodriguesSeries(S x, int p, int k = 0) {
  S f = S(1);
  for (int i = 2; i <= p; ++i) f *= S(i);
  S t = S(1) / f, sum = t;  // t = (−x)^m / (2m + p)!
  for (int m = 1; m < 10; ++m) {
    t *= -x / S((2 * m + p - 1) * (2 * m + p));
    sum += k ? S(m + 1) * t : t;
  }
  return sum;
}

// Coefficients of Rodrigues' formula and its relatives, from θ²; Taylor series below θ = 1, where the closed forms
// lose digits to cancellation.
template <typename S>
struct RodriguesCoefficients {
  S a, b, c;  // sinθ/θ, (1 − cosθ)/θ², (θ − sinθ)/θ³
  explicit RodriguesCoefficients(S theta2) {
    using std::cos;
    using std::sin;
    using std::sqrt;
    if (theta2 < S(1)) {
      a = rodriguesSeries(theta2, 1);
      b = rodriguesSeries(theta2, 2);
      c = rodriguesSeries(theta2, 3);
    } else {
      const S t = sqrt(theta2), h = sin(t / S(2));
      a = sin(t) / t;
      b = S(2) * h * h / theta2;
      c = (t - sin(t)) / (theta2 * t);
    }
  }
};

// The further coefficients of the Jacobians: Q_r's d and e (Barfoot's third and fourth), and γ of J_r⁻¹.
template <typename S>
struct JacobianCoefficients : RodriguesCoefficients<S> {
  S d, e, gamma;  // (θ² + 2cosθ − 2)/(2θ⁴), (2θ − 3 sinθ + θ cosθ)/(2θ⁵), (1 − (θ/2) cot(θ/2))/θ²
  explicit JacobianCoefficients(S theta2) : RodriguesCoefficients<S>(theta2) {
    using std::cos;
    using std::sin;
    using std::sqrt;
    if (theta2 < S(1)) {
      d = rodriguesSeries(theta2, 4);
      e = rodriguesSeries(theta2, 5, 1);
      gamma = rodriguesSeries(theta2, 4, 1) / this->b;  // ((2 − 2cosθ − θ sinθ)/θ⁴) / (2b)
    } else {
      const S t = sqrt(theta2), h = sin(t / S(2)), s = sin(t);
      d = (theta2 - S(4) * h * h) / (S(2) * theta2 * theta2);
      e = (S(2) * t - S(3) * s + t * cos(t)) / (S(2) * theta2 * theta2 * t);
      gamma = (S(4) * h * h - t * s) / (S(4) * h * h * theta2);  // singular at θ = 2π, beyond log's range
    }
  }
};

// Q_r(ξ), the lower-left block of the SE(3) right Jacobian: Barfoot's Q_l(−ξ).
template <typename S>
Matrix3<S> rightJacobianQSE3(const Vector6<S>& xi, const JacobianCoefficients<S>& k) {
  const Matrix3<S> W = skew<S>(Vector3<S>(xi.template head<3>())), V = skew<S>(Vector3<S>(xi.template tail<3>()));
  const Matrix3<S> WV = W * V, VW = V * W, WVW = WV * W, WWV = W * WV, VWW = VW * W;
  return S(-0.5) * V + k.c * (WV + VW - WVW) + k.d * (S(3) * WVW - WWV - VWW) + k.e * (WVW * W + W * WVW);
}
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
  Quaternion<S> q(R);
  if (q.w() < S(0)) q.coeffs() = -q.coeffs();
  const Vector3<S> u = q.vec();
  const S n2 = u.squaredNorm();
  if (n2 < S(1e-16)) return (S(2) / q.w()) * (S(1) - n2 / (S(3) * q.w() * q.w())) * u;
  using std::sqrt;
  const S n = sqrt(n2);
  return (S(2) * detail::atan2Scalar(n, q.w()) / n) * u;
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
  const Matrix3<S> R = X.rotationMatrix();
  const Vector3<S> w = logSO3<S>(R);
  const Matrix3<S> W = skew<S>(w);
  const detail::JacobianCoefficients<S> k(w.squaredNorm());
  const Matrix3<S> Vinv = Matrix3<S>::Identity() - S(0.5) * W + k.gamma * W * W;  // V⁻¹ = J_l⁻¹(ω)
  Vector6<S> xi;
  xi << w, Vinv * X.r;
  return xi;
}

// J_r(ω): exp(ω + δ) = exp(ω) exp(J_r(ω) δ) to first order, i.e. d log(exp(ω)⁻¹ exp(ω + δ))/dδ at δ = 0
template <typename S>
Matrix3<S> rightJacobianSO3(const Vector3<S>& w) {
  const detail::RodriguesCoefficients<S> k(w.squaredNorm());
  const Matrix3<S> W = skew<S>(w);
  return Matrix3<S>::Identity() - k.b * W + k.c * W * W;
}

// J_r⁻¹(ω): d log(exp(ω) exp(δ))/dδ at δ = 0
template <typename S>
Matrix3<S> rightJacobianInverseSO3(const Vector3<S>& w) {
  const detail::JacobianCoefficients<S> k(w.squaredNorm());
  const Matrix3<S> W = skew<S>(w);
  return Matrix3<S>::Identity() + S(0.5) * W + k.gamma * W * W;
}

// J_r(ξ) of SE(3), ξ = [ω; v]: exp(ξ + δ) = exp(ξ) exp(J_r(ξ) δ) to first order; [J_r(ω) 0; Q_r(ξ) J_r(ω)]
template <typename S>
Matrix6<S> rightJacobianSE3(const Vector6<S>& xi) {
  const detail::JacobianCoefficients<S> k(xi.template head<3>().squaredNorm());
  const Matrix3<S> W = skew<S>(Vector3<S>(xi.template head<3>()));
  const Matrix3<S> Jw = Matrix3<S>::Identity() - k.b * W + k.c * W * W;
  Matrix6<S> J;
  J << Jw, Matrix3<S>::Zero(), detail::rightJacobianQSE3<S>(xi, k), Jw;
  return J;
}

// J_r⁻¹(ξ) of SE(3): d log(exp(ξ) exp(δ))/dδ at δ = 0; [J_r⁻¹(ω) 0; −J_r⁻¹(ω) Q_r(ξ) J_r⁻¹(ω) J_r⁻¹(ω)]
template <typename S>
Matrix6<S> rightJacobianInverseSE3(const Vector6<S>& xi) {
  const detail::JacobianCoefficients<S> k(xi.template head<3>().squaredNorm());
  const Matrix3<S> W = skew<S>(Vector3<S>(xi.template head<3>()));
  const Matrix3<S> Ji = Matrix3<S>::Identity() + S(0.5) * W + k.gamma * W * W;
  Matrix6<S> J;
  J << Ji, Matrix3<S>::Zero(), -(Ji * detail::rightJacobianQSE3<S>(xi, k) * Ji), Ji;
  return J;
}

}  // namespace unidyn
