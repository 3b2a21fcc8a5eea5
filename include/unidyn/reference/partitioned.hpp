#pragma once
/// The partitioned reduced model of Appendix A (Jain–Rodriguez, Yoshida–Nenchev): the whole system's generalized
/// inertia and bias (columns of inverse dynamics, nonLinearEffects) and the frames' Jacobians, split by the index sets of any partition and
/// reduced as in Eqs. A6–A10. Handles passive DoFs anywhere. A reference for tests; allocates freely.
///
/// Appendix A writes the passive block second; here, as everywhere in unidyn, quantities are named by their set, so
/// the reduction reads the same as Eq. 28 (the paper's section 10 asks whether they differ: the tests answer).

#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "unidyn/algorithm/crba.hpp"
#include "unidyn/algorithm/jacobian.hpp"
#include "unidyn/algorithm/rnea.hpp"
#include "unidyn/model/partition.hpp"
#include "unidyn/reference/operators.hpp"

namespace unidyn::reference {

template <typename S>
struct PartitionedReduced {
  MatrixX<S> M_full, J_full;  // nv × nv, 6m × nv
  VectorX<S> C_full;          // nv
  MatrixX<S> Mp, Map, Ma;     // M_full[p, p], M_full[p, a], M_full[a, a]  (Eq. A1; its "Map" is our Map^T)
  VectorX<S> Cp, Ca;
  MatrixX<S> Jp, Ja;          // J_full[:, p], J_full[:, a]: the partitioned Jacobian columns (Eq. A3, A4)
  MatrixX<S> Mp_inv;
  MatrixX<S> M, JD, J, JT;    // Eq. A9: M = Ma − Map^T Mp^{-1} Map, J = Ja − Jp Mp^{-1} Map, JT: the transpose form
  VectorX<S> C;               // Ca − Map^T Mp^{-1} Cp

