#pragma once
/// The position stage's inertia blocks: Mp, Map, Ma of the block form, Mp's factor, the disturbance Jacobian
/// JD = Mp^{-1} Map (Eq. 38) and the Schur complement M = Ma − Map^T Mp^{-1} Map (Eq. 28), with M's factor.
///
/// One composite-rigid-body pass in base coordinates (compositeInertiasInBase, algorithm/crba.hpp) gives every
/// subtree's composite inertia carried to the base and each DoF's free mode Φ' there; an entry of the block form is
/// then one dot product Φ'_k^T (Icᵢ Φ'_k'), visited only for DoF pairs on one path to the root and put into Mp, Map or
/// Ma by the partition (so passive DoFs anywhere are handled genuinely, and Mp grows beyond the base's 6 × 6 when
/// joint DoFs are passive). For a free base (ws.free_base) Mp is the whole tree's composite inertia Ic₀ and each
/// column of Map a subtree's composite inertia at the base times Φᵢ, with no projection.
///
/// The pass runs once per q: a call at the q (and in the Data) of the last pass, untouched since, reuses it
/// (workspace.hpp). No heap allocation.

#include <algorithm>
#include <string>

#include "unidyn/algorithm/crba.hpp"
#include "unidyn/reduced/workspace.hpp"

