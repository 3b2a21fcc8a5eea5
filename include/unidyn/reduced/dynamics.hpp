#pragma once
/// The velocity stage and the reduced dynamics (Eqs. 26, 28): the bias C, forward and inverse dynamics in the
/// reduced form, and the passive forces. With p the passive and a the active DoFs,
///   T̂ − J^T fe = M q̈ + C,  T̂ = T − Map^T Mp^{-1} τp                    (Eq. 28)
///   v̇p = Mp^{-1}(τp − Jp^T fe − Cp) − JD q̈                              (Eq. 26; Eq. 37's printed sign is wrong)
/// fe: the wrenches the frames exert on the environment (or a held object), stacked 6 per frame, each in the
/// coordinates of the Jacobians' ReferenceFrame. The solves take no q: they check the stages they read (ModelError
/// naming what to run). No heap allocation.

#include "unidyn/algorithm/rnea.hpp"
#include "unidyn/reduced/jacobians.hpp"

namespace unidyn {

/// The velocity-dependent operators at (q, v): Cp, Ca and C = Ca − Map^T Mp^{-1} Cp (Eq. 28) — stage Bias. q must be
/// the position stage's (C uses JD; ModelError otherwise: a stale-q call). Overwrites data.tau (nonLinearEffects).
template <typename S, typename Q, typename V>
void reducedBias(const Model<S>& model, Data<S>& data, ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q,
                 const Eigen::MatrixBase<V>& v) {
  detail::checkReducedModel(model, ws);
  detail::requireStages(ws, ReducedStage::Blocks, "reducedBias");
  if (q.size() != ws.q_stamp.size() || !(q.array() == ws.q_stamp.array()).all())
    throw ModelError("unidyn: reducedBias: q is not the q of the position stage (disturbanceJacobian, "
                     "schurComplement or reducedInertia): run it at this q first");
  ws.stages &= ~ReducedStage::Bias;
  nonLinearEffects(model, data, q, v);  // [Cp; Ca]: one RNEA pass with zero accelerations
  ws.partition.split(data.tau, ws.Cp, ws.Ca);
  ws.C = ws.Ca;
  if (ws.np > 0) ws.C.noalias() -= ws.JD.transpose() * ws.Cp;  // C = Ca − Map^T Mp^{-1} Cp = Ca − JD^T Cp, Eq. 28
  ws.stages |= ReducedStage::Bias;
}

/// Both stages: every operator of Eq. 28 at (q, v).
template <typename S, typename Q, typename V>
void reducedOperators(const Model<S>& model, Data<S>& data, ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q,
                      const Eigen::MatrixBase<V>& v, ReferenceFrame rf = ReferenceFrame::Local) {
  reducedInertia(model, data, ws, q, rf);
  reducedBias(model, data, ws, q, v);
}

namespace detail {

// The active forces that do not come from q̈, ws.ra = C + J^T fe + Map^T Mp^{-1} τp, so that T = M q̈ + ra (Eq. 28;
// fe == nullptr: no frame wrenches, no Jacobian product).
template <typename S, typename Tp, typename Fe>
void activeBias(ReducedWorkspace<S>& ws, const Tp& tau_p, const Fe* fe) {
  ws.ra = ws.C;
  if (fe && ws.m > 0) ws.ra.noalias() += ws.J.transpose() * *fe;
  if (ws.np > 0) ws.ra.noalias() += ws.JD.transpose() * tau_p;  // T = T̂ + Map^T Mp^{-1} τp
}

// The passive accelerations that go with q̈, v̇p = Mp^{-1}(τp − Jp^T fe − Cp) − JD q̈ (Eq. 26 and B15: the minus
// sign on JD q̈, not Eq. 37 as printed), into ws.vdot_p.
template <typename S, typename Tp, typename Fe, typename A>
void passiveAccelerations(ReducedWorkspace<S>& ws, const Tp& tau_p, const Fe* fe, const A& qdd_a) {
  if (ws.np == 0) return;
  ws.vdot_p = tau_p - ws.Cp;
  if (fe && ws.m > 0) ws.vdot_p.noalias() -= ws.Jp.transpose() * *fe;
  solveMp(ws, ws.vdot_p);
  ws.vdot_p.noalias() -= ws.JD * qdd_a;
}

// The optional frame wrenches of a solve: a pointer to them, or nullptr (none given).
template <typename S>
const VectorX<S>* wrenchesOrNull() { return nullptr; }
template <typename S, typename Fe>
const Fe* wrenchesOrNull(const Eigen::MatrixBase<Fe>& fe) { return &fe.derived(); }

// The reduced solves, one body for both directions: forward, x_a = T and q̈ = M^{-1}(T − ra) into ws.qdd_a;
// inverse, x_a = q̈ and T = M q̈ + ra into ws.tau_a; then v̇p.
template <bool forward, typename S, typename X, typename Tp, typename Fe>
void reducedSolve(ReducedWorkspace<S>& ws, const X& x_a, const Tp& tau_p, const Fe* fe) {
  if (fe) checkFrameWrenches(ws, *fe);
  requireStages(ws, (forward ? ReducedStage::Factor : ReducedStage::Schur) | ReducedStage::Bias |
                        frameWrenchStages(ws, fe != nullptr),
                forward ? "reducedForwardDynamics" : "reducedInverseDynamics");
  activeBias(ws, tau_p, fe);
  if constexpr (forward) {
    ws.qdd_a = x_a - ws.ra;
    ws.M_llt.solveInPlace(ws.qdd_a);  // q̈ = M^{-1}(T̂ − J^T fe − C)
    passiveAccelerations(ws, tau_p, fe, ws.qdd_a);
  } else {
    ws.tau_a.noalias() = ws.M * x_a;
    ws.tau_a += ws.ra;  // T = M q̈ + C + J^T fe + Map^T Mp^{-1} τp
    passiveAccelerations(ws, tau_p, fe, x_a);
  }
}

}  // namespace detail

/// Inverse dynamics in the reduced form (Eq. 28): the active forces T = M q̈ + C + J^T fe + Map^T Mp^{-1} τp into
/// ws.tau_a, and the passive accelerations that go with them, v̇p = Mp^{-1}(τp − Jp^T fe − Cp) − JD q̈ (Eq. 26), into
/// ws.vdot_p. qdd_a: na; tau_p: np (the base wrench fb and the passive joints' forces); fe, optional: 6m (without
/// it fe = 0, and the frames' Jacobians are not read). Needs Schur and Bias (with fe also the Jacobians).
template <typename S, typename A, typename Tp, typename... Fe>
void reducedInverseDynamics(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<A>& qdd_a, const Eigen::MatrixBase<Tp>& tau_p,
                            const Eigen::MatrixBase<Fe>&... fe) {
  detail::reducedSolve<false>(ws, qdd_a.derived(), tau_p.derived(), detail::wrenchesOrNull<S>(fe...));
}

/// Forward dynamics in the reduced form: q̈ = M^{-1}(T̂ − J^T fe − C) into ws.qdd_a (Eq. 28), then
/// v̇p = Mp^{-1}(τp − Jp^T fe − Cp) − JD q̈ into ws.vdot_p (Eq. 26). tau_a: na; tau_p: np; fe, optional: 6m. Needs
/// Factor and Bias (reducedInertia, or schurComplement and factorReducedInertia; reducedBias), with fe also the
/// Jacobians.
template <typename S, typename Ta, typename Tp, typename... Fe>
void reducedForwardDynamics(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Ta>& tau_a, const Eigen::MatrixBase<Tp>& tau_p,
                            const Eigen::MatrixBase<Fe>&... fe) {
  detail::reducedSolve<true>(ws, tau_a.derived(), tau_p.derived(), detail::wrenchesOrNull<S>(fe...));
}

/// The passive forces (base wrench fb for the default partition) that produce the passive accelerations vdot_p
/// together with q̈: τp = Mp v̇p + Map q̈ + Cp + Jp^T fe (the passive rows of the block form), into ws.tau_p. Needs
/// Blocks and Bias, with frames also FrameJacobians (reducedInertia).
template <typename S, typename P, typename A, typename Fe>
void reducedPassiveForces(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<P>& vdot_p, const Eigen::MatrixBase<A>& qdd_a,
                          const Eigen::MatrixBase<Fe>& fe) {
  detail::checkFrameWrenches(ws, fe);
  if (ws.np == 0) return;
  detail::requireStages(ws, ReducedStage::Blocks | ReducedStage::Bias | (ws.m > 0 ? ReducedStage::FrameJacobians : 0u),
                        "reducedPassiveForces");
  ws.tau_p.noalias() = ws.Mp * vdot_p;
  ws.tau_p.noalias() += ws.Map * qdd_a;
  ws.tau_p += ws.Cp;
  if (ws.m > 0) ws.tau_p.noalias() += ws.Jp.transpose() * fe;
}

}  // namespace unidyn