  /// T̂ = T − Map^T Mp^{-1} Tp (Eq. A9).
  VectorX<S> tauHat(const VectorX<S>& T, const VectorX<S>& Tp) const {
    return Mp.size() ? VectorX<S>(T - Map.transpose() * Mp_inv * Tp) : T;
  }
  /// q̈a from M q̈a + C = T̂ − J^T fe (Eq. A9, with fe the wrench the frames exert; Appendix A's fe acts on the robot).
  VectorX<S> forward(const VectorX<S>& T, const VectorX<S>& Tp, const VectorX<S>& fe) const {
    return M.llt().solve(tauHat(T, Tp) - JT * fe - C);
  }
  /// q̈p = −Mp^{-1}(Map q̈a + Cp − Tp + Jp^T fe) (Eq. A8).
  VectorX<S> passiveAcceleration(const VectorX<S>& qdd_a, const VectorX<S>& Tp, const VectorX<S>& fe) const {
    return -Mp_inv * (Map * qdd_a + Cp - Tp + Jp.transpose() * fe);
  }
};

template <typename S>
PartitionedReduced<S> partitionedReduced(const Model<S>& model, const Partition<S>& P, const VectorX<S>& q,
                                         const VectorX<S>& v, std::vector<Index> frames = {},
                                         ReferenceFrame rf = ReferenceFrame::Local) {
  if (frames.empty()) frames = model.endEffectors();
  PartitionedReduced<S> r;
  Data<S> d(model);
  // The generalized inertia column by column from inverse dynamics at rest (M e_k = RNEA(q, 0, e_k) − RNEA(q, 0, 0)):
  // the fast path's CRBA is not used here, so the two stay independent.
  const VectorX<S> zero = VectorX<S>::Zero(model.nv());
  const VectorX<S> at_rest = rnea(model, d, q, zero, zero);
  r.M_full.resize(model.nv(), model.nv());
  for (Index k = 0; k < model.nv(); ++k) r.M_full.col(k) = rnea(model, d, q, zero, VectorX<S>::Unit(model.nv(), k)) - at_rest;
  r.M_full = (S(0.5) * (r.M_full + r.M_full.transpose())).eval();
  r.C_full = nonLinearEffects(model, d, q, v);
  forwardKinematics(model, d, q);
  const Index m = static_cast<Index>(frames.size());
  r.J_full = MatrixX<S>::Zero(6 * m, model.nv());
  for (Index e = 0; e < m; ++e) frameJacobian(model, d, frames[e], rf, r.J_full.middleRows(6 * e, 6));

  const auto& p = P.passive();
  const auto& a = P.active();
  const Index np = P.np(), na = P.na();
  r.Mp.resize(np, np);
  r.Map.resize(np, na);
  r.Ma.resize(na, na);
  r.Cp.resize(np);
  r.Ca.resize(na);
  r.Jp.resize(6 * m, np);
  r.Ja.resize(6 * m, na);
  for (Index i = 0; i < np; ++i) {
    for (Index k = 0; k < np; ++k) r.Mp(i, k) = r.M_full(p[i], p[k]);
    for (Index k = 0; k < na; ++k) r.Map(i, k) = r.M_full(p[i], a[k]);
    r.Cp[i] = r.C_full[p[i]];
    r.Jp.col(i) = r.J_full.col(p[i]);
  }
  for (Index i = 0; i < na; ++i) {
    for (Index k = 0; k < na; ++k) r.Ma(i, k) = r.M_full(a[i], a[k]);
    r.Ca[i] = r.C_full[a[i]];
    r.Ja.col(i) = r.J_full.col(a[i]);
  }
  if (np > 0) {
    r.Mp_inv = r.Mp.inverse();
    r.JD = r.Mp_inv * r.Map;
    r.M = r.Ma - r.Map.transpose() * r.Mp_inv * r.Map;                   // Eq. A9
    r.C = r.Ca - r.Map.transpose() * r.Mp_inv * r.Cp;                    // Eq. A9
    r.J = r.Ja - r.Jp * r.JD;                                            // Eq. A9 (A10)
    r.JT = r.Ja.transpose() - r.Map.transpose() * r.Mp_inv * r.Jp.transpose();  // J^T = Ja − Map^T Mp^{-1} Jp, Eq. B8
  } else {
    r.Mp_inv.resize(0, 0);
    r.JD = MatrixX<S>::Zero(0, na);
    r.M = r.Ma;
    r.C = r.Ca;
    r.J = r.Ja;
    r.JT = r.Ja.transpose();
  }
  return r;
}

/// Appendix A's coefficients formed as printed (Eqs. A2a–e), from dense operators of the whole system in which the base
/// is one more body behind one more joint: X = [1 0; Xb X] (base → links, causal), Φ = diag(Φb, Φ), Mq = diag(Mb, Mq),
/// and Φp, Φa the columns of Φ of the passive and active sets. Any partition.
template <typename S>
struct AppendixA {
  MatrixX<S> X, Phi, Mq;     // 6(N+1) × 6(N+1), 6(N+1) × nv, 6(N+1) × 6(N+1)
  VectorX<S> a, b;           // 6(N+1): velocity-product accelerations (with the base's −g), bias forces
  MatrixX<S> Phip, Phia;     // Φ's passive and active columns
  MatrixX<S> Mp, Map, Ma;    // Φp^T X^T Mq X Φp (A2b), Φp^T X^T Mq X Φa (A2c, transposed), Φa^T X^T Mq X Φa (A2a)
  VectorX<S> Cp, Ca;         // Φp^T X^T (b + Mq a) (A2e), Φa^T X^T (b + Mq a) (A2d)
  MatrixX<S> Jp, Ja;         // the frames' Jacobian columns (Eq. A4)
  MatrixX<S> M, C, J;        // Eq. A9 (C as a column)
};

template <typename S>
AppendixA<S> appendixA(const Model<S>& model, const Partition<S>& P, const VectorX<S>& q, const VectorX<S>& v,
                       std::vector<Index> frames = {}) {
  const DenseOperators<S> op = denseOperators(model, q, frames);
  const Index N = op.N, db = op.db, nv = model.nv(), n6 = 6 * (N + 1);
  AppendixA<S> r;
  r.X = MatrixX<S>::Zero(n6, n6);
  r.X.topLeftCorner(6, 6).setIdentity();
  r.X.bottomLeftCorner(6 * N, 6) = op.Xb;
  r.X.bottomRightCorner(6 * N, 6 * N) = op.X;
  r.Phi = MatrixX<S>::Zero(n6, nv);
  r.Phi.topLeftCorner(6, db) = op.Phib;
  r.Phi.bottomRightCorner(6 * N, nv - db) = op.Phi;
  r.Mq = MatrixX<S>::Zero(n6, n6);
  r.Mq.topLeftCorner(6, 6) = op.Mb;
  r.Mq.bottomRightCorner(6 * N, 6 * N) = op.Mq;

  const VectorX<S> V = r.X * r.Phi * v;
  VectorX<S> c = VectorX<S>::Zero(n6);
  r.b = VectorX<S>::Zero(n6);
  for (Index i = 0; i < model.bodies(); ++i) {
    const Motion<S> Vi(Vector6<S>(V.template segment<6>(6 * i)));
    const Joint<S>& j = model.joint(i);
    if (i > 0) c.template segment<6>(6 * i) = Vi.cross(Motion<S>(Vector6<S>(j.Phi.leftCols(j.nv) * v.segment(model.vIndex(i), j.nv)))).data;
    r.b.template segment<6>(6 * i) = biasForce(model.inertia(i), Vi).data;
  }
  const Transform<S> X0 = jointTransform(model.joint(0), q.segment(model.qIndex(0), model.joint(0).nq)) * model.jointPlacement(0);
  c.template head<6>() = X0.apply(Motion<S>(Vector3<S>::Zero(), Vector3<S>(-model.gravity()))).data;
  r.a = r.X * c;

  const MatrixX<S> Jfull = op.jacobian();
  r.Phip.resize(n6, P.np());
  r.Phia.resize(n6, P.na());
  r.Jp.resize(Jfull.rows(), P.np());
  r.Ja.resize(Jfull.rows(), P.na());
  for (Index k = 0; k < P.np(); ++k) {
    r.Phip.col(k) = r.Phi.col(P.passive()[k]);
    r.Jp.col(k) = Jfull.col(P.passive()[k]);
  }
  for (Index k = 0; k < P.na(); ++k) {
    r.Phia.col(k) = r.Phi.col(P.active()[k]);
    r.Ja.col(k) = Jfull.col(P.active()[k]);
  }
  const MatrixX<S> XtMX = r.X.transpose() * r.Mq * r.X;
  const VectorX<S> F = r.X.transpose() * (r.b + r.Mq * r.a);
  r.Ma = r.Phia.transpose() * XtMX * r.Phia;  // A2a
  r.Mp = r.Phip.transpose() * XtMX * r.Phip;  // A2b
  r.Map = r.Phip.transpose() * XtMX * r.Phia; // A2c (Appendix A's Map is this one's transpose)
  r.Ca = r.Phia.transpose() * F;              // A2d
  r.Cp = r.Phip.transpose() * F;              // A2e
  if (P.np() > 0) {
    const MatrixX<S> Mp_inv = r.Mp.inverse();
    r.M = r.Ma - r.Map.transpose() * Mp_inv * r.Map;  // Eq. A9
    r.C = r.Ca - r.Map.transpose() * Mp_inv * r.Cp;
    r.J = r.Ja - r.Jp * Mp_inv * r.Map;
  } else {
    r.M = r.Ma;
    r.C = r.Ca;
    r.J = r.Ja;
  }
  return r;
}

}  // namespace unidyn::reference
