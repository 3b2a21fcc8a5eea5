#pragma once
/// The generalized inertia by the composite-rigid-body algorithm. For a 6-DoF base it is the paper's block
/// matrix [Mp Map; Map^T Ma] ((6 + d) × (6 + d)), with Mp = Ic_base[0], the whole system's composite inertia at the base.
///
/// Everything is expressed in the base's coordinates, about the base's origin: the body inertias and free modes are
/// carried there once each, after which a subtree's composite inertia is a plain sum, and each entry of M is one
/// dot product, M(k, k') = Φ'_k^T (Ic_i' Φ'_k') (primes: base coordinates), visited only for DoF pairs on one path
/// to the root (the tree's sparsity): k' runs over k's subtree, contiguous in depth-first order. This is the paper's
/// reading of Map literally, each column a subtree's composite inertia carried to the base times Φᵢ. The base frame,
/// not the world, keeps the lever arms robot-sized, so a base far from the world origin costs no precision.
/// O(n · depth), no heap.

#include "unidyn/algorithm/kinematics.hpp"

namespace unidyn {

namespace detail {

/// out = X_BC * X_AB (= X_AC), written out element by element: Transform's operator* goes through Eigen's 3 × 3
/// column expressions, half again as slow, and this is the base → body recursion of CRBA.
template <typename S>
void composeInto(const Transform<S>& X_BC, const Transform<S>& X_AB, Transform<S>& out) {
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r)
      out.E(r, c) = X_BC.E(r, 0) * X_AB.E(0, c) + X_BC.E(r, 1) * X_AB.E(1, c) + X_BC.E(r, 2) * X_AB.E(2, c);
    out.r[c] = X_AB.r[c] + X_AB.E(0, c) * X_BC.r[0] + X_AB.E(1, c) * X_BC.r[1] + X_AB.E(2, c) * X_BC.r[2];
  }
}

}  // namespace detail

/// The composite-rigid-body quantities in base coordinates, everything of CRBA but M itself: data.X_up;
/// data.X_base (base → body); data.Ic_base (each subtree's composite inertia in base coordinates, about the base
/// origin; Ic_base[0] = Mp); data.Phi_base (6 × nv, each DoF's free mode in base coordinates); data.F_base (6 × nv,
/// Icᵢ times those: for a 6-DoF base its joint columns are Map, Eq. 28's subtree inertias carried to the base times
/// Φᵢ). first_dof: F_base's columns before it are left as they were (the reduced operators of a free base read Mp
/// from Ic_base[0] and need only the joints' columns).
template <typename S, typename Q>
void compositeInertiasInBase(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q, Index first_dof = 0) {
  const Index N = model.bodies();
  // base to tip: placements (a loop of their own: detail::linkTransforms), then base → body transforms, then each
  // body's inertia and free modes in base coordinates. The last two are separate loops: the inertia's transform
  // reads X in three- and four-wide loads, and an X just written element by element (composeInto) is still in the
  // store buffer, which cannot forward one load from several stores, so each such load waits for the stores to
  // retire (perf: a tenth of Panda's CRBA on that one load).
  detail::linkTransforms(model, data, q);
  for (Index i = 0; i < N; ++i) {
    const Index p = model.parent(i);
    if (p < 0)
      data.X_base[i] = Transform<S>::Identity();
    else if (p == 0)
      data.X_base[i] = data.X_up[i];
    else
      detail::composeInto(data.X_up[i], data.X_base[p], data.X_base[i]);
  }
  for (Index i = 0; i < N; ++i) {
    const Joint<S>& j = model.joint(i);
    const Index iv = model.vIndex(i);
    if (model.parent(i) < 0) {
      data.Ic_base[i] = model.inertia(i);
      for (int k = 0; k < j.nv; ++k) data.Phi_base.col(iv + k) = j.Phi.col(k);
      continue;
    }
    const Transform<S>& X = data.X_base[i];
    model.inertia(i).transformBackInto(X, data.Ic_base[i]);  // X^T Mᵢ X
    jointFreeModesIn(j, X, data.Phi_base.middleCols(iv, j.nv));
  }
  // tip to base: composite inertias, now a plain sum (Icλ += Icᵢ)
  for (Index i = N; i-- > 1;) data.Ic_base[model.parent(i)] += data.Ic_base[i];
  // F_k = Icᵢ Φ'_k for each DoF k of joint i (the momentum its unit rate gives the subtree)
  const Index nv = model.nv();
  for (Index k = first_dof; k < nv; ++k) {
    // three-wide throughout: a six-wide load of halves just stored three-wide stalls store forwarding
    const RigidInertia<S>& I = data.Ic_base[model.jointOfDof(k)];
    const Vector3<S> w = data.Phi_base.col(k).template head<3>(), v = data.Phi_base.col(k).template tail<3>();
    data.F_base.col(k).template head<3>() = I.I * w + I.h.cross(v);
    data.F_base.col(k).template tail<3>() = I.mass * v - I.h.cross(w);
  }
}

/// M(q) into data.M (both triangles), and everything compositeInertiasInBase fills.
template <typename S, typename Q>
const MatrixX<S>& crba(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q) {
  compositeInertiasInBase(model, data, q);
  const Index nv = model.nv();
  Index k0 = 0;
  if (model.joint(0).type == JointType::Free && model.subtreeEnd(0) == model.bodies()) {
    // a free root's Φ' is the identity and its subtree everything: its six rows of M are F's, e_kᵀ F_k' (the
    // paper's [Mp Map], 63 of the 91 entries on the one-arm space robot, copied rather than each a dot product)
    data.M.template topRows<6>() = data.F_base;
    data.M.bottomLeftCorner(nv - 6, 6) = data.F_base.rightCols(nv - 6).transpose();
    for (int c = 0; c < 6; ++c)  // Mp from F's upper triangle (a body's inertia can be symmetric only to rounding)
      for (int r = c + 1; r < 6; ++r) data.M(r, c) = data.M(c, r);
    k0 = 6;
  }
  // M(k, k') = Φ'_k^T F_k' for the DoFs k' of k's subtree: contiguous in depth-first order, so one row block each;
  // six-term dot products written out (a dynamic-size Eigen product per row block costs more in set-up than in
  // arithmetic at these sizes)
  for (Index k = k0; k < nv; ++k) {
    const Index i = model.jointOfDof(k), end_body = model.subtreeEnd(i);
    const Index end = end_body < model.bodies() ? model.vIndex(end_body) : nv;
    const S* Sk = data.Phi_base.col(k).data();
    const S s0 = Sk[0], s1 = Sk[1], s2 = Sk[2], s3 = Sk[3], s4 = Sk[4], s5 = Sk[5];  // held: M's stores may alias
    S* Mc = data.M.col(k).data();
    S* Mr = data.M.data() + k;
    const Index ld = data.M.outerStride();
    for (Index k2 = k; k2 < end; ++k2) {
      const S* f = data.F_base.col(k2).data();
      const S x = s0 * f[0] + s1 * f[1] + s2 * f[2] + s3 * f[3] + s4 * f[4] + s5 * f[5];
      Mc[k2] = x;
      Mr[k2 * ld] = x;
    }
  }
  return data.M;
}

}  // namespace unidyn
