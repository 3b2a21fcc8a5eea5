#pragma once
/// Configuration arithmetic of the whole model, joint by joint (the per-joint rules: model/joint_configuration.hpp):
/// q ⊕ v (integrate), q₁ ⊖ q₀ (difference), neutral and random configurations, quaternion normalisation.

#include <cmath>
#include <random>

#include "unidyn/model/joint_configuration.hpp"
#include "unidyn/model/model.hpp"

namespace unidyn {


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
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    const Index iq = model.qIndex(i);
    jointRandom(j, rng, model.lowerLimits().segment(iq, j.nq), model.upperLimits().segment(iq, j.nq),
                q.segment(iq, j.nq));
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
    if (j.quaternionOffset() < 0) continue;
    const Index at = model.qIndex(i) + j.quaternionOffset();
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
    if (j.quaternionOffset() < 0) continue;
    const Index at = model.qIndex(i) + j.quaternionOffset();
    if (!(abs(q.segment(at, 4).norm() - S(1)) <= tol)) return false;
  }
  return true;
}

}  // namespace unidyn
