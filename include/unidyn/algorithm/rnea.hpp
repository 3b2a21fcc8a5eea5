#pragma once
/// Inverse dynamics by the recursive Newton–Euler algorithm (paper Eqs. 16–23 as a recursion), for every base
/// mode: the base is joint 0, so for a 6-DoF base the first six entries of τ are the base wrench fb (moment
/// first, base coordinates) that produces the given base acceleration. O(n), no heap allocation.
///
/// External wrenches: optional, one per body, each in that body's coordinates about its origin (see
/// frameWrenchToBody). Gravity: the model's, as the world's fictitious acceleration −g.

#include "unidyn/algorithm/kinematics.hpp"

namespace unidyn {

/// A wrench applied at frame f (frame coordinates, moment about the frame origin) as a body wrench.
template <typename S>
Force<S> frameWrenchToBody(const Model<S>& model, Index f, const Force<S>& wrench_in_frame) {
  return model.frame(f).placement.applyTranspose(wrench_in_frame);
}

namespace detail {
// The world's spatial acceleration −g, seen in the base's parent (world) coordinates.
template <typename S>
Motion<S> gravityAcceleration(const Model<S>& model) {
  return Motion<S>(Vector3<S>::Zero(), Vector3<S>(-model.gravity()));
}
}  // namespace detail

/// τ = M(q) q̈ + C(q, q̇) q̇ + g(q) − Σ Jᵢ^T fext,ᵢ. q: nq; v, qdd: nv; fext: null or model.bodies() wrenches.
/// Result in data.tau; also data.f (joint interaction wrenches), data.X_up, data.V and data.A_g (not X_world).
template <typename S, typename Q, typename V, typename Qdd>
const VectorX<S>& rnea(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q, const Eigen::MatrixBase<V>& v,
                       const Eigen::MatrixBase<Qdd>& qdd, const std::vector<Force<S>>* fext = nullptr) {
  const Motion<S> a_world = detail::gravityAcceleration(model);
  // base to tip: placements, then twists, accelerations, body forces fᵢ = Mᵢ V̇ᵢ + Vᵢ ×* Mᵢ Vᵢ − fext,ᵢ (Eq. 16)
  detail::linkTransforms(model, data, q);
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    const Transform<S>& X = data.X_up[i];
    const Index p = model.parent(i);
    const Index iv = model.vIndex(i);
    const RigidInertia<S>& I = model.inertia(i);
    if (j.mode_index >= 0 && p >= 0) {
      // Φ = ±e_k (an aligned revolute or prismatic joint, k = mode_index): Φ q̇ and Φ q̈ add to one entry, and
      // Vᵢ × Φ q̇ is a cross product with a unit axis (the 6 × 6 forms spend a body's sixth on zeros)
      const unsigned k = static_cast<unsigned>(j.mode_index) % 6u;
      const S w = j.axis_sign * v[iv];
      Motion<S> Vi = X.apply(data.V[p]);
      Motion<S> Ai = X.apply(data.A_g[p]);
      Vi.data[k] += w;
      Ai.data[k] += j.axis_sign * qdd[iv];
      detail::addCrossUnitAxis(Vi, j.mode_index, w, Ai);
      data.V[i] = Vi;
      data.A_g[i] = Ai;
      data.f[i] = I * Ai + biasForce(I, Vi);
      if (fext) data.f[i] -= (*fext)[i];
      continue;
    }
    // jointMotion written out for the one-DoF joints: GCC keeps it out of line here, a call per body that cost a
    // 6-DoF arm a tenth of its RNEA (aba does the same)
    Motion<S> vJ, aJ;
    if (j.nv == 1) {
      vJ = Motion<S>(Vector6<S>(j.Phi.col(0) * v[iv]));
      aJ = Motion<S>(Vector6<S>(j.Phi.col(0) * qdd[iv]));
    } else if (j.nv == 0) {  // a fixed root or a fixed joint: no call
      vJ = aJ = Motion<S>::Zero();
    } else {
      vJ = jointMotion(j, v.segment(iv, j.nv));
      aJ = jointMotion(j, qdd.segment(iv, j.nv));
    }
    data.V[i] = p < 0 ? vJ : X.apply(data.V[p]) + vJ;
    if (p < 0)
      data.A_g[i] = X.apply(a_world) + aJ;
    else
      data.A_g[i] = X.apply(data.A_g[p]) + aJ + data.V[i].cross(vJ);
    data.f[i] = I * data.A_g[i];
    if (p >= 0 || j.nv > 0) data.f[i] += biasForce(I, data.V[i]);  // a fixed root does not move: V = 0
    if (fext) data.f[i] -= (*fext)[i];
  }
  // tip to base: project onto the joints, carry the rest to the parent (fλ += X^T fᵢ, Eq. 17)
  for (Index i = model.bodies(); i-- > 0;) {
    const Joint<S>& j = model.joint(i);
    if (j.mode_index >= 0)
      data.tau[model.vIndex(i)] = j.axis_sign * data.f[i].data[static_cast<unsigned>(j.mode_index) % 6u];
    else if (j.nv == 1)  // jointProject's one-DoF case, in line (as above)
      data.tau[model.vIndex(i)] = j.Phi.col(0).dot(data.f[i].data);
    else if (j.nv > 0)
      jointProject(j, data.f[i].data, data.tau.segment(model.vIndex(i), j.nv));
    const Index p = model.parent(i);
    if (p >= 0) data.f[p] += data.X_up[i].applyTranspose(data.f[i]);
  }
  return data.tau;
}

/// Joint reaction (constraint) wrenches Φᶜᵢ^T fᵢ (paper section 3) from the last rnea call, into data.reaction.
template <typename S>
void jointReactions(const Model<S>& model, Data<S>& data) {
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    data.reaction[i].head(6 - j.nv) = j.PhiC.leftCols(6 - j.nv).transpose() * data.f[i].data;
  }
}

/// Nonlinear effects C(q, q̇) q̇ + g(q) (= rnea with q̈ = 0), into data.tau.
template <typename S, typename Q, typename V>
const VectorX<S>& nonLinearEffects(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q,
                                   const Eigen::MatrixBase<V>& v) {
  return rnea(model, data, q, v, VectorX<S>::Zero(model.nv()));
}

/// Gravity vector g(q) (= rnea with q̇ = q̈ = 0), into data.tau.
template <typename S, typename Q>
const VectorX<S>& gravityVector(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q) {
  return rnea(model, data, q, VectorX<S>::Zero(model.nv()), VectorX<S>::Zero(model.nv()));
}

}  // namespace unidyn
