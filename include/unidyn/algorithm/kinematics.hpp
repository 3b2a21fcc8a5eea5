#pragma once
/// Forward kinematics (paper section 4): body placements, twists (Eq. 8, V = Xb Vb + X Φ q̇ recursively),
/// velocity-product accelerations and accelerations, frame placements, centre of mass. O(n), no heap.

#include "unidyn/model/data.hpp"

namespace unidyn {

namespace detail {
/// Every body's link transform data.X_up[i] = X_J(q) X_T, in a loop of its own: the joints' sin and cos do not
/// depend on each other, so the processor overlaps them here, where inside a recursion each waited on the body
/// before (perf: a revolute joint's sin and cos were a fifth of RNEA's and CRBA's time on the 8-arm robot).
/// (forwardKinematics has its own loop: it also keeps X_J and X_world, so it forms X_up from X_J.)
template <typename S, typename Q>
void linkTransforms(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q) {
  const Index N = model.bodies();
  // every aligned revolute joint's sin and cos first, in one loop over the bodies' angles (0 for the other joints):
  // sinCosInPlace vectorizes it, where body by body each is a chain of dependent multiply-adds
  S* s = data.joint_sin.data();
  S* c = data.joint_cos.data();
  for (Index i = 0; i < N; ++i) {
    s[i] = model.joint(i).isAlignedRevolute() ? S(q[model.qIndex(i)]) : S(0);
  }
  sinCosInPlace(s, c, N);
  for (Index i = 0; i < N; ++i) {
    const Joint<S>& j = model.joint(i);
    if (j.isAlignedRevolute())
      alignedRevoluteLinkTransformInto(j, s[i], c[i], model.jointPlacement(i), data.X_up[i]);
    else
      linkTransformInto(j, q.segment(model.qIndex(i), j.nq), model.jointPlacement(i), data.X_up[i]);
  }
}

}  // namespace detail

/// Placements only. q: nq. Fills data.X_J, data.X_up, data.X_world.
template <typename S, typename Q>
void forwardKinematics(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q) {
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    data.X_J[i] = jointTransform(j, q.segment(model.qIndex(i), j.nq));
    data.X_up[i] = data.X_J[i] * model.jointPlacement(i);
    data.X_world[i] = i == 0 ? data.X_up[0] : data.X_up[i] * data.X_world[model.parent(i)];
  }
}

/// Placements and twists; also the velocity-product accelerations a (the paper's Ẋb Vb + Ẋ Φ q̇). v: nv.
template <typename S, typename Q, typename V>
void forwardKinematics(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q,
                       const Eigen::MatrixBase<V>& v) {
  forwardKinematics(model, data, q);
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    const Motion<S> vJ = jointMotion(j, v.segment(model.vIndex(i), j.nv));
    if (i == 0) {
      data.V[0] = vJ;  // the world does not move
      data.a_vp[0] = Motion<S>::Zero();
    } else {
      const Index p = model.parent(i);
      data.V[i] = data.X_up[i].apply(data.V[p]) + vJ;
      data.a_vp[i] = data.X_up[i].apply(data.a_vp[p]) + data.V[i].cross(vJ);
    }
  }
}

/// Placements, twists and accelerations V̇ = a + Xb V̇b + X Φ q̈ (Eq. 15). qdd: nv (base acceleration first).
template <typename S, typename Q, typename V, typename Qdd>
void forwardKinematics(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q,
                       const Eigen::MatrixBase<V>& v, const Eigen::MatrixBase<Qdd>& qdd) {
  forwardKinematics(model, data, q);
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    const Motion<S> vJ = jointMotion(j, v.segment(model.vIndex(i), j.nv));
    const Motion<S> aJ = jointMotion(j, qdd.segment(model.vIndex(i), j.nv));
    if (i == 0) {
      data.V[0] = vJ;
      data.a_vp[0] = Motion<S>::Zero();
      data.A[0] = aJ;
    } else {
      const Index p = model.parent(i);
      const Transform<S>& X = data.X_up[i];
      data.V[i] = X.apply(data.V[p]) + vJ;
      const Motion<S> c = data.V[i].cross(vJ);
      data.a_vp[i] = X.apply(data.a_vp[p]) + c;
      data.A[i] = X.apply(data.A[p]) + aJ + c;
    }
  }
}

/// World placements of every frame, from data.X_world (call forwardKinematics first).
template <typename S>
void updateFramePlacements(const Model<S>& model, Data<S>& data) {
  for (Index f = 0; f < model.frames(); ++f) {
    const Frame<S>& fr = model.frame(f);
    data.X_world_frame[f] = fr.placement * data.X_world[fr.body];
  }
}

/// World placement of one frame, from data.X_world.
template <typename S>
Transform<S> framePlacement(const Model<S>& model, const Data<S>& data, Index f) {
  return model.frame(f).placement * data.X_world[model.frame(f).body];
}

/// Centre of mass in world coordinates and total mass into data.com, data.mass (after forwardKinematics).
template <typename S>
const Vector3<S>& centerOfMass(const Model<S>& model, Data<S>& data) {
  data.com.setZero();
  for (Index i = 0; i < model.bodies(); ++i) {
    const RigidInertia<S>& I = model.inertia(i);
    // m c_world = m p + R h
    data.com += I.mass * data.X_world[i].r + data.X_world[i].E.transpose() * I.h;
  }
  data.mass = model.totalMass();
  data.com /= data.mass;
  return data.com;
}

}  // namespace unidyn
