#pragma once
/// Configuration arithmetic on the joint manifolds: q ⊕ v (integrate), q₁ ⊖ q₀ (difference), neutral and
/// random configurations, quaternion normalisation. Quaternions are stored (x, y, z, w).
/// For spherical, planar and free joints v is the child-frame velocity, so q ⊕ v = pose · exp(v).
/// integrate(q, difference(q, q1)) = q1 (up to rounding; for planar and scalar joints exactly in the angle).

#include <cmath>
#include <random>

#include "unidyn/model/model.hpp"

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
template <typename S>
bool isFinite(S x) { using std::isfinite; return isfinite(x); }

}  // namespace detail

/// One joint's neutral configuration into qj (size nq).
template <typename S, typename Q>
void jointNeutral(const Joint<S>& j, const Eigen::MatrixBase<Q>& qj_) {
  auto& qj = const_cast<Eigen::MatrixBase<Q>&>(qj_);
  qj.setZero();
  if (j.type == JointType::Spherical) qj[3] = S(1);
  if (j.type == JointType::Free) qj[6] = S(1);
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

/// Neutral configuration (zero angles, identity quaternions); q: nq.
template <typename S, typename Q>
void neutral(const Model<S>& model, const Eigen::MatrixBase<Q>& q_) {
  auto& q = const_cast<Eigen::MatrixBase<Q>&>(q_);
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    jointNeutral(j, q.segment(model.qIndex(i), j.nq));
  }
}
template <typename S>
VectorX<S> neutral(const Model<S>& model) {
  VectorX<S> q(model.nq());
  neutral(model, q);
  return q;
}

/// out = q ⊕ v (q, out: nq; v: nv). Scale v by dt for a time step. out may alias q.
template <typename S, typename Q, typename V, typename Out>
void integrate(const Model<S>& model, const Eigen::MatrixBase<Q>& q, const Eigen::MatrixBase<V>& v,
               const Eigen::MatrixBase<Out>& out_) {
  auto& out = const_cast<Eigen::MatrixBase<Out>&>(out_);
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    if (j.nq == 0) continue;
    const Index iq = model.qIndex(i), iv = model.vIndex(i);
    const Eigen::Matrix<S, Eigen::Dynamic, 1, 0, 7, 1> qj = q.segment(iq, j.nq);  // copy without heap: out may alias q
    jointIntegrate(j, qj, v.segment(iv, j.nv), out.segment(iq, j.nq));
  }
}
template <typename S>
VectorX<S> integrate(const Model<S>& model, const VectorX<S>& q, const VectorX<S>& v) {
  VectorX<S> out(model.nq());
  integrate(model, q, v, out);
  return out;
}

/// out = q1 ⊖ q0 (nv), so that integrate(q0, out) = q1.
template <typename S, typename Q0, typename Q1, typename Out>
void difference(const Model<S>& model, const Eigen::MatrixBase<Q0>& q0, const Eigen::MatrixBase<Q1>& q1,
                const Eigen::MatrixBase<Out>& out_) {
  auto& out = const_cast<Eigen::MatrixBase<Out>&>(out_);
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    if (j.nv == 0) continue;
    jointDifference(j, q0.segment(model.qIndex(i), j.nq), q1.segment(model.qIndex(i), j.nq),
                    out.segment(model.vIndex(i), j.nv));
  }
}
template <typename S>
VectorX<S> difference(const Model<S>& model, const VectorX<S>& q0, const VectorX<S>& q1) {
  VectorX<S> out(model.nv());
  difference(model, q0, q1, out);
  return out;
}

/// Random configuration: scalar coordinates uniform within their limits (or within [−π, π] for angles and
/// [−1, 1] for lengths where a limit is infinite), uniformly distributed quaternions.
template <typename S, typename Rng, typename Q>
void randomConfiguration(const Model<S>& model, Rng& rng, const Eigen::MatrixBase<Q>& q_) {
  auto& q = const_cast<Eigen::MatrixBase<Q>&>(q_);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto uniform = [&](Index k, S fallback) {
    const S lo = model.lowerLimits()[k], hi = model.upperLimits()[k];
    const S a = detail::isFinite(lo) ? lo : -fallback, b = detail::isFinite(hi) ? hi : fallback;
    const S u = S(U(rng));
    return (S(1) - u) * a + u * b;  // not a + (b − a) u: b − a overflows for limits near ±DBL_MAX
  };
  const S pi = S(M_PI);
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    const Index iq = model.qIndex(i);
    switch (j.type) {
      case JointType::Fixed: break;
      case JointType::Revolute:
      case JointType::Helical: q[iq] = uniform(iq, pi); break;
      case JointType::Prismatic:
      case JointType::General:
        for (int k = 0; k < j.nq; ++k) q[iq + k] = uniform(iq + k, S(1));
        break;
      case JointType::Spherical: detail::writeQuaternion<S>(detail::randomQuaternion<S>(rng), q, iq); break;
      case JointType::Planar:
        q[iq] = uniform(iq, S(1));
        q[iq + 1] = uniform(iq + 1, S(1));
        q[iq + 2] = uniform(iq + 2, pi);
        break;
      case JointType::Free:
        for (int k = 0; k < 3; ++k) q[iq + k] = uniform(iq + k, S(1));
        detail::writeQuaternion<S>(detail::randomQuaternion<S>(rng), q, iq + 3);
        break;
    }
  }
}
template <typename S, typename Rng>
VectorX<S> randomConfiguration(const Model<S>& model, Rng& rng) {
  VectorX<S> q(model.nq());
  randomConfiguration(model, rng, q);
  return q;
}

/// Normalise every quaternion in q in place. Throws ModelError naming the joint if one is zero or not finite.
template <typename S, typename Q>
void normalize(const Model<S>& model, const Eigen::MatrixBase<Q>& q_) {
  auto& q = const_cast<Eigen::MatrixBase<Q>&>(q_);
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    if (j.type != JointType::Spherical && j.type != JointType::Free) continue;
    const Index at = model.qIndex(i) + (j.type == JointType::Free ? 3 : 0);
    const S n = q.segment(at, 4).norm();
    if (!(n > S(0)) || !detail::isFinite(n))
      throw ModelError("unidyn: joint '" + model.jointName(i) + "': quaternion at q[" + std::to_string(at) +
                       "] cannot be normalised (norm " + std::to_string(double(n)) + ")");
    q.segment(at, 4) /= n;
  }
}

/// True when every quaternion in q has unit norm within tol.
template <typename S, typename Q>
bool isNormalized(const Model<S>& model, const Eigen::MatrixBase<Q>& q, S tol = S(1e-10)) {
  using std::abs;
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    if (j.type != JointType::Spherical && j.type != JointType::Free) continue;
    const Index at = model.qIndex(i) + (j.type == JointType::Free ? 3 : 0);
    if (!(abs(q.segment(at, 4).norm() - S(1)) <= tol)) return false;
  }
  return true;
}

}  // namespace unidyn
