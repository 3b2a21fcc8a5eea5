#pragma once
/// Generalized forces of the model's passive force laws: free (zero), prescribed (given by the caller) and
/// spring–damper τ = −D q̇ − ∂U/∂q, U = ½ Σ K (q ⊖ q₀)² (energy.hpp: springPotentialEnergy), with q ⊖ q₀ the joint's
/// proper difference (an angle, or a rotation or pose error for spherical, planar and free joints). The flexible base
/// uses its 6 × 6 Kb, Db: fb = −Db Vb − J_r⁻ᵀ(Δxb) Kb Δxb, Δxb = log(X_rest⁻¹ X_base), U = ½ Δxbᵀ Kb Δxb (paper
/// Appendix C). The Jacobian is there because v is not the rate of the error but d/dt Δx = J_r⁻¹(Δx) v (exp_log.hpp).
/// Active DoFs get zero. No heap allocation.

#include "unidyn/model/configuration.hpp"
#include "unidyn/model/data.hpp"

namespace unidyn {

namespace detail {
/// y ← (∂(q ⊖ q₀)/∂v)ᵀ y = J_r⁻ᵀ(dq) y for a joint at error dq = q ⊖ q₀ (nv entries of each used): turns the
/// error-space spring force K dq into the generalized force, the gradient of ½ dqᵀ K dq along the velocity.
/// Spherical: the SO(3) Jacobian; free: SE(3); planar: SE(3) on the planar twist Φ dq (its SE(2) log); the rest: 1.
template <typename S>
void springChartTranspose(const Joint<S>& j, const Vector6<S>& dq, Vector6<S>& y) {
  switch (j.type) {
    case JointType::Spherical: {
      const Vector3<S> f = rightJacobianInverseSO3<S>(Vector3<S>(dq.template head<3>())).transpose() * y.template head<3>();
      y.template head<3>() = f;
      return;
    }
    case JointType::Free: y = rightJacobianInverseSE3<S>(dq).transpose() * y; return;
    case JointType::Planar: {
      const Matrix6<S> P = j.Phi.template leftCols<3>() * Matrix6<S>::Identity().template topRows<3>();  // [Φ 0]
      const Vector6<S> f = P.transpose() * (rightJacobianInverseSE3<S>(Vector6<S>(P * dq)).transpose() * (P * y));
      y = f;
      return;
    }
    default: return;
  }
}

/// The spring–damper laws alone into data.tau_passive (zero at every other DoF). The staged entry points
/// (dynamics.hpp) add them to the caller's command, which carries the prescribed forces itself. The spring forces
/// are the exact negative gradient of springPotentialEnergy (energy.hpp) when every DoF of a multi-DoF joint is a
/// spring–damper; a joint mixing laws keeps its other DoFs' forces zero, so its springs are not exactly conservative.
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
    if (!spring) continue;
    Vector6<S> dq = Vector6<S>::Zero(), f = Vector6<S>::Zero();
    jointDifference(j, model.restConfiguration().segment(iq, j.nq), q.segment(iq, j.nq), dq.head(j.nv));
    if (i == 0 && model.baseMode() == BaseMode::Flexible) {
      f = model.baseStiffness() * dq;
      springChartTranspose(j, dq, f);
      data.tau_passive.head(6) = -model.baseDamping() * v.template head<6>() - f;
      continue;
    }
    for (int k = 0; k < 6; ++k)  // (bound 6, not j.nv: GCC's -Warray-bounds cannot see nv ≤ 6)
      if (k < j.nv && model.forceLaw(iv + k) == ForceLaw::SpringDamper) f[k] = model.stiffness()[iv + k] * dq[k];
    springChartTranspose(j, dq, f);
    for (int k = 0; k < 6; ++k) {
      const Index kv = iv + k;
      if (k < j.nv && model.forceLaw(kv) == ForceLaw::SpringDamper) data.tau_passive[kv] = -model.damping()[kv] * v[kv] - f[k];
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
