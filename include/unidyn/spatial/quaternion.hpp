#pragma once
/// Unit quaternions as the joints store them in q: (x, y, z, w) at an offset. The exponential keeps the sign
/// continuous with the identity; random ones are uniform on SO(3) (Shoemake).

#include <cmath>
#include <random>

#include "unidyn/spatial/types.hpp"

namespace unidyn {

namespace detail {

template <typename S, typename Q>
Quaternion<S> readQuaternion(const Eigen::MatrixBase<Q>& q, Index at) {
  return Quaternion<S>(q[at + 3], q[at], q[at + 1], q[at + 2]);
}
template <typename S, typename Q>
void writeQuaternion(const Quaternion<S>& quat, const Eigen::MatrixBase<Q>& q_, Index at) {
  auto& q = const_cast<Eigen::MatrixBase<Q>&>(q_);
  q[at] = quat.x(); q[at + 1] = quat.y(); q[at + 2] = quat.z(); q[at + 3] = quat.w();
}
/// Unit quaternion of the rotation exp(ω̃), keeping the sign continuous with ω = 0.
template <typename S>
Quaternion<S> quaternionExp(const Vector3<S>& w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const S t2 = w.squaredNorm();
  if (t2 < S(1e-12)) {
    Quaternion<S> d(S(1) - t2 / S(8), w.x() / S(2), w.y() / S(2), w.z() / S(2));
    return d.normalized();
  }
  const S t = sqrt(t2);
  const Vector3<S> u = (sin(t / S(2)) / t) * w;
  return Quaternion<S>(cos(t / S(2)), u.x(), u.y(), u.z());
}
template <typename S>
bool isFinite(S x) { using std::isfinite; return isfinite(x); }

}  // namespace detail

/// Uniformly distributed unit quaternion (Shoemake).
template <typename S, typename Rng>
Quaternion<S> randomQuaternion(Rng& rng) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const S u1 = S(U(rng)), u2 = S(U(rng)) * S(2 * M_PI), u3 = S(U(rng)) * S(2 * M_PI);
  const S a = sqrt(S(1) - u1), b = sqrt(u1);
  return Quaternion<S>(b * cos(u3), a * sin(u2), a * cos(u2), b * sin(u3));
}

}  // namespace unidyn
