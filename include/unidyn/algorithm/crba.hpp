#pragma once
/// The generalized inertia by the composite-rigid-body algorithm. For a 6-DoF base it is the paper's block
/// matrix [Mp Map; Map^T Ma] ((6 + d) × (6 + d)), with Mp = Ic[0], the whole system's composite inertia at the base.
/// Only the blocks of joint pairs on one branch are visited (the tree's sparsity); O(n · depth), no heap.

#include "unidyn/algorithm/kinematics.hpp"

namespace unidyn {

/// M(q) into data.M (both triangles); also data.Ic, the composite inertias.
template <typename S, typename Q>
const MatrixX<S>& crba(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q) {
  forwardKinematics(model, data, q);
  for (Index i = 0; i < model.bodies(); ++i) data.Ic[i] = model.inertia(i);
  // tip to base: composite inertias Icλ += X^T Icᵢ X
  for (Index i = model.bodies(); i-- > 1;) data.Ic[model.parent(i)] += data.Ic[i].transformedBack(data.X_up[i]);
  // each joint's columns: F = Icᵢ Φᵢ carried down to every ancestor j, M_ji = Φⱼ^T F
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& ji = model.joint(i);
    if (ji.nv == 0) continue;
    Matrix6<S> F;  // first ji.nv columns used
    for (int k = 0; k < ji.nv; ++k) F.col(k) = (data.Ic[i] * Motion<S>(Vector6<S>(ji.Phi.col(k)))).data;
    const Index vi = model.vIndex(i);
    const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> Mii = ji.Phi.leftCols(ji.nv).transpose() * F.leftCols(ji.nv);
    data.M.block(vi, vi, ji.nv, ji.nv) = S(0.5) * (Mii + Mii.transpose());  // exactly symmetric
    for (Index j = i; model.parent(j) >= 0;) {
      for (int k = 0; k < ji.nv; ++k) F.col(k) = data.X_up[j].applyTranspose(Force<S>(Vector6<S>(F.col(k)))).data;
      j = model.parent(j);
      const Joint<S>& jj = model.joint(j);
      if (jj.nv == 0) continue;
      const Index vj = model.vIndex(j);
      data.M.block(vj, vi, jj.nv, ji.nv) = jj.Phi.leftCols(jj.nv).transpose() * F.leftCols(ji.nv);
      data.M.block(vi, vj, ji.nv, jj.nv) = data.M.block(vj, vi, jj.nv, ji.nv).transpose();
    }
  }
  return data.M;
}

}  // namespace unidyn
