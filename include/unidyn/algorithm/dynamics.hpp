#pragma once
/// The staged entry points: the model's force laws and the tree recursions in the order a caller (eval, a
/// simulator, a controller) needs them, as MuJoCo's mj_forward runs its position, velocity and acceleration
/// stages. Nothing to sequence by hand; no heap allocation.
///
/// The generalized force on the system is τ = τ_cmd + τ_passive(q, v):
///   τ_cmd      the caller's: the commands at active DoFs, the prescribed forces at Prescribed DoFs (e.g. a
///              free-flying base's thrust fb), and at the other passive DoFs any extra force (normally zero);
///   τ_passive  the spring–damper laws (passive.hpp): −D q̇ − K (q ⊖ q₀), the flexible base's −Db Vb − Kb Δxb;
///              zero at every DoF of another law.
/// External wrenches fext: null or one per body, body coordinates (as rnea and aba).

#include "unidyn/algorithm/aba.hpp"
#include "unidyn/algorithm/passive.hpp"
#include "unidyn/algorithm/rnea.hpp"

namespace unidyn {

/// q̈ of the system under τ_cmd and its force laws into data.qdd (base acceleration first): the passive laws into
/// data.tau_passive, τ = τ_cmd + τ_passive into data.tau_total, then aba. q: nq; v, tau_cmd: nv.
template <typename S, typename Q, typename V, typename T>
const VectorX<S>& forwardDynamics(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q,
                                  const Eigen::MatrixBase<V>& v, const Eigen::MatrixBase<T>& tau_cmd,
                                  const std::vector<Force<S>>* fext = nullptr) {
  detail::springDamperForces(model, data, q, v);
  data.tau_total = tau_cmd + data.tau_passive;
  return aba(model, data, q, v, data.tau_total, fext);
}

/// The command τ_cmd that, with the force laws, gives the accelerations q̈: τ_cmd = rnea(q, v, q̈) − τ_passive, into
/// data.tau_cmd (data.tau holds the whole τ, data.tau_passive the laws' part). At a passive DoF of law Free or
/// SpringDamper a nonzero entry is the extra force that q̈ needs, zero when q̈ is a motion the system can make
/// unactuated there. q: nq; v, qdd: nv.
template <typename S, typename Q, typename V, typename Qdd>
const VectorX<S>& inverseDynamics(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q,
                                  const Eigen::MatrixBase<V>& v, const Eigen::MatrixBase<Qdd>& qdd,
                                  const std::vector<Force<S>>* fext = nullptr) {
  rnea(model, data, q, v, qdd, fext);
  detail::springDamperForces(model, data, q, v);
  data.tau_cmd = data.tau - data.tau_passive;
  return data.tau_cmd;
}

}  // namespace unidyn