namespace unidyn {

namespace detail {

// The inertia entry of DoFs r and c (velocity indices), put into Mp, Map or Ma by the partition.
template <typename S>
void putInertiaEntry(ReducedWorkspace<S>& ws, Index r, Index c, S value) {
  const Partition<S>& P = ws.partition;
  const bool pr = P.isPassive(r), pc = P.isPassive(c);
  const Index sr = P.slot(r), sc = P.slot(c);
  if (pr && pc) ws.Mp(sr, sc) = ws.Mp(sc, sr) = value;
  else if (pr) ws.Map(sr, sc) = value;
  else if (pc) ws.Map(sc, sr) = value;
  else ws.Ma(sr, sc) = ws.Ma(sc, sr) = value;
}

// The DoFs k' ≥ k that share a path to the root with DoF k are k's joint's and its subtree's, [k, end) in
// depth-first order; the generalized inertia is zero between different branches.
template <typename S>
Index subtreeDofEnd(const Model<S>& model, Index k) {
  const Index end_body = model.subtreeEnd(model.jointOfDof(k));
  return end_body < model.bodies() ? model.vIndex(end_body) : model.nv();
}

// M(k, k') = Φ'_k^T F_k' (crba.hpp, base coordinates), for k' in [k, subtreeDofEnd(k)).
template <typename S>
S inertiaEntry(const Data<S>& data, Index k, Index k2) {
  return data.Phi_base.col(k).dot(data.F_base.col(k2));
}

// A ModelError naming the passive DoF that adds no inertia of its own.
template <typename S>
[[noreturn]] void throwMpSingular(const ReducedWorkspace<S>& ws, Index dependent) {
  throw ModelError("unidyn: reduced operators: Mp (" + std::to_string(ws.np) + " × " + std::to_string(ws.np) +
                   ") is not positive definite at this configuration (passive DoF " +
                   std::to_string(ws.partition.passive()[static_cast<size_t>(dependent)]) +
                   " adds no inertia of its own): the passive set cannot be eliminated");
}

// x ← Mp^{-1} x = Lp^{-T} Lp^{-1} x (free_base: G^T G x), in place (x: np rows, any columns). Needs Blocks.
template <typename S, typename X>
void solveMp(const ReducedWorkspace<S>& ws, X& x) {
  if (ws.free_base) {
    Vector3<S> x1, x2;
    for (Index k = 0; k < x.cols(); ++k) {
      ws.mp_factor.solve(x.col(k).template head<3>(), x.col(k).template tail<3>(), x1, x2);
      x.col(k).template head<3>() = x1;
      x.col(k).template tail<3>() = x2;
    }
    return;
  }
  ws.Lp.template triangularView<Eigen::Lower>().solveInPlace(x);
  ws.Lp.template triangularView<Eigen::Lower>().adjoint().solveInPlace(x);
}

// Mp and Map (every entry with a passive DoF) after compositeInertiasInBase, Mp's factor and JD. A passive DoF's
// entries with its ancestors are the ancestors' row blocks.
template <typename S>
void passiveBlocks(const Model<S>& model, const Data<S>& data, ReducedWorkspace<S>& ws) {
  const Partition<S>& P = ws.partition;
  ws.Mp.setZero();
  ws.Map.setZero();
  const std::vector<Index>& passive = P.passive();
  for (Index k = 0; k < model.nv(); ++k) {
    const Index end = subtreeDofEnd(model, k);
    if (P.isPassive(k)) {
      for (Index c = k; c < end; ++c) putInertiaEntry(ws, k, c, inertiaEntry(data, k, c));
    } else {  // an active DoF's entries with the passive DoFs below it (passive joints in the arms)
      for (auto it = std::lower_bound(passive.begin(), passive.end(), k); it != passive.end() && *it < end; ++it)
        putInertiaEntry(ws, k, *it, inertiaEntry(data, k, *it));
    }
  }
  if (ws.np == 0) return;
  const Index dependent = choleskyWithInverse(ws.Mp, ws.Lp, ws.Linv);
  if (dependent >= 0) throwMpSingular(ws, dependent);
  ws.MapT = ws.Map.transpose();
  schurFactors(ws.Linv, ws.MapT, ws.Yt, ws.JDt);
  ws.JD = ws.JDt.transpose();  // JD = Mp^{-1} Map, Eq. 38
}

// passiveBlocks for ws.free_base: Mp = Ic₀ (the whole tree at the base), Map = the joints' columns of F_base, its
// factor through the centre of mass (FreeBaseFactor), and, column by column in fixed size, Yt's row G Map_c and
// JD_c = G^T G Map_c = Mp^{-1} Map_c (Eq. 38).
template <typename S>
void freeBaseBlocks(const Data<S>& data, ReducedWorkspace<S>& ws) {
  const RigidInertia<S>& I0 = data.Ic_base[0];
  ws.Mp = I0.toMatrix();
  const Index dependent = freeBaseFactor(I0.I, I0.h, I0.mass, ws.mp_factor);
  if (dependent >= 0) throwMpSingular(ws, dependent);
  Vector3<S> y1, y2, x1, x2;
  for (Index c = 0; c < ws.na; ++c) {
    const Vector3<S> n = data.F_base.col(6 + c).template head<3>(), f = data.F_base.col(6 + c).template tail<3>();
    ws.Map.col(c).template head<3>() = n;
    ws.Map.col(c).template tail<3>() = f;
    ws.mp_factor.apply(n, f, y1, y2, x1, x2);
    ws.Yt.row(c).template head<3>() = y1.transpose();
    ws.Yt.row(c).template tail<3>() = y2.transpose();
    ws.JD.col(c).template head<3>() = x1;
    ws.JD.col(c).template tail<3>() = x2;
  }
}

// The position stage's first step at q: the composite-inertia pass and the blocks, unless the stamp shows them
// current (then only the base placement data.X_up[0], which other passes may have rewritten, is put back).
template <typename S, typename Q>
void positionStage(const Model<S>& model, Data<S>& data, ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q) {
  checkReducedModel(model, ws);
  if (positionStageCurrent(ws, data, q)) {
    data.X_up[0] = ws.X_up0_stamp;
    return;
  }
  if (q.size() != model.nq())
    throw ModelError("unidyn: reduced operators: q has " + std::to_string(q.size()) + " entries, the model nq = " +
                     std::to_string(model.nq()));
  ws.stages = 0;  // every stage is stale from here; only a completed pass sets Blocks
  compositeInertiasInBase(model, data, q, ws.free_base ? 6 : 0);
  ++ws.position_passes;
  if (ws.free_base) freeBaseBlocks(data, ws);
  else passiveBlocks(model, data, ws);
  ws.q_stamp = q;
  ws.data_stamp = &data;
  for (size_t i = 0; i < ws.X_base_stamp.size(); ++i) ws.X_base_stamp[i] = data.X_base[i];
  ws.X_up0_stamp = data.X_up[0];
  ws.stages = ReducedStage::Blocks;
}

}  // namespace detail

/// The disturbance Jacobian at q: Mp, Map (the passive rows of the block form), Mp's factor and JD = Mp^{-1} Map
/// (Eq. 38) — stage Blocks. Runs compositeInertiasInBase (crba.hpp) into data unless the stamp shows it current for
/// q in this data. Throws ModelError if Mp is not positive definite at q (the passive set moves no inertia along
/// some direction).
template <typename S, typename Q>
void disturbanceJacobian(const Model<S>& model, Data<S>& data, ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q) {
  detail::positionStage(model, data, ws, q);
}

/// The Schur complement onto the active DoFs at q, M = Ma − Map^T Mp^{-1} Map (Eq. 28, both triangles), with Ma —
/// stage Schur, after Blocks (run here unless current). Not factorised (factorReducedInertia does that).
template <typename S, typename Q>
void schurComplement(const Model<S>& model, Data<S>& data, ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q) {
  detail::positionStage(model, data, ws, q);
  if (ws.has(ReducedStage::Schur)) return;  // formed at this q already
  if (ws.free_base) {
    // The passive DoFs are the base's six, an active slot a joint DoF less 6: no partition to look up. M =
    // −(Map^T Mp^{-1} Map) whole (both triangles at once, Eq. 28), then Ma column by column: DoF k's entries with its
    // subtree's DoFs below the diagonal and with its ancestors' (the DoF parents) above, each the deeper DoF's F
    // against the other's Φ, so no entry is mirrored by a strided copy. −4 to −6 % of the call against the general
    // path below (triangle, Ma through the partition, mirror), 1 to 8 arms, alternated A/B; fusing the two loops
    // column by column bought nothing.
    for (Index c = 0; c < ws.na; ++c) negativeGramColumn(ws.Yt, c, ws.M.col(c).data());
    for (Index c = 0; c < ws.na; ++c) {
      const Index k = c + 6, end = detail::subtreeDofEnd(model, k);
      S* m = ws.M.col(c).data();
      S* ma = ws.Ma.col(c).data();
      for (Index r = k; r < end; ++r) {
        const S value = detail::inertiaEntry(data, k, r);
        ma[r - 6] = value;
        m[r - 6] += value;
      }
      for (Index a = model.dofParent(k); a >= 6; a = model.dofParent(a)) {
        const S value = detail::inertiaEntry(data, a, k);
        ma[a - 6] = value;
        m[a - 6] += value;
      }
    }
    ws.stages |= ReducedStage::Schur;
    return;
  }
  const Partition<S>& P = ws.partition;
  const bool passive = ws.np > 0;
  if (passive) negativeGramLower(ws.Yt, ws.M);  // M = −Map^T Mp^{-1} Map, then + Ma: Eq. 28
  // Ma: each active DoF's entries with the active DoFs of its joint and subtree, mirrored. The entries off the
  // tree's paths are never written: zero since the workspace was made. Active slots follow the DoFs' order, so
  // (slot(c), sk) is in M's lower triangle.
  for (Index k = 0; k < model.nv(); ++k) {
    if (P.isPassive(k)) continue;
    const Index sk = P.slot(k), end = detail::subtreeDofEnd(model, k);
    for (Index c = k; c < end; ++c) {
      if (P.isPassive(c)) continue;
      const S value = detail::inertiaEntry(data, k, c);
      ws.Ma(P.slot(c), sk) = ws.Ma(sk, P.slot(c)) = value;
      if (passive) ws.M(P.slot(c), sk) += value;
    }
  }
  if (passive) {
    for (Index c = 1; c < ws.na; ++c)
      for (Index r = 0; r < c; ++r) ws.M(r, c) = ws.M(c, r);
  } else {
    ws.M = ws.Ma;  // nothing passive (fixed base, all joints active): M = Ma
  }
  ws.stages |= ReducedStage::Schur;
}

/// M's Cholesky factor, what the reduced forward dynamics and M^{-1} solve with — stage Factor, after Schur (else
/// ModelError). Throws ModelError if M is not positive definite.
template <typename S>
void factorReducedInertia(ReducedWorkspace<S>& ws) {
  detail::requireStages(ws, ReducedStage::Schur, "factorReducedInertia");
  ws.stages &= ~ReducedStage::Factor;
  ws.M_llt.compute(ws.M);
  if (ws.M_llt.info() != Eigen::Success)
    throw ModelError("unidyn: reduced operators: the reduced inertia M (" + std::to_string(ws.na) + " × " +
                     std::to_string(ws.na) + ") is not positive definite at this configuration");
  ws.stages |= ReducedStage::Factor;
}

}  // namespace unidyn
