#pragma once
/// The ODE state of a simulation and its time derivative: x = [q (nq); v (nv)], the model's own q and v.
///
/// Quaternions (free and spherical joints) are integrated as four ambient coordinates with q̇ = ½ q ⊗ (0, ω),
/// ω the child-frame angular velocity, and normalised before each use (the dynamics never see a non-unit
/// quaternion). Why ambient coordinates rather than q ⊕ (h v) on the manifold: averaging stage velocities taken at
/// different points and applying them through `integrate`, without the dexp⁻¹ correction of Munthe-Kaas's methods,
/// measured second order for RK4 (issue 12), and CVODE's Adams methods cannot project (CVodeSetProjFn is BDF only).
/// The raw q is used in ½ q ⊗ ω, so ‖q‖ is a first integral of the ODE: its drift is the integrator's error only,
/// and quaternionNormError measures it.
///
/// Velocity conventions are those of model/joint_configuration.hpp's jointIntegrate (q ⊕ v = pose · exp(v)):
///   free       v = [ω; v_lin] in child (body) coordinates: ṗ = R(q̂) v_lin (q̂ the normalised quaternion), the
///              position's rate in the parent frame; the quaternion ½ q ⊗ (0, ω)
///   spherical  v = ω (child coordinates): ½ q ⊗ (0, ω)
///   planar     q = (x, y, θ), v = (vx, vy, ω) in the child frame: (c vx − s vy, s vx + c vy, ω)
///   others     q̇ = v (nq = nv).
/// This is the derivative of integrate(q, t v) at t = 0 (tests/test_sim.cpp checks it by finite differences for
/// every joint type). jointConfigurationRate is a rule on the joint type and belongs beside jointIntegrate in
/// model/joint_configuration.hpp; it lives here until the simulator's interface settles.
/// No heap allocation.

#include <cmath>

#include "unidyn/model/configuration.hpp"

namespace unidyn::sim {

/// The size of the state x = [q; v]: nq + nv.
template <typename S>
Index stateSize(const Model<S>& model) {
  return model.nq() + model.nv();
}

/// The state [q; v] of a model (q: nq, v: nv).
template <typename S>
VectorX<S> makeState(const Model<S>& model, const VectorX<S>& q, const VectorX<S>& v) {
  if (q.size() != model.nq() || v.size() != model.nv())
    throw ModelError("unidyn: sim::makeState: q has " + std::to_string(q.size()) + " entries and v " +
                     std::to_string(v.size()) + ", the model has nq = " + std::to_string(model.nq()) + ", nv = " +
                     std::to_string(model.nv()));
  VectorX<S> x(stateSize(model));
  x << q, v;
  return x;
}

namespace detail {

// ½ q ⊗ (0, ω) for q stored (x y z w) at `at`: with q = (w, u), q ⊗ (0, ω) = (−u·ω, w ω + u × ω).
template <typename S, typename Q, typename W, typename Out>
void quaternionRate(const Eigen::MatrixBase<Q>& q, Index at, const Eigen::MatrixBase<W>& w,
                    const Eigen::MatrixBase<Out>& out_, Index out_at) {
  auto& out = const_cast<Eigen::MatrixBase<Out>&>(out_);
  const Vector3<S> u(q[at], q[at + 1], q[at + 2]);
  const Vector3<S> om(w[0], w[1], w[2]);
  const S qw = q[at + 3];
  const Vector3<S> du = S(0.5) * (qw * om + u.cross(om));
  out[out_at] = du.x();
  out[out_at + 1] = du.y();
  out[out_at + 2] = du.z();
  out[out_at + 3] = S(-0.5) * u.dot(om);
}

}  // namespace detail

/// One joint: qd (nq) = the rate of its ambient coordinates q (nq) under velocity v (nv); see the header comment.
template <typename S, typename Q, typename V, typename Out>
void jointConfigurationRate(const Joint<S>& j, const Eigen::MatrixBase<Q>& q, const Eigen::MatrixBase<V>& v,
                            const Eigen::MatrixBase<Out>& qd_) {
  auto& qd = const_cast<Eigen::MatrixBase<Out>&>(qd_);
  switch (j.type) {
    case JointType::Spherical:
      detail::quaternionRate<S>(q, 0, v, qd, 0);
      return;
    case JointType::Planar: {
      using std::cos;
      using std::sin;
      const S c = cos(q[2]), s = sin(q[2]);
      qd[0] = c * v[0] - s * v[1];
      qd[1] = s * v[0] + c * v[1];
      qd[2] = v[2];
      return;
    }
    case JointType::Free: {
      // the position rate uses the normalised rotation (the one the dynamics see); the quaternion rate the raw q
      const Quaternion<S> qn = unidyn::detail::readQuaternion<S>(q, 3).normalized();
      qd.template head<3>() = qn.toRotationMatrix() * Vector3<S>(v[3], v[4], v[5]);
      detail::quaternionRate<S>(q, 3, v, qd, 3);
      return;
    }
    default:
      qd = v;  // scalar coordinates (fixed: both empty)
  }
}

/// qd (nq) = the rate of the ambient configuration coordinates q (nq) under v (nv), joint by joint.
template <typename S, typename Q, typename V, typename Out>
void configurationRate(const Model<S>& model, const Eigen::MatrixBase<Q>& q, const Eigen::MatrixBase<V>& v,
                       const Eigen::MatrixBase<Out>& qd_) {
  auto& qd = const_cast<Eigen::MatrixBase<Out>&>(qd_);
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    if (j.nq == 0) continue;
    const Index iq = model.qIndex(i), iv = model.vIndex(i);
    jointConfigurationRate(j, q.segment(iq, j.nq), v.segment(iv, j.nv), qd.segment(iq, j.nq));
  }
}

/// Normalise every quaternion of q (nq) in place, without throwing: a zero or non-finite quaternion becomes NaN
/// (so that a simulator's finiteness check sees it) and the function returns false. Compare normalize() in
/// model/configuration.hpp, which throws naming the joint.
template <typename S, typename Q>
bool normalizeQuaternions(const Model<S>& model, const Eigen::MatrixBase<Q>& q_) {
  auto& q = const_cast<Eigen::MatrixBase<Q>&>(q_);
  bool ok = true;
  for (Index i = 0; i < model.bodies(); ++i) {
    const int off = model.joint(i).quaternionOffset();
    if (off < 0) continue;
    const Index at = model.qIndex(i) + off;
    const S n = q.segment(at, 4).norm();
    if (!(n > S(0)) || !unidyn::detail::isFinite(n)) {
      q.segment(at, 4).setConstant(S(NAN));
      ok = false;
      continue;
    }
    q.segment(at, 4) /= n;
  }
  return ok;
}

/// The largest |‖quaternion‖ − 1| over the quaternions of q (nq); zero for a model without any.
template <typename S, typename Q>
S quaternionNormError(const Model<S>& model, const Eigen::MatrixBase<Q>& q) {
  using std::abs;
  S e = S(0);
  for (Index i = 0; i < model.bodies(); ++i) {
    const int off = model.joint(i).quaternionOffset();
    if (off < 0) continue;
    const S d = abs(q.segment(model.qIndex(i) + off, 4).norm() - S(1));
    if (!(d <= e)) e = d;  // NaN propagates
  }
  return e;
}

}  // namespace unidyn::sim
