#pragma once
/// Frame Jacobians (paper Eqs. 13–14): Ve = Jb Vb + Jq q̇, with the base columns first, so that for any
/// frame J = [Jb Φb  Jq] (Φb = 1 for a 6-DoF base, absent for a fixed base), and the drift term J̇ q̇.
/// Call forwardKinematics first (with v for the drift). O(depth) per frame, no heap allocation.

#include "unidyn/algorithm/kinematics.hpp"

namespace unidyn {

/// Coordinates of a frame quantity: the frame's own axes at its origin (Local, the paper's), or world-aligned
/// axes at the frame origin (WorldAligned: linear rows are the derivative of the origin's world position).
enum class ReferenceFrame { Local, WorldAligned };

/// The base columns of a Jacobian (the paper's Jb; Jb Φb for a partial base).
template <typename Derived>
auto baseJacobian(const Eigen::MatrixBase<Derived>& J, Index base_dofs) {
  return J.leftCols(base_dofs);
}
/// The joint columns of a Jacobian (the paper's Jq).
template <typename Derived>
auto linkJacobian(const Eigen::MatrixBase<Derived>& J, Index base_dofs) {
  return J.rightCols(J.cols() - base_dofs);
}

namespace detail {
/// The free-mode columns of a frame Jacobian along the frame's path to the root: each DoF's motion (ω, v_o) with v_o
/// the velocity of the frame's origin, rotated by R into the Jacobian's axes. mode(j, k) gives DoF k of joint j's
/// (ω, v_o) in the axes R maps from. Zero columns for the DoFs that do not move the frame.
template <typename S, typename Out, typename Mode>
void frameJacobianColumns(const Model<S>& model, Index f, const Matrix3<S>& R, Out& J, Mode&& mode) {
  J.setZero();
  for (Index j = model.frame(f).body; j >= 0; j = model.parent(j))
    for (int k = 0; k < model.joint(j).nv; ++k) {
      Vector3<S> w, v;
      mode(j, k, w, v);
      const Index c = model.vIndex(j) + k;
      J.col(c).template head<3>() = R * w;
      J.col(c).template tail<3>() = R * v;
    }
}
}  // namespace detail

/// 6 × nv Jacobian of frame f (angular rows first) into J (zero columns for joints not supporting f).
template <typename S, typename Out>
void frameJacobian(const Model<S>& model, const Data<S>& data, Index f, ReferenceFrame rf,
                   const Eigen::MatrixBase<Out>& J_) {
  auto& J = const_cast<Eigen::MatrixBase<Out>&>(J_);
  const Frame<S>& fr = model.frame(f);
  const Transform<S> X_f = fr.placement * data.X_world[fr.body];
  const Vector3<S>& p_f = X_f.r;
  // world axes, then the frame's for Local
  const Matrix3<S> R = rf == ReferenceFrame::WorldAligned ? Matrix3<S>(Matrix3<S>::Identity()) : X_f.E;
  detail::frameJacobianColumns(model, f, R, J, [&](Index j, int k, Vector3<S>& w, Vector3<S>& v) {
    const Matrix3<S> R_j = data.X_world[j].E.transpose();
    const Vector3<S> d = p_f - data.X_world[j].r;  // from body j's origin to the frame origin
    w = R_j * model.joint(j).Phi.col(k).template head<3>();
    v = R_j * model.joint(j).Phi.col(k).template tail<3>() + w.cross(d);
  });
}

/// The same Jacobian from the composite-rigid-body pass's base-coordinate quantities (call compositeInertiasInBase
/// or crba first, not forwardKinematics): each column is a DoF's free mode Φ' in base coordinates at the base origin,
/// shifted to the frame origin and rotated into `rf` axes. Used by the reduced operators, whose pass gives Φ' anyway.
template <typename S, typename Out>
void frameJacobianInBase(const Model<S>& model, const Data<S>& data, Index f, ReferenceFrame rf,
                         const Eigen::MatrixBase<Out>& J_) {
  auto& J = const_cast<Eigen::MatrixBase<Out>&>(J_);
  const Frame<S>& fr = model.frame(f);
  const Transform<S> X_f = fr.placement * data.X_base[fr.body];  // base → frame
  // Local: the frame's axes; WorldAligned: the world's, the base's rotation in the world being X_up[0]'s
  const Matrix3<S> R = rf == ReferenceFrame::Local ? X_f.E : Matrix3<S>(data.X_up[0].E.transpose());
  detail::frameJacobianColumns(model, f, R, J, [&](Index j, int k, Vector3<S>& w, Vector3<S>& v) {
    const auto s = data.Phi_base.col(model.vIndex(j) + k);
    w = s.template head<3>();
    v = s.template tail<3>() - X_f.r.cross(w);  // the frame origin's velocity, base axes
  });
}

namespace detail {
// A frame acceleration given in the frame's own coordinates, in `rf` coordinates; world-aligned, the linear
// part is the classical acceleration of the frame origin, R (v̇ + ω × v).
template <typename S>
Motion<S> frameAccelerationIn(const Model<S>& model, const Data<S>& data, Index f, ReferenceFrame rf,
                              const Motion<S>& a_local) {
  if (rf == ReferenceFrame::Local) return a_local;
  const Frame<S>& fr = model.frame(f);
  const Motion<S> V = fr.placement.apply(data.V[fr.body]);
  const Matrix3<S> R = (fr.placement * data.X_world[fr.body]).E.transpose();
  return Motion<S>(Vector3<S>(R * a_local.angular()), Vector3<S>(R * (a_local.linear() + V.angular().cross(V.linear()))));
}
}  // namespace detail

/// Twist of frame f in `rf` coordinates (after forwardKinematics(q, v)).
template <typename S>
Motion<S> frameVelocity(const Model<S>& model, const Data<S>& data, Index f, ReferenceFrame rf) {
  const Frame<S>& fr = model.frame(f);
  const Motion<S> V = fr.placement.apply(data.V[fr.body]);
  if (rf == ReferenceFrame::Local) return V;
  const Matrix3<S> R = (fr.placement * data.X_world[fr.body]).E.transpose();
  return Motion<S>(Vector3<S>(R * V.angular()), Vector3<S>(R * V.linear()));
}

/// Acceleration of frame f in `rf` coordinates (after forwardKinematics(q, v, q̈)).
template <typename S>
Motion<S> frameAcceleration(const Model<S>& model, const Data<S>& data, Index f, ReferenceFrame rf) {
  const Frame<S>& fr = model.frame(f);
  return detail::frameAccelerationIn(model, data, f, rf, fr.placement.apply(data.A[fr.body]));
}

/// J̇ q̇ of frame f: its acceleration with q̈ = 0, in `rf` coordinates (after forwardKinematics(q, v)).
template <typename S>
Motion<S> frameJacobianDrift(const Model<S>& model, const Data<S>& data, Index f, ReferenceFrame rf) {
  const Frame<S>& fr = model.frame(f);
  return detail::frameAccelerationIn(model, data, f, rf, fr.placement.apply(data.a_vp[fr.body]));
}

/// All end-effectors at once (model.endEffectors(), stacked in that order; Eq. 14):
/// data.J_ee = [Jb Jq] (6m × nv) and, when forwardKinematics had v, data.V_ee = Ve and data.drift_ee = J̇ q̇.
template <typename S>
void endEffectorJacobians(const Model<S>& model, Data<S>& data, ReferenceFrame rf, bool with_velocity = true) {
  const auto& ee = model.endEffectors();
  for (size_t e = 0; e < ee.size(); ++e) {
    const Index row = 6 * static_cast<Index>(e);
    frameJacobian(model, data, ee[e], rf, data.J_ee.middleRows(row, 6));
    if (with_velocity) {
      data.V_ee.template segment<6>(row) = frameVelocity(model, data, ee[e], rf).data;
      data.drift_ee.template segment<6>(row) = frameJacobianDrift(model, data, ee[e], rf).data;
    }
  }
}

}  // namespace unidyn
