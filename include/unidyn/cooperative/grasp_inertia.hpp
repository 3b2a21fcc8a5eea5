#pragma once
/// The grasping frames' inverse operational-space inertia H = J M^{-1} J^T of the whole system (base included: by
/// the matrix inversion lemma this is the paper's J M^{-1} J^T + Jb Mp^{-1} Jb^T, Eq. 48 and notes erratum 4), by
/// the articulated-body recursion: the six unit wrenches of one grasp, applied to the robot at its frame, are
/// carried tip to base through the articulated inertias of the last aba pass (velocity terms and τ zero), and the
/// accelerations they cause are carried base to tip. The same sweep gives G = M^{-1} J^T (each DoF's response to
/// the unit wrenches), so the closed chain's q̈ = q̈_open − G fe costs no further sweep. O(m · n) 6 × 6 steps, no
/// dense inverse, no heap allocation. Also the response of q̈ to given grasp wrenches by one sweep
/// (graspWrenchResponse), which needs no G.
///
/// Both read data.X_up, data.U, data.Dinv from an aba (or forwardDynamics) at the configuration wanted.

#include "unidyn/cooperative/workspace.hpp"

namespace unidyn {

namespace detail {

// X^T F, column by column: forces from B- back to A-coordinates (six at once).
template <typename S>
void forceColumnsBack(const Transform<S>& X, const Matrix6<S>& F, Matrix6<S>& out) {
  const Eigen::Matrix<S, 3, 6> fl = X.E.transpose() * F.template bottomRows<3>();
  out.template topRows<3>().noalias() = X.E.transpose() * F.template topRows<3>();
  for (int k = 0; k < 6; ++k) out.template topRows<3>().col(k) += X.r.cross(Vector3<S>(fl.col(k)));
  out.template bottomRows<3>() = fl;
}

// X M, column by column: motions from A- to B-coordinates (six at once).
template <typename S>
void motionColumns(const Transform<S>& X, const Matrix6<S>& M, Matrix6<S>& out) {
  Eigen::Matrix<S, 3, 6> v = M.template bottomRows<3>();
  for (int k = 0; k < 6; ++k) v.col(k) -= X.r.cross(Vector3<S>(M.template topRows<3>().col(k)));
  out.template topRows<3>().noalias() = X.E * M.template topRows<3>();
  out.template bottomRows<3>().noalias() = X.E * v;
}

}  // namespace detail

/// H (6m × 6m, grasp-frame coordinates) into ws.H and G = M^{-1} J^T (nv × 6m) into ws.G. After
/// aba/forwardDynamics at q.
template <typename S>
const MatrixX<S>& graspInverseInertia(const CooperativeSystem<S>& sys, const Data<S>& data, ClosedChainWorkspace<S>& ws) {
  const Model<S>& model = sys.robot();
  for (Index e = 0; e < ws.m; ++e) {
    const Frame<S>& fr = model.frame(sys.frames()[static_cast<size_t>(e)]);
    // tip to base along the grasp's path: p' = −X_f^T (the unit wrenches on the robot, body coordinates; aba's
    // pᴬ −= fext), u' = −Φ^T p', and U D^{-1} u' added before p' moves to the parent
    Matrix6<S> pa = -fr.placement.toMatrix().transpose();
    for (Index i = fr.body; i >= 0; i = model.parent(i)) {
      const Joint<S>& j = model.joint(i);
      const int d = j.nv;
      Matrix6<S>& ut = ws.Ut[static_cast<size_t>(i)];
      const Index p = model.parent(i);
      ws.on_path[static_cast<size_t>(i)] = e;
      if (d == 1) {
        ut.row(0).noalias() = -j.Phi.col(0).transpose() * pa;
        if (p < 0) break;
        pa.noalias() += (data.U[i].col(0) * data.Dinv[i](0, 0)) * ut.row(0);
      } else if (d == 6) {  // fixed size: a free base, the common root
        ut.noalias() = -j.Phi.template leftCols<6>().transpose() * pa;
        if (p < 0) break;
        pa.noalias() += data.U[i] * (data.Dinv[i] * ut);
      } else if (d > 0) {
        ut.topRows(d).noalias() = -j.Phi.leftCols(d).transpose() * pa;
        if (p < 0) break;
        pa.noalias() += data.U[i].leftCols(d) * (data.Dinv[i].topLeftCorner(d, d) * ut.topRows(d));
      }
      if (p < 0) break;
      Matrix6<S> carried;
      detail::forceColumnsBack(data.X_up[i], pa, carried);
      pa = carried;
    }
    // base to tip: a' = X_up a'_λ, q̈' = D^{-1}(u' − U^T a'), a' += Φ q̈' (u' = 0 off the path); q̈' is G's rows
    for (Index i = 0; i < model.bodies(); ++i) {
      const Joint<S>& j = model.joint(i);
      const int d = j.nv;
      const Index p = model.parent(i);
      Matrix6<S>& acc = ws.Acc[static_cast<size_t>(i)];
      const bool on = ws.on_path[static_cast<size_t>(i)] == e;
      if (p < 0) {  // the root: no acceleration from a parent, q̈' = D^{-1} u'
        acc.setZero();
        if (d > 0) {
          auto qdd = ws.G.block(model.vIndex(i), 6 * e, d, 6);
          qdd.noalias() = data.Dinv[i].topLeftCorner(d, d) * ws.Ut[static_cast<size_t>(i)].topRows(d);
          acc.noalias() = j.Phi.leftCols(d) * qdd;
        }
        continue;
      }
      detail::motionColumns(data.X_up[i], ws.Acc[static_cast<size_t>(p)], acc);
      if (d == 1) {
        Eigen::Matrix<S, 1, 6> qdd = -data.U[i].col(0).transpose() * acc;
        if (on) qdd += ws.Ut[static_cast<size_t>(i)].row(0);
        qdd *= data.Dinv[i](0, 0);
        ws.G.row(model.vIndex(i)).template segment<6>(6 * e) = qdd;
        acc.noalias() += j.Phi.col(0) * qdd;
      } else if (d > 0) {
        Eigen::Matrix<S, Eigen::Dynamic, 6, 0, 6, 6> r = -data.U[i].leftCols(d).transpose() * acc;
        if (on) r += ws.Ut[static_cast<size_t>(i)].topRows(d);
        const Eigen::Matrix<S, Eigen::Dynamic, 6, 0, 6, 6> qdd = data.Dinv[i].topLeftCorner(d, d) * r;
        ws.G.block(model.vIndex(i), 6 * e, d, 6) = qdd;
        acc.noalias() += j.Phi.leftCols(d) * qdd;
      }
    }
    // column block e: every grasp frame's acceleration under grasp e's unit wrenches
    for (Index k = 0; k < ws.m; ++k) {
      const Frame<S>& fk = model.frame(sys.frames()[static_cast<size_t>(k)]);
      Matrix6<S> blk;
      detail::motionColumns(fk.placement, ws.Acc[static_cast<size_t>(fk.body)], blk);
      ws.H.block(6 * k, 6 * e, 6, 6) = blk;
    }
    for (Index i = fr.body; i >= 0; i = model.parent(i)) ws.on_path[static_cast<size_t>(i)] = -1;
  }
  return ws.H;
}

/// Δq̈ = −M^{-1} J^T fe: the change of q̈ when each grasp frame exerts fe_e on the object (so the object pushes −fe_e
/// on the robot), fe stacked 6 per grasp in the frames' coordinates, into ws.dqdd. One sweep tip to base over the
/// support and one base to tip over every body. After aba/forwardDynamics at q.
template <typename S, typename Fe>
const VectorX<S>& graspWrenchResponse(const CooperativeSystem<S>& sys, const Data<S>& data, ClosedChainWorkspace<S>& ws,
                                      const Eigen::MatrixBase<Fe>& fe) {
  const Model<S>& model = sys.robot();
  const auto& support = sys.supportBodies();
  for (Index i = 0; i < model.bodies(); ++i) ws.ut[static_cast<size_t>(i)].setZero();
  for (const Index i : support) ws.p[static_cast<size_t>(i)].setZero();
  for (Index e = 0; e < ws.m; ++e) {
    const Frame<S>& fr = model.frame(sys.frames()[static_cast<size_t>(e)]);
    // the wrench on the robot is −fe_e; aba's pᴬ −= fext gives + X_f^T fe_e
    ws.p[static_cast<size_t>(fr.body)] += fr.placement.applyTranspose(Force<S>(fe.template segment<6>(6 * e))).data;
  }
  for (auto it = support.rbegin(); it != support.rend(); ++it) {
    const Index i = *it;
    const Joint<S>& j = model.joint(i);
    const int d = j.nv;
    Vector6<S> pa = ws.p[static_cast<size_t>(i)];
    Vector6<S>& ut = ws.ut[static_cast<size_t>(i)];
    if (d == 1) {
      ut[0] = -j.Phi.col(0).dot(pa);
      pa += data.U[i].col(0) * (data.Dinv[i](0, 0) * ut[0]);
    } else if (d > 0) {
      ut.head(d).noalias() = -j.Phi.leftCols(d).transpose() * pa;
      pa.noalias() += data.U[i].leftCols(d) * (data.Dinv[i].topLeftCorner(d, d) * ut.head(d));
    }
    const Index p = model.parent(i);
    if (p >= 0) ws.p[static_cast<size_t>(p)] += data.X_up[i].applyTranspose(Force<S>(pa)).data;
  }
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    const int d = j.nv;
    const Index p = model.parent(i);
    Motion<S> acc = p < 0 ? Motion<S>::Zero() : data.X_up[i].apply(Motion<S>(ws.a[static_cast<size_t>(p)]));
    const Index iv = model.vIndex(i);
    if (d == 1) {
      const S qdd = data.Dinv[i](0, 0) * (ws.ut[static_cast<size_t>(i)][0] - data.U[i].col(0).dot(acc.data));
      ws.dqdd[iv] = qdd;
      acc.data += j.Phi.col(0) * qdd;
    } else if (d > 0) {
      ws.dqdd.segment(iv, d).noalias() = data.Dinv[i].topLeftCorner(d, d) *
                                         (ws.ut[static_cast<size_t>(i)].head(d) - data.U[i].leftCols(d).transpose() * acc.data);
      acc.data.noalias() += j.Phi.leftCols(d) * ws.dqdd.segment(iv, d);
    }
    ws.a[static_cast<size_t>(i)] = acc.data;
  }
  return ws.dqdd;
}

}  // namespace unidyn
