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

// X^T F: six forces from B- back to A-coordinates, row by row: f_A = [E^T n + r × E^T f; E^T f].
template <typename S>
void forceColumnsBack(const Transform<S>& X, const ColumnBlock6<S>& F, ColumnBlock6<S>& out) {
  const Matrix3<S>& E = X.E;
  const Vector3<S>& r = X.r;
  for (int a = 0; a < 3; ++a)
    out.row(3 + a) = E(0, a) * F.row(3) + E(1, a) * F.row(4) + E(2, a) * F.row(5);
  for (int a = 0; a < 3; ++a) {
    const int a1 = (a + 1) % 3, a2 = (a + 2) % 3;
    out.row(a) = E(0, a) * F.row(0) + E(1, a) * F.row(1) + E(2, a) * F.row(2) + r[a1] * out.row(3 + a2) -
                 r[a2] * out.row(3 + a1);
  }
}

// X M: six motions from A- to B-coordinates, row by row: m_B = [E w; E (v − r × w)].
template <typename S>
void motionColumns(const Transform<S>& X, const ColumnBlock6<S>& M, ColumnBlock6<S>& out) {
  const Matrix3<S>& E = X.E;
  const Vector3<S>& r = X.r;
  Eigen::Matrix<S, 3, 6, Eigen::RowMajor> v;
  for (int b = 0; b < 3; ++b) {
    const int b1 = (b + 1) % 3, b2 = (b + 2) % 3;
    v.row(b) = M.row(3 + b) - r[b1] * M.row(b2) + r[b2] * M.row(b1);
  }
  for (int a = 0; a < 3; ++a) {
    out.row(a) = E(a, 0) * M.row(0) + E(a, 1) * M.row(1) + E(a, 2) * M.row(2);
    out.row(3 + a) = E(a, 0) * v.row(0) + E(a, 1) * v.row(1) + E(a, 2) * v.row(2);
  }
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
    ColumnBlock6<S> pa = -fr.placement.toMatrix().transpose();
    ColumnBlock6<S> carried;
    for (Index i = fr.body; i >= 0; i = model.parent(i)) {
      const Joint<S>& j = model.joint(i);
      const int d = j.nv;
      ColumnBlock6<S>& ut = ws.Ut[static_cast<size_t>(i)];
      const Index p = model.parent(i);
      ws.on_path[static_cast<size_t>(i)] = e;
      if (d == 1) {
        if (j.mode_index >= 0) ut.row(0) = -j.axis_sign * pa.row(j.mode_index);  // Φ = ±e_k
        else ut.row(0).noalias() = -j.Phi.col(0).transpose() * pa;
        if (p < 0) break;
        const Vector6<S> UD = data.U[i].col(0) * data.Dinv[i](0, 0);
        pa.noalias() += UD * ut.row(0);
      } else if (d == 6) {  // a free joint (Φ = 1, the common root): it takes the whole wrench, U D⁻¹ = 1
        ut = -pa;
        if (p < 0) break;
        pa.setZero();
      } else if (d > 0) {
        ut.topRows(d).noalias() = -j.Phi.leftCols(d).transpose() * pa;
        if (p < 0) break;
        pa.noalias() += data.U[i].leftCols(d) * (data.Dinv[i].topLeftCorner(d, d) * ut.topRows(d));
      }
      if (p < 0) break;
      detail::forceColumnsBack(data.X_up[i], pa, carried);
      pa = carried;
    }
    // base to tip: a' = X_up a'_λ, q̈' = D^{-1}(u' − U^T a'), a' += Φ q̈' (u' = 0 off the path); q̈' is G's rows
    for (Index i = 0; i < model.bodies(); ++i) {
      const Joint<S>& j = model.joint(i);
      const int d = j.nv;
      const Index p = model.parent(i);
      ColumnBlock6<S>& acc = ws.Acc[static_cast<size_t>(i)];
      const bool on = ws.on_path[static_cast<size_t>(i)] == e;
      if (p < 0) {  // the root: no acceleration from a parent, q̈' = D^{-1} u'
        acc.setZero();
        if (d == 6) {  // a free root: Φ = 1
          acc.noalias() = data.Dinv[i] * ws.Ut[static_cast<size_t>(i)];
          ws.G.template block<6, 6>(model.vIndex(i), 6 * e) = acc;
        } else if (d > 0) {
          auto qdd = ws.G.block(model.vIndex(i), 6 * e, d, 6);
          qdd.noalias() = data.Dinv[i].topLeftCorner(d, d) * ws.Ut[static_cast<size_t>(i)].topRows(d);
          acc.noalias() = j.Phi.leftCols(d) * qdd;
        }
        continue;
      }
      detail::motionColumns(data.X_up[i], ws.Acc[static_cast<size_t>(p)], acc);
      if (d == 1) {
        Eigen::Matrix<S, 1, 6> qdd;
        qdd.noalias() = -data.U[i].col(0).transpose() * acc;
        if (on) qdd += ws.Ut[static_cast<size_t>(i)].row(0);
        qdd *= data.Dinv[i](0, 0);
        ws.G.row(model.vIndex(i)).template segment<6>(6 * e) = qdd;
        if (j.mode_index >= 0) acc.row(j.mode_index) += j.axis_sign * qdd;
        else acc.noalias() += j.Phi.col(0) * qdd;
      } else if (d > 0) {
        Eigen::Matrix<S, Eigen::Dynamic, 6, Eigen::RowMajor, 6, 6> r = -data.U[i].leftCols(d).transpose() * acc;
        if (on) r += ws.Ut[static_cast<size_t>(i)].topRows(d);
        const Eigen::Matrix<S, Eigen::Dynamic, 6, Eigen::RowMajor, 6, 6> qdd = data.Dinv[i].topLeftCorner(d, d) * r;
        ws.G.block(model.vIndex(i), 6 * e, d, 6) = qdd;
        acc.noalias() += j.Phi.leftCols(d) * qdd;
      }
    }
    // column block e: every grasp frame's acceleration under grasp e's unit wrenches
    for (Index k = 0; k < ws.m; ++k) {
      const Frame<S>& fk = model.frame(sys.frames()[static_cast<size_t>(k)]);
      ColumnBlock6<S> blk;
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
