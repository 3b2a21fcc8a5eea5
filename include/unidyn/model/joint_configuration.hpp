#pragma once
/// The configuration manifold of one joint, with model/joint.hpp the home of every rule that depends on the joint
/// type: neutral configuration, q ⊕ v (jointIntegrate), q₁ ⊖ q₀ (jointDifference), random configurations.
/// Quaternions are stored (x, y, z, w) at Joint::quaternionOffset(). For spherical, planar and free joints v is the
/// child-frame velocity, so q ⊕ v = pose · exp(v). integrate(q, difference(q, q1)) = q1 (up to rounding; for planar
/// and scalar joints exactly in the angle).

#include <cmath>
#include <random>

#include "unidyn/model/joint.hpp"
#include "unidyn/spatial/quaternion.hpp"

namespace unidyn {

/// One joint's neutral configuration into qj (size nq).
template <typename S, typename Q>
void jointNeutral(const Joint<S>& j, const Eigen::MatrixBase<Q>& qj_) {
  auto& qj = const_cast<Eigen::MatrixBase<Q>&>(qj_);
  qj.setZero();
  if (j.quaternionOffset() >= 0) qj[j.quaternionOffset() + 3] = S(1);  // w = 1
}

/// One joint: out = q ⊕ v.
template <typename S, typename Q, typename V, typename Out>
void jointIntegrate(const Joint<S>& j, const Eigen::MatrixBase<Q>& q, const Eigen::MatrixBase<V>& v,
                    const Eigen::MatrixBase<Out>& out_) {
  auto& out = const_cast<Eigen::MatrixBase<Out>&>(out_);
  switch (j.type) {
    case JointType::Spherical: {
      Quaternion<S> r = detail::readQuaternion<S>(q, 0) * detail::quaternionExp<S>(Vector3<S>(v[0], v[1], v[2]));
      detail::writeQuaternion<S>(r.normalized(), out, 0);
      return;
    }
    case JointType::Planar: {
      Vector6<S> xi;
      xi << S(0), S(0), v[2], v[0], v[1], S(0);
      const Vector3<S> dp = expSE3<S>(xi).r;  // displacement in the current child frame
      using std::cos;
      using std::sin;
      const S c = cos(q[2]), s = sin(q[2]);
      out[0] = q[0] + c * dp.x() - s * dp.y();
      out[1] = q[1] + s * dp.x() + c * dp.y();
      out[2] = q[2] + v[2];
      return;
    }
    case JointType::Free: {
      const Quaternion<S> quat = detail::readQuaternion<S>(q, 3);
      const Vector3<S> dp = expSE3<S>(Vector6<S>(v.template head<6>())).r;
      out.template head<3>() = q.template head<3>() + quat.toRotationMatrix() * dp;
      const Quaternion<S> r = quat * detail::quaternionExp<S>(Vector3<S>(v[0], v[1], v[2]));
      detail::writeQuaternion<S>(r.normalized(), out, 3);
      return;
    }
    default:
      out = q + v;  // scalar coordinates (fixed: both empty)
  }
}

/// One joint: out = q1 ⊖ q0, the velocity that carries q0 to q1 in unit time.
template <typename S, typename Q0, typename Q1, typename Out>
void jointDifference(const Joint<S>& j, const Eigen::MatrixBase<Q0>& q0, const Eigen::MatrixBase<Q1>& q1,
                     const Eigen::MatrixBase<Out>& out_) {
  auto& out = const_cast<Eigen::MatrixBase<Out>&>(out_);
  switch (j.type) {
    case JointType::Spherical: {
      const Quaternion<S> d = detail::readQuaternion<S>(q0, 0).conjugate() * detail::readQuaternion<S>(q1, 0);
      out = logSO3<S>(d.toRotationMatrix());
      return;
    }
    case JointType::Planar: {
      using std::cos;
      using std::sin;
      const S w = q1[2] - q0[2];  // unwrapped, so integrate(q0, ·) returns q1's angle exactly
      const S c = cos(q0[2]), s = sin(q0[2]);
      const Vector3<S> dp(c * (q1[0] - q0[0]) + s * (q1[1] - q0[1]), -s * (q1[0] - q0[0]) + c * (q1[1] - q0[1]), S(0));
      const detail::RodriguesCoefficients<S> k(w * w);
      // in-plane block of V(ω) = 1 + b W + c W²: [1 − c ω², −b ω; b ω, 1 − c ω²]
      const S d0 = S(1) - k.c * w * w, d1 = k.b * w, det = d0 * d0 + d1 * d1;
      out[0] = (d0 * dp.x() + d1 * dp.y()) / det;
      out[1] = (-d1 * dp.x() + d0 * dp.y()) / det;
      out[2] = w;
      return;
    }
    case JointType::Free: {
      const Quaternion<S> a = detail::readQuaternion<S>(q0, 3), b = detail::readQuaternion<S>(q1, 3);
      const Transform<S> T0 = Transform<S>::fromPose(a.toRotationMatrix(), Vector3<S>(q0.template head<3>()));
      const Transform<S> T1 = Transform<S>::fromPose(b.toRotationMatrix(), Vector3<S>(q1.template head<3>()));
      out = logSE3<S>(T1 * T0.inverse());  // pose of 1 relative to 0
      return;
    }
    default:
      out = q1 - q0;
  }
}

/// One joint's random configuration into qj (size nq): scalar coordinates uniform within [lo, hi] (lo, hi: the
/// joint's nq limits; where one is infinite, within [−π, π] for angles and [−1, 1] for lengths), uniformly
/// distributed quaternions.
template <typename S, typename Rng, typename L, typename Q>
void jointRandom(const Joint<S>& j, Rng& rng, const Eigen::MatrixBase<L>& lo, const Eigen::MatrixBase<L>& hi,
                 const Eigen::MatrixBase<Q>& qj_) {
  auto& qj = const_cast<Eigen::MatrixBase<Q>&>(qj_);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto uniform = [&](Index k, S fallback) {
    const S a = detail::isFinite(lo[k]) ? lo[k] : -fallback, b = detail::isFinite(hi[k]) ? hi[k] : fallback;
    const S u = S(U(rng));
    return (S(1) - u) * a + u * b;  // not a + (b − a) u: b − a overflows for limits near ±DBL_MAX
  };
  const S pi = S(M_PI);
  switch (j.type) {
    case JointType::Fixed: break;
    case JointType::Revolute:
    case JointType::Helical: qj[0] = uniform(0, pi); break;
    case JointType::Prismatic:
    case JointType::General:
      for (int k = 0; k < j.nq; ++k) qj[k] = uniform(k, S(1));
      break;
    case JointType::Spherical: detail::writeQuaternion<S>(randomQuaternion<S>(rng), qj, 0); break;
    case JointType::Planar:
      qj[0] = uniform(0, S(1));
      qj[1] = uniform(1, S(1));
      qj[2] = uniform(2, pi);
      break;
    case JointType::Free:
      for (int k = 0; k < 3; ++k) qj[k] = uniform(k, S(1));
      detail::writeQuaternion<S>(randomQuaternion<S>(rng), qj, 3);
      break;
  }
}

}  // namespace unidyn
