#pragma once
/// Free-floating velocity kinematics from momentum (notes section 3): the system's momentum about the base,
/// h = Mp v_p + Map q̇, is constant with no external wrench, so the passive velocities follow from the active rates,
/// v_p = Mp^{-1}(h − Map q̇), and the frames' twists Ve = J q̇ + Jp Mp^{-1} h (Ve = J q̇ for h = 0). Both take no q:
/// they read the position stage and check it (ModelError naming what to run). No heap allocation.

#include "unidyn/reduced/blocks.hpp"

namespace unidyn {

/// The passive velocities v_p = Mp^{-1}(h − Map q̇) that a momentum h implies, into ws.v_p (np). For the default
/// partition of a 6-DoF base h is the system's spatial momentum about the base in base coordinates
/// (momentumAboutBase), v_p the base twist Vb. qd_a: na; h: np. Needs Blocks.
template <typename S, typename Qd, typename H>
void passiveVelocityFromMomentum(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Qd>& qd_a, const Eigen::MatrixBase<H>& h) {
  if (ws.np == 0) return;
  detail::requireStages(ws, ReducedStage::Blocks, "passiveVelocityFromMomentum");
  ws.v_p = h;
  ws.v_p.noalias() -= ws.Map * qd_a;
  detail::solveMp(ws, ws.v_p);  // Vb = Mp^{-1}(h − Map q̇)
}

/// The frames' twists Ve = J q̇ + Jp Mp^{-1} h under momentum h, into ws.V_e (6m). Needs the Jacobians (J, and Jp
/// where there is a passive side: reducedInertia).
template <typename S, typename Qd, typename H>
void frameTwistsFromMomentum(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Qd>& qd_a, const Eigen::MatrixBase<H>& h) {
  detail::requireStages(ws, ReducedStage::Blocks | detail::frameWrenchStages(ws, true), "frameTwistsFromMomentum");
  ws.V_e.noalias() = ws.J * qd_a;
  if (ws.np == 0) return;
  ws.rp = h;
  detail::solveMp(ws, ws.rp);
  ws.V_e.noalias() += ws.Jp * ws.rp;  // Ve = Jb Vb + Jq q̇ with Vb = Mp^{-1}(h − Map q̇)
}

}  // namespace unidyn
