#pragma once
/// The partitioned reduced model of Appendix A (Jain–Rodriguez, Yoshida–Nenchev): the whole system's generalized
/// inertia and bias (crba, nonLinearEffects) and the frames' Jacobians, split by the index sets of any partition and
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
  r.M_full = crba(model, d, q);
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

}  // namespace unidyn::reference
