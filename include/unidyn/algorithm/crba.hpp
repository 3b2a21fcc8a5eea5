#pragma once
/// The generalized inertia by the composite-rigid-body algorithm. For a 6-DoF base it is the paper's block
/// matrix [Mp Map; Map^T Ma] ((6 + d) × (6 + d)), with Mp = Ic[0], the whole system's composite inertia at the base.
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

/// M(q) into data.M (both triangles). Also: data.X_up; data.X_base (base → body); data.S_base (6 × nv, each DoF's
/// free mode in base coordinates); data.F_base (6 × nv, Icᵢ times those); data.Ic (each subtree's composite inertia
/// in base coordinates, about the base origin; Ic[0] = Mp).
template <typename S, typename Q>
const MatrixX<S>& crba(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q) {
  const Index N = model.bodies();
  // base to tip: placements, base → body transforms, each body's inertia and free modes in base coordinates
  for (Index i = 0; i < N; ++i) {
    const Joint<S>& j = model.joint(i);
    data.X_up[i] = linkTransform(j, q.segment(model.qIndex(i), j.nq), model.jointPlacement(i));
    const Index p = model.parent(i);
    const Index iv = model.vIndex(i);
    if (p < 0) {
      data.X_base[i] = Transform<S>::Identity();
      data.Ic[i] = model.inertia(i);
      for (int k = 0; k < j.nv; ++k) data.S_base.col(iv + k) = j.Phi.col(k);
      continue;
    }
    const Transform<S>& X = data.X_base[i] = p == 0 ? data.X_up[i] : data.X_up[i] * data.X_base[p];
    data.Ic[i] = model.inertia(i).transformedBack(X);  // X^T Mᵢ X
    if (j.type == JointType::Revolute && j.axis_index >= 0) {
      // Φ' = [ω; r × ω] with ω = E^T (±e_k), a row of E
      const Vector3<S> w = j.axis_sign * X.E.row(j.axis_index).transpose();
      data.S_base.col(iv).template head<3>() = w;
      data.S_base.col(iv).template tail<3>() = X.r.cross(w);
      continue;
    }
    for (int k = 0; k < j.nv; ++k) data.S_base.col(iv + k) = X.applyInverse(Motion<S>(Vector6<S>(j.Phi.col(k)))).data;
  }
  // tip to base: composite inertias, now a plain sum (Icλ += Icᵢ)
  for (Index i = N; i-- > 1;) data.Ic[model.parent(i)] += data.Ic[i];
  // F_k = Icᵢ Φ'_k for each DoF k of joint i (the momentum its unit rate gives the subtree)
  const Index nv = model.nv();
  for (Index k = 0; k < nv; ++k) {
    // three-wide throughout: a six-wide load of halves just stored three-wide stalls store forwarding
    const RigidInertia<S>& I = data.Ic[model.jointOfDof(k)];
    const Vector3<S> w = data.S_base.col(k).template head<3>(), v = data.S_base.col(k).template tail<3>();
    data.F_base.col(k).template head<3>() = I.I * w + I.h.cross(v);
    data.F_base.col(k).template tail<3>() = I.mass * v - I.h.cross(w);
  }
  // M(k, k') = Φ'_k^T F_k' for the DoFs k' of k's subtree: contiguous in depth-first order, so one row block each
  for (Index k = 0; k < nv; ++k) {
    const Index i = model.jointOfDof(k), end_body = model.subtreeEnd(i);
    const Index n = (end_body < model.bodies() ? model.vIndex(end_body) : nv) - k;
    data.M.col(k).segment(k, n).noalias() = data.F_base.middleCols(k, n).transpose() * data.S_base.col(k);
    data.M.row(k).segment(k + 1, n - 1) = data.M.col(k).segment(k + 1, n - 1).transpose();
  }
  return data.M;
}

}  // namespace unidyn
