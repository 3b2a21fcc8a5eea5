#pragma once
/// The position stage's Jacobians: the frames' Jacobians [Jp Ja] from the composite-inertia pass's base-coordinate
/// free modes (frameJacobianInBase, algorithm/jacobian.hpp) and the generalized Jacobian J = Ja − Jp JD (Eq. 41; for
/// the paper's partition J = Jq − Jb JD), for the workspace's frames or any one frame; reducedInertia, the whole
/// position stage. No heap allocation.

#include <cassert>

#include "unidyn/algorithm/jacobian.hpp"
#include "unidyn/reduced/blocks.hpp"

namespace unidyn {

namespace detail {

// The generalized Jacobians alone for ws.free_base: frame e's block of column c is X_f (Φ'_c − JD_c), X_f the motion
// transform from the base to the frame (in `rf` axes), Φ'_c the DoF's free mode in base coordinates where the DoF
// moves the frame and zero elsewhere: Jb = X_f since Φb = 1 (J = Jq − Jb JD, Eq. 41).
template <typename S>
void freeBaseGeneralizedJacobians(const Model<S>& model, const Data<S>& data, ReducedWorkspace<S>& ws, ReferenceFrame rf) {
  for (Index e = 0; e < ws.m; ++e) {
    const Frame<S>& fr = model.frame(ws.frames[e]);
    const Transform<S> X_f = fr.placement * data.X_base[fr.body];
    const Matrix3<S> R = rf == ReferenceFrame::Local ? X_f.E : Matrix3<S>(data.X_up[0].E.transpose());
    const auto put = [&](const Vector3<S>& w, const Vector3<S>& v, Index c) {
      auto Jc = ws.J.col(c).template segment<6>(6 * e);
      Jc.template head<3>() = R * w;
      Jc.template tail<3>() = R * (v - X_f.r.cross(w));  // the velocity of the frame's origin
    };
    // the DoFs that move the frame: X_f (Φ'_c − JD_c), marked so the rest get X_f (−JD_c)
    const Index mark = e + 1;
    for (Index j = fr.body; j > 0; j = model.parent(j))
      for (int k = 0; k < model.joint(j).nv; ++k) {
        const Index dof = model.vIndex(j) + k, c = dof - 6;
        put(Vector3<S>(data.Phi_base.col(dof).template head<3>() - ws.JD.col(c).template head<3>()),
            Vector3<S>(data.Phi_base.col(dof).template tail<3>() - ws.JD.col(c).template tail<3>()), c);
        ws.on_path[static_cast<size_t>(c)] = mark;
      }
    for (Index c = 0; c < ws.na; ++c)
      if (ws.on_path[static_cast<size_t>(c)] != mark)
        put(Vector3<S>(-ws.JD.col(c).template head<3>()), Vector3<S>(-ws.JD.col(c).template tail<3>()), c);
  }
}

// J's columns from the frames' full Jacobians `full` (rows × nv): out = full[:, active] − full[:, passive] JD,
// as axpys down the columns (J = Jq − Jb JD, Eq. 41).
template <typename S, typename Full, typename Out>
void generalizeColumns(const ReducedWorkspace<S>& ws, const Full& full, Out& out) {
  const Partition<S>& P = ws.partition;
  for (Index c = 0; c < ws.na; ++c) {
    auto Jc = out.col(c);
    Jc = full.col(P.active()[c]);
    for (Index k = 0; k < ws.np; ++k) Jc -= ws.JD(k, c) * full.col(P.passive()[k]);
  }
}

// The frames' Jacobians (J_full, Jp, Ja) and the generalized Jacobian J = Ja − Jp JD (Eq. 41), after Blocks.
template <typename S>
void frameJacobians(const Model<S>& model, const Data<S>& data, ReducedWorkspace<S>& ws, ReferenceFrame rf) {
  const Partition<S>& P = ws.partition;
  for (Index e = 0; e < ws.m; ++e) frameJacobianInBase(model, data, ws.frames[e], rf, ws.J_full.middleRows(6 * e, 6));
  for (Index k = 0; k < ws.np; ++k) ws.Jp.col(k) = ws.J_full.col(P.passive()[k]);
  for (Index k = 0; k < ws.na; ++k) ws.Ja.col(k) = ws.J_full.col(P.active()[k]);
  generalizeColumns(ws, ws.J_full, ws.J);
  ws.stages |= ReducedStage::Jacobians | ReducedStage::FrameJacobians;
}

}  // namespace detail

/// The generalized Jacobians of the workspace's frames at q (ws.J, 6m × na, in `rf` coordinates; Eq. 41) — stage
/// Jacobians, after Blocks (run here unless current). For a free base only J (the fast path); otherwise also the
/// frames' full Jacobians J_full, Jp, Ja (FrameJacobians). Ma and M are not formed.
template <typename S, typename Q>
void generalizedJacobians(const Model<S>& model, Data<S>& data, ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q,
                          ReferenceFrame rf = ReferenceFrame::Local) {
  detail::positionStage(model, data, ws, q);
  if (!ws.free_base) {
    detail::frameJacobians(model, data, ws, rf);
    return;
  }
  detail::freeBaseGeneralizedJacobians(model, data, ws, rf);
  ws.stages &= ~ReducedStage::FrameJacobians;  // J_full, Jp, Ja, if any, may be in another ReferenceFrame than J
  ws.stages |= ReducedStage::Jacobians;
}

/// The whole position stage at q: Mp, Map, Ma, JD, M and its factor, the frames' J_full, Jp, Ja and generalized
/// Jacobian J (in `rf` coordinates). What an earlier call at this q (in this data) formed is not formed again; the
/// Jacobians always are (rf may differ). Throws ModelError if Mp or M is not positive definite at q.
template <typename S, typename Q>
void reducedInertia(const Model<S>& model, Data<S>& data, ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q,
                    ReferenceFrame rf = ReferenceFrame::Local) {
  schurComplement(model, data, ws, q);
  if (!ws.has(ReducedStage::Factor)) factorReducedInertia(ws);
  detail::frameJacobians(model, data, ws, rf);
}

/// The generalized Jacobian Ja − Jp JD (6 × na) of any frame f, in `rf` coordinates, into out; after the position
/// stage (Blocks) in this data, which must hold that stage's composite-inertia pass (ModelError otherwise; that no
/// crba at another q ran on it since is asserted in debug builds, the check costing as much as the call) and, for
/// WorldAligned, the base placement of that q (ModelError if a kinematic pass at another q has replaced it).
template <typename S, typename Out>
void generalizedJacobian(const Model<S>& model, const Data<S>& data, ReducedWorkspace<S>& ws, Index f, ReferenceFrame rf,
                         const Eigen::MatrixBase<Out>& out_) {
  detail::requireStages(ws, ReducedStage::Blocks, "generalizedJacobian");
  if (ws.data_stamp != &data)
    throw ModelError("unidyn: generalizedJacobian: data is not the Data the position stage was computed in");
  if (rf == ReferenceFrame::WorldAligned &&
      !(data.X_up[0].E == ws.X_up0_stamp.E && data.X_up[0].r == ws.X_up0_stamp.r))
    throw ModelError("unidyn: generalizedJacobian: data's base placement is not the position stage's (a pass at "
                     "another q ran since): run the position stage again");
  assert(detail::crbaFieldsUnchanged(ws, data) && "generalizedJacobian: crba ran at another q since the position stage");
  auto& out = const_cast<Eigen::MatrixBase<Out>&>(out_);
  frameJacobianInBase(model, data, f, rf, ws.J_frame);
  detail::generalizeColumns(ws, ws.J_frame, out);  // J = Jq − Jb JD
}

}  // namespace unidyn
