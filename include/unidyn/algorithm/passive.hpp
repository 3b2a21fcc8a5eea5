#pragma once
/// Generalized forces of the model's passive force laws: free (zero), prescribed (given by the caller) and
/// spring–damper τ = −D q̇ − K (q ⊖ q₀), with q ⊖ q₀ the joint's proper difference (an angle, or a rotation or pose
/// error for spherical, planar and free joints). The flexible base uses its 6 × 6 Kb, Db:
/// fb = −Db Vb − Kb Δxb, Δxb = log(X_rest^{-1} X_base) (paper Appendix C). Active DoFs get zero. No heap allocation.

#include "unidyn/model/configuration.hpp"
#include "unidyn/model/data.hpp"

namespace unidyn {

namespace detail {
/// The spring–damper laws alone into data.tau_passive (zero at every other DoF). The staged entry points
/// (dynamics.hpp) add them to the caller's command, which carries the prescribed forces itself.
template <typename S, typename Q, typename V>
void springDamperForces(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q,
                        const Eigen::MatrixBase<V>& v) {
  data.tau_passive.setZero();
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    if (j.nv == 0) continue;
    const Index iq = model.qIndex(i), iv = model.vIndex(i);
    bool spring = false;
    for (int k = 0; k < j.nv; ++k) spring = spring || model.forceLaw(iv + k) == ForceLaw::SpringDamper;
    Vector6<S> dq = Vector6<S>::Zero();
    if (spring) jointDifference(j, model.restConfiguration().segment(iq, j.nq), q.segment(iq, j.nq), dq.head(j.nv));
    if (i == 0 && model.baseMode() == BaseMode::Flexible) {
      data.tau_passive.head(6) = -model.baseDamping() * v.template head<6>() - model.baseStiffness() * dq;
      continue;
    }
    for (int k = 0; k < j.nv; ++k) {
      const Index kv = iv + k;
      if (model.forceLaw(kv) == ForceLaw::SpringDamper)
        data.tau_passive[kv] = -model.damping()[kv] * v[kv] - model.stiffness()[kv] * dq[k];
    }
  }
}
}  // namespace detail

/// Passive generalized forces into data.tau_passive: the spring–damper laws, and prescribed[k] at each Prescribed
/// DoF k. prescribed: nv (read only at Prescribed DoFs).
template <typename S, typename Q, typename V, typename P>
const VectorX<S>& passiveForces(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q,
                                const Eigen::MatrixBase<V>& v, const Eigen::MatrixBase<P>& prescribed) {
  detail::springDamperForces(model, data, q, v);
  for (Index k = 0; k < model.nv(); ++k)
    if (model.forceLaw(k) == ForceLaw::Prescribed) data.tau_passive[k] = prescribed[k];
  return data.tau_passive;
}

}  // namespace unidyn
