#pragma once
/// The generalized inertia by the composite-rigid-body algorithm. For a 6-DoF base it is the paper's block
/// matrix [Mp Map; Map^T Ma] ((6 + d) × (6 + d)), with Mp = Ic[0], the whole system's composite inertia at the base.
/// Only the blocks of joint pairs on one branch are visited (the tree's sparsity); O(n · depth), no heap.

#include "unidyn/algorithm/kinematics.hpp"

namespace unidyn {

/// M(q) into data.M (both triangles); also data.Ic, the composite inertias, and data.X_up.
template <typename S, typename Q>
const MatrixX<S>& crba(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q) {
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    data.X_up[i] = jointTransform(j, q.segment(model.qIndex(i), j.nq)) * model.jointPlacement(i);
    data.Ic[i] = model.inertia(i);
  }
  // tip to base: composite inertias Icλ += X^T Icᵢ X
  for (Index i = model.bodies(); i-- > 1;) data.Ic[model.parent(i)] += data.Ic[i].transformedBack(data.X_up[i]);
  // each joint's columns: F = Icᵢ Φᵢ carried down to every ancestor j, M_ji = Φⱼ^T F
  Vector6<S> Mji;
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& ji = model.joint(i);
    const int di = ji.nv;
    if (di == 0) continue;
    const Index vi = model.vIndex(i);
    Matrix6<S> F;  // first di columns used
    for (int k = 0; k < di; ++k) F.col(k) = (data.Ic[i] * jointMotion(ji, Vector6<S>::Unit(k))).data;
    for (int k = 0; k < di; ++k) {
      jointProject(ji, Vector6<S>(F.col(k)), Mji.head(di));
      for (int r = 0; r < di; ++r) data.M(vi + r, vi + k) = Mji[r];
    }
    for (int a = 0; a < di; ++a)  // exactly symmetric
      for (int b = a + 1; b < di; ++b) data.M(vi + a, vi + b) = data.M(vi + b, vi + a);
    for (Index j = i; model.parent(j) >= 0;) {
      for (int k = 0; k < di; ++k) F.col(k) = data.X_up[j].applyTranspose(Force<S>(Vector6<S>(F.col(k)))).data;
      j = model.parent(j);
      const Joint<S>& jj = model.joint(j);
      const int dj = jj.nv;
      if (dj == 0) continue;
      const Index vj = model.vIndex(j);
      for (int k = 0; k < di; ++k) {
        jointProject(jj, Vector6<S>(F.col(k)), Mji.head(dj));
        for (int r = 0; r < dj; ++r) data.M(vj + r, vi + k) = data.M(vi + k, vj + r) = Mji[r];
      }
    }
  }
  return data.M;
}

}  // namespace unidyn
