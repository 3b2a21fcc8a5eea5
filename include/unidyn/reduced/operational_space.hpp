#pragma once
/// Inverse inertias and operational space from the reduction (Eq. 48), and the reaction null space. These take no
/// q: they read the position stage and check it (ModelError naming what to run). No heap allocation.

#include "unidyn/reduced/blocks.hpp"

namespace unidyn {

/// The reaction null space: an orthonormal basis (the first ws.nullity columns of ws.N) of the active motions that
/// leave the passive coordinates undisturbed, Map q̇ = 0 (so Vb stays zero under zero momentum), and the projector
/// ws.P_null = N N^T onto it. Singular values of Map below tol · (largest) count as zero. Returns the nullity.
/// Needs Blocks.
template <typename S>
Index reactionNullSpace(ReducedWorkspace<S>& ws, S tol = S(1e-10)) {
  if (ws.np == 0) {
    ws.N.setIdentity();
    ws.P_null.setIdentity();
    return ws.nullity = ws.na;
  }
  detail::requireStages(ws, ReducedStage::Blocks, "reactionNullSpace");
  ws.svd.compute(ws.Map, Eigen::ComputeFullV);
  const auto& sv = ws.svd.singularValues();
  Index rank = 0;
  for (Index k = 0; k < sv.size(); ++k)
    if (sv[k] > tol * sv[0]) ++rank;
  ws.nullity = ws.na - rank;
  ws.N.leftCols(ws.nullity) = ws.svd.matrixV().rightCols(ws.nullity);
  ws.N.rightCols(ws.na - ws.nullity).setZero();
  ws.P_null.noalias() = ws.N.leftCols(ws.nullity) * ws.N.leftCols(ws.nullity).transpose();
  return ws.nullity;
}

/// The inverse of the reduced (generalized) inertia, M^{-1}, into ws.Minv (exactly symmetric). Needs Factor.
template <typename S>
const MatrixX<S>& inverseReducedInertia(ReducedWorkspace<S>& ws) {
  detail::requireStages(ws, ReducedStage::Factor, "inverseReducedInertia");
  ws.Minv.setIdentity();
  ws.M_llt.solveInPlace(ws.Minv);
  for (Index c = 1; c < ws.na; ++c)  // exactly symmetric: the solve's two triangles differ by rounding
    for (Index r = 0; r < c; ++r) ws.Minv(r, c) = ws.Minv(c, r);
  return ws.Minv;
}

/// The whole system's inverse generalized inertia from the reduction, without factorising the nv × nv matrix:
///   [Mp Map; Map^T Ma]^{-1} = [Mp^{-1} + JD M^{-1} JD^T,  −JD M^{-1};  −M^{-1} JD^T,  M^{-1}]
/// scattered back to velocity-index order, into ws.Minv_full (also fills ws.Minv). Needs Factor.
template <typename S>
const MatrixX<S>& inverseGeneralizedInertia(ReducedWorkspace<S>& ws) {
  inverseReducedInertia(ws);
  const Partition<S>& P = ws.partition;
  const auto& p = P.passive();
  const auto& a = P.active();
  for (Index c = 0; c < ws.na; ++c)
    for (Index r = 0; r < ws.na; ++r) ws.Minv_full(a[r], a[c]) = ws.Minv(r, c);
  if (ws.np == 0) return ws.Minv_full;
  ws.JDMinv.noalias() = ws.JD * ws.Minv;
  for (Index c = 0; c < ws.na; ++c)
    for (Index r = 0; r < ws.np; ++r) ws.Minv_full(p[r], a[c]) = ws.Minv_full(a[c], p[r]) = -ws.JDMinv(r, c);
  ws.Pinv.setIdentity();
  detail::solveMp(ws, ws.Pinv);
  ws.Pinv.noalias() += ws.JDMinv * ws.JD.transpose();  // Mp^{-1} + JD M^{-1} JD^T: symmetric, one triangle read
  for (Index c = 0; c < ws.np; ++c)
    for (Index r = 0; r <= c; ++r) ws.Minv_full(p[r], p[c]) = ws.Minv_full(p[c], p[r]) = ws.Pinv(r, c);
  return ws.Minv_full;
}

/// The frames' inverse operational-space inertia split as in Eq. 48: ws.H_active = J M^{-1} J^T, ws.H_passive =
/// Jp Mp^{-1} Jp^T (Jb Mp^{-1} Jb^T: the base term of Eq. 48, by the matrix inversion lemma; notes erratum 4) and
/// ws.H = their sum, which is the whole system's J_full Mfull^{-1} J_full^T. Returns ws.H (6m × 6m). Needs Factor
/// and the frames' Jacobians (reducedInertia).
template <typename S>
const MatrixX<S>& operationalSpaceInverseInertia(ReducedWorkspace<S>& ws) {
  if (ws.m == 0) return ws.H;
  detail::requireStages(ws, ReducedStage::Factor | detail::frameWrenchStages(ws, true), "operationalSpaceInverseInertia");
  ws.MinvJt = ws.J.transpose();
  ws.M_llt.solveInPlace(ws.MinvJt);
  ws.H_active.noalias() = ws.J * ws.MinvJt;  // J M^{-1} J^T
  ws.H = ws.H_active;
  if (ws.np > 0) {
    ws.MpinvJpt = ws.Jp.transpose();
    detail::solveMp(ws, ws.MpinvJpt);
    ws.H_passive.noalias() = ws.Jp * ws.MpinvJpt;  // Jb Mp^{-1} Jb^T
    ws.H += ws.H_passive;                           // H = J M^{-1} J^T + Jb Mp^{-1} Jb^T, Eq. 48
  } else {
    ws.H_passive.setZero();
  }
  return ws.H;
}

}  // namespace unidyn
