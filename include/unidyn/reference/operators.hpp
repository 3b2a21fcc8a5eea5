#pragma once
/// The paper's dense spatial operators, formed exactly as printed (Eqs. 9–14, 19): a reference for tests and
/// benchmarks, never the fast path. Link k = body k + 1's index among the N non-base bodies; all blocks in
/// body coordinates, angular first. Allocates freely.

#include <vector>

#include "unidyn/model/model.hpp"

namespace unidyn::reference {

template <typename S>
struct DenseOperators {
  Index N = 0;    // links (bodies other than the base)
  Index db = 0;   // base DoF
  Index dm = 0;   // joint DoF of all the links
  Index m = 0;    // frames stacked in B (end-effectors)
  MatrixX<S> Xb;    // 6N × 6, base → link transforms (Eq. 11): V = Xb Vb + X Φ q̇
  MatrixX<S> X;     // 6N × 6N, block (i, k) = link k → link i for k an ancestor of i or i itself; causal
  MatrixX<S> Phi;   // 6N × dm, block-diagonal free modes of the link joints
  MatrixX<S> Phib;  // 6 × db, the base joint's free modes: Vb = Φb q̇b
  MatrixX<S> Mq;    // 6N × 6N, block-diagonal link inertias
  MatrixX<S> Mb;    // 6 × 6, base inertia
  MatrixX<S> B;     // 6m × 6N, takes each frame's body twist to the frame (Eq. 13)
  MatrixX<S> D;     // 6N × 6m, D = B^T: carries frame wrenches to their bodies (Eq. 19)
  MatrixX<S> Jb;    // 6m × 6, base Jacobian B Xb (Eq. 14), plus the placement of frames fixed on the base
  MatrixX<S> Jq;    // 6m × dm, link Jacobian B X Φ (Eq. 14)

  /// [Jb Φb  Jq]: the full Jacobian over v (6m × nv).
  MatrixX<S> jacobian() const {
    MatrixX<S> J(6 * m, db + dm);
    J << Jb * Phib, Jq;
    return J;
  }
};

/// Dense operators at configuration q for the frames `frames` (default: the model's end-effectors).
template <typename S>
DenseOperators<S> denseOperators(const Model<S>& model, const VectorX<S>& q, std::vector<Index> frames = {}) {
  if (frames.empty()) frames = model.endEffectors();
  DenseOperators<S> op;
  const Index N = model.bodies() - 1;
  op.N = N;
  op.db = model.baseDofs();
  op.dm = model.nv() - op.db;
  op.m = static_cast<Index>(frames.size());

  // 6×6 parent → body transforms
  std::vector<Matrix6<S>> Xup(model.bodies());
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    Xup[i] = jointTransform(j, q.segment(model.qIndex(i), j.nq)).toMatrix() * model.jointPlacement(i).toMatrix();
  }
  const auto blk = [](Index link) { return 6 * link; };  // body i ↔ link i − 1

  op.Xb = MatrixX<S>::Zero(6 * N, 6);
  op.X = MatrixX<S>::Zero(6 * N, 6 * N);
  op.Phi = MatrixX<S>::Zero(6 * N, op.dm);
  op.Mq = MatrixX<S>::Zero(6 * N, 6 * N);
  for (Index i = 1; i < model.bodies(); ++i) {
    const Index p = model.parent(i);
    // ⁰ᵢX = ⁱ⁻¹ᵢX ⁰ᵢ₋₁X
    op.Xb.block(blk(i - 1), 0, 6, 6) = p == 0 ? Xup[i] : Matrix6<S>(Xup[i] * op.Xb.block(blk(p - 1), 0, 6, 6));
    op.X.block(blk(i - 1), blk(i - 1), 6, 6).setIdentity();
    for (Index k = 1; k < i; ++k)  // ᵏᵢX = ⁱ⁻¹ᵢX ᵏᵢ₋₁X for every link k above i
      if (p != 0 && model.isAncestor(k, p))
        op.X.block(blk(i - 1), blk(k - 1), 6, 6) = Xup[i] * op.X.block(blk(p - 1), blk(k - 1), 6, 6);
    const Joint<S>& j = model.joint(i);
    op.Phi.block(blk(i - 1), model.vIndex(i) - op.db, 6, j.nv) = j.Phi.leftCols(j.nv);
    op.Mq.block(blk(i - 1), blk(i - 1), 6, 6) = model.inertia(i).toMatrix();
  }
  op.Phib = model.joint(0).Phi.leftCols(op.db);
  op.Mb = model.inertia(0).toMatrix();

  op.B = MatrixX<S>::Zero(6 * op.m, 6 * N);
  MatrixX<S> Jb_base = MatrixX<S>::Zero(6 * op.m, 6);
  for (Index e = 0; e < op.m; ++e) {
    const Frame<S>& f = model.frame(frames[e]);
    if (f.body == 0) Jb_base.block(6 * e, 0, 6, 6) = f.placement.toMatrix();  // a frame on the base itself
    else op.B.block(6 * e, blk(f.body - 1), 6, 6) = f.placement.toMatrix();
  }
  op.D = op.B.transpose();
  op.Jb = op.B * op.Xb + Jb_base;
  op.Jq = op.B * op.X * op.Phi;
  return op;
}

}  // namespace unidyn::reference
