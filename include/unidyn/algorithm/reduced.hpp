#pragma once
/// The unified model's reduced operators (paper Eqs. 26–28, 38, 41, 48; Appendix A): the Schur complement of the
/// generalized inertia onto the active coordinates, for any partition of the DoFs (model/partition.hpp).
///
/// With p the passive and a the active DoFs, the equations of motion of the whole system are
///   [Mp    Map] [v̇p]   [Cp]   [τp − Jp^T fe]
///   [Map^T Ma ] [q̈ ] + [Ca] = [T  − Ja^T fe]
/// (for the default partition of a 6-DoF base: v̇p = V̇b, τp = fb, Jp = Jb; notes section 3). Eliminating v̇p:
///   T̂ − J^T fe = M q̈ + C                                               (Eq. 28)
///   M = Ma − Map^T Mp^{-1} Map,  C = Ca − Map^T Mp^{-1} Cp,  T̂ = T − Map^T Mp^{-1} τp
///   JD = Mp^{-1} Map,  J = Ja − Jp JD                                   (Eqs. 38, 41)
///   v̇p = Mp^{-1}(τp − Jp^T fe − Cp) − JD q̈                              (Eq. 26; Eq. 37's printed sign is wrong)
/// fe: the wrenches the frames exert on the environment (or a held object), stacked 6 per frame, each in the
/// coordinates of the Jacobian's ReferenceFrame (Local: the frame's own axes, moment about its origin).
/// C includes gravity (it is nonLinearEffects partitioned).
///
/// This is the recursive fast path. One composite-rigid-body pass in base coordinates (crba.hpp) gives every
/// subtree's composite inertia carried to the base and each DoF's free mode Φ' there; an entry of the block form is
/// then one dot product Φ'_k^T (Icᵢ Φ'_k'), visited only for DoF pairs on one path to the root and put into Mp, Map or
/// Ma by the partition (so passive DoFs anywhere are handled genuinely, and Mp grows beyond the base's 6 × 6 when
/// joint DoFs are passive). For the default partition Mp is the whole tree's composite inertia at the base and each
/// column of Map a subtree's composite inertia at the base times Φᵢ. [Cp; Ca] is one RNEA pass with zero
/// accelerations. Mp is factorised once per configuration, and M is formed by one symmetric rank-np update. The
/// frames' Jacobians come from the same base-coordinate free modes. Every buffer is in ReducedWorkspace; no call
/// allocates on the heap. Cost O(n · depth + np² na + np na² + m na np).
///
///   ReducedWorkspace<double> ws(model, Partition<double>(model));   // once: every buffer
///   reducedOperators(model, data, ws, q, v);                        // Mp, Map, Ma, Cp, Ca, JD, M, C, J at (q, v)
///   reducedForwardDynamics(ws, T, tau_p, fe);                       // ws.qdd_a, ws.vdot_p
///   reducedInverseDynamics(ws, qdd_a, tau_p, fe);                   // ws.tau_a, ws.vdot_p
/// Parts of it, each filling only what it names: disturbanceJacobian (Mp, Map, JD), schurComplement (also Ma, M),
/// generalizedJacobians (Mp, Map, JD and the frames' J).

#include <algorithm>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "unidyn/algorithm/crba.hpp"
#include "unidyn/algorithm/jacobian.hpp"
#include "unidyn/algorithm/rnea.hpp"
#include "unidyn/model/partition.hpp"

namespace unidyn {

/// The factor of a 6-DoF base's Mp, the whole system's rigid inertia at the base origin, through its centre of mass
/// c = h / m: Mp = [1 c̃; 0 1] diag(I_c, m 1) [1 0; c̃^T 1], I_c = I + h̃ h̃ / m (the rotational inertia about c), so
/// Mp^{-1} = G^T G with G = [L_c^{-1}  −L_c^{-1} c̃; 0  m^{-1/2} 1] and L_c L_c^T = I_c. A 3 × 3 factor instead of
/// a 6 × 6 one (detail::freeBaseFactor forms it).
template <typename S>
struct FreeBaseFactor {
  Matrix3<S> Lc_inv = Matrix3<S>::Zero();  // L_c^{-1}, lower
  Vector3<S> c = Vector3<S>::Zero();       // centre of mass, base coordinates
  S inv_m = S(0), inv_sqrt_m = S(0);

  /// y = G [n; f] (a row of Yt: y·y' = [n; f]^T Mp^{-1} [n'; f']) and x = Mp^{-1} [n; f] = G^T y.
  void apply(const Vector3<S>& n, const Vector3<S>& f, Vector3<S>& y1, Vector3<S>& y2, Vector3<S>& x1,
             Vector3<S>& x2) const {
    y1 = Lc_inv * (n - c.cross(f));
    y2 = inv_sqrt_m * f;
    x1 = Lc_inv.transpose() * y1;
    x2 = inv_m * f + c.cross(x1);
  }
  /// Mp^{-1} [n; f] alone.
  void solve(const Vector3<S>& n, const Vector3<S>& f, Vector3<S>& x1, Vector3<S>& x2) const {
    x1 = Lc_inv.transpose() * (Lc_inv * (n - c.cross(f)));
    x2 = inv_m * f + c.cross(x1);
  }
};

/// Every buffer of the reduced operators, for one model, one partition and one list of frames.
template <typename S>
struct ReducedWorkspace {
  /// frames: the frames whose Jacobians are stacked (default: the model's end-effectors, in their order).
  ReducedWorkspace(const Model<S>& model, const Partition<S>& partition_, std::vector<Index> frames_ = {})
      : partition(partition_),
        frames(frames_.empty() ? model.endEffectors() : std::move(frames_)),
        np(partition_.np()),
        na(partition_.na()),
        m(static_cast<Index>(frames.size())),
        Mp(MatrixX<S>::Zero(np, np)),
        Map(MatrixX<S>::Zero(np, na)),
        Ma(MatrixX<S>::Zero(na, na)),
        Cp(VectorX<S>::Zero(np)),
        Ca(VectorX<S>::Zero(na)),
        Lp(MatrixX<S>::Zero(np, np)),
        Linv(MatrixX<S>::Zero(np, np)),
        MapT(MatrixX<S>::Zero(na, np)),
        Yt(MatrixX<S>::Zero(na, np)),
        JDt(MatrixX<S>::Zero(na, np)),
        JD(MatrixX<S>::Zero(np, na)),
        M(MatrixX<S>::Zero(na, na)),
        M_llt(na),
        C(VectorX<S>::Zero(na)),
        J_full(MatrixX<S>::Zero(6 * m, model.nv())),
        Jp(MatrixX<S>::Zero(6 * m, np)),
        Ja(MatrixX<S>::Zero(6 * m, na)),
        J(MatrixX<S>::Zero(6 * m, na)),
        J_frame(Matrix6X<S>::Zero(6, model.nv())),
        tau_a(VectorX<S>::Zero(na)),
        tau_p(VectorX<S>::Zero(np)),
        qdd_a(VectorX<S>::Zero(na)),
        vdot_p(VectorX<S>::Zero(np)),
        v_p(VectorX<S>::Zero(np)),
        V_e(VectorX<S>::Zero(6 * m)),
        rp(VectorX<S>::Zero(np)),
        ra(VectorX<S>::Zero(na)),
        Minv(MatrixX<S>::Zero(na, na)),
        JDMinv(MatrixX<S>::Zero(np, na)),
        Pinv(MatrixX<S>::Zero(np, np)),
        Minv_full(MatrixX<S>::Zero(model.nv(), model.nv())),
        MinvJt(MatrixX<S>::Zero(na, 6 * m)),
        MpinvJpt(MatrixX<S>::Zero(np, 6 * m)),
        H_active(MatrixX<S>::Zero(6 * m, 6 * m)),
        H_passive(MatrixX<S>::Zero(6 * m, 6 * m)),
        H(MatrixX<S>::Zero(6 * m, 6 * m)),
        svd(np, na, Eigen::ComputeFullV),
        N(MatrixX<S>::Zero(na, na)),
        P_null(MatrixX<S>::Zero(na, na)) {
    if (partition.nv() != model.nv())
      throw ModelError("unidyn: reduced workspace: the partition is for nv = " + std::to_string(partition.nv()) +
                       ", the model has nv = " + std::to_string(model.nv()));
    on_path.assign(static_cast<size_t>(na), 0);
    free_base = model.baseDofs() == 6 && model.joint(0).nv == 6 && partition.isBaseOnly(6) &&
                model.joint(0).Phi.template leftCols<6>().isIdentity(S(0));
    for (size_t e = 0; e < frames.size(); ++e)
      if (frames[e] < 0 || frames[e] >= model.frames())
        throw ModelError("unidyn: reduced workspace: frame id " + std::to_string(frames[e]) + " (entry " +
                         std::to_string(e) + ") is out of range [0, " + std::to_string(model.frames()) + ")");
  }

  Partition<S> partition;
  std::vector<Index> frames;
  Index np, na, m;  // passive DoFs, active DoFs, frames
  // The paper's case: a 6-DoF base whose free modes are the unit twists (Φb = 1), the passive set exactly its DoFs.
  // Then Mp = Ic₀ and Map's columns are the joints' F_base columns, with no projection, and fixed-size 6 × 6 steps
  // replace the general ones.
  bool free_base = false;
  std::vector<Index> on_path;  // scratch of the free-base Jacobians: per active DoF, the last frame it moves (+1)

  // the block form (Eq. 28's coefficients)
  MatrixX<S> Mp, Map, Ma;  // np × np, np × na, na × na
  VectorX<S> Cp, Ca;       // np, na
  // the reduction
  MatrixX<S> Lp;                  // Mp = L L^T, L lower (np × np); not formed for free_base, which uses mp_factor
  MatrixX<S> Linv;                // L^{-1}, np × np (lower); likewise
  FreeBaseFactor<S> mp_factor;    // free_base: Mp^{-1} = G^T G through the centre of mass (freeBaseFactor)
  MatrixX<S> MapT, Yt, JDt;       // Map^T, (L^{-1} Map)^T, JD^T: na × np, so the products below run down columns
  MatrixX<S> JD;                  // disturbance Jacobian Mp^{-1} Map, np × na (Eq. 38)
  MatrixX<S> M;                   // Ma − Map^T Mp^{-1} Map, na × na (Eq. 28), both triangles
  Eigen::LLT<MatrixX<S>> M_llt;
  VectorX<S> C;                   // Ca − Map^T Mp^{-1} Cp, na (Eq. 28)
  // Jacobians of the frames (rows 6e..6e+5 for frames[e])
  MatrixX<S> J_full;   // 6m × nv, [Jb Jq]
  MatrixX<S> Jp, Ja;   // its passive and active columns
  MatrixX<S> J;        // generalized Jacobian Ja − Jp JD, 6m × na (Eq. 41)
  Matrix6X<S> J_frame; // scratch for generalizedJacobian
  // results of the solves
  VectorX<S> tau_a, tau_p, qdd_a, vdot_p, v_p, V_e;
  VectorX<S> rp, ra;  // scratch
  // inverse inertia and operational space
  MatrixX<S> Minv;                  // M^{-1}
  MatrixX<S> JDMinv;                // JD M^{-1}, np × na
  MatrixX<S> Pinv;                  // the passive block of the inverse, np × np
  MatrixX<S> Minv_full;             // the whole system's inverse inertia, nv × nv, velocity-index order
  MatrixX<S> MinvJt, MpinvJpt;      // M^{-1} J^T, Mp^{-1} Jp^T
  MatrixX<S> H_active, H_passive, H;  // J M^{-1} J^T, Jp Mp^{-1} Jp^T, their sum (Eq. 48), 6m × 6m
  // reaction null space
  Eigen::JacobiSVD<MatrixX<S>> svd;  // of Map
  MatrixX<S> N;                      // first `nullity` columns: orthonormal basis of {q̇ : Map q̇ = 0}
  MatrixX<S> P_null;                 // N N^T
  Index nullity = 0;
};

namespace detail {
template <typename S>
void checkReducedModel(const Model<S>& model, const ReducedWorkspace<S>& ws) {
  if (ws.partition.nv() != model.nv())
    throw ModelError("unidyn: reduced operators: the workspace is for nv = " + std::to_string(ws.partition.nv()) +
                     ", the model has nv = " + std::to_string(model.nv()));
}
}  // namespace detail

namespace detail {
/// Mp = L L^T and Linv = L^{-1}, by hand: np is small (6 for a free base), where a library factorisation spends
/// more on dispatch than on arithmetic. Returns −1, or the first pivot k that is not positive relative to Mp(k, k)
/// (a passive DoF whose motion the others already produce leaves a pivot at rounding level, not a negative one).
template <int N, typename S, typename MatL>
Index choleskyWithInverseN(const MatrixX<S>& Mp, MatL& L, MatL& Linv, Index np) {
  using std::sqrt;
  const Index n = N > 0 ? N : np;  // N > 0: the bounds are constants and the loops unroll
  L.setZero();
  Linv.setZero();
  // column by column; Linv's diagonal holds 1 / L(j, j) from the start, so no step waits on a division but the pivots
  for (Index j = 0; j < n; ++j) {
    S d = Mp(j, j);
    for (Index k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > S(1e-12) * Mp(j, j))) return j;
    L(j, j) = sqrt(d);
    const S inv = Linv(j, j) = S(1) / L(j, j);
    for (Index i = j + 1; i < n; ++i) {
      S sum = Mp(i, j);
      for (Index k = 0; k < j; ++k) sum -= L(i, k) * L(j, k);
      L(i, j) = sum * inv;
    }
  }
  for (Index c = 0; c < n; ++c)
    for (Index r = c + 1; r < n; ++r) {
      S sum = S(0);
      for (Index k = c; k < r; ++k) sum += L(r, k) * Linv(k, c);
      Linv(r, c) = -sum * Linv(r, r);
    }
  return -1;
}
template <typename S>
Index choleskyWithInverse(const MatrixX<S>& Mp, MatrixX<S>& L, MatrixX<S>& Linv) {
  if (Mp.rows() != 6) return choleskyWithInverseN<0>(Mp, L, Linv, Mp.rows());
  Matrix6<S> L6, Linv6;  // a free base: in registers
  const Index failed = choleskyWithInverseN<6>(Mp, L6, Linv6, 6);
  L = L6;
  Linv = Linv6;
  return failed;
}

/// The FreeBaseFactor of the rigid inertia (I, h, m), angular first. Returns −1, or the first pivot that is not
/// positive (0–2: I_c's, relative to I_c's trace, so that a system with no inertia about some line through its centre
/// of mass, e.g. collinear point masses, is caught whatever its diagonal; 3: the mass).
template <typename S>
Index freeBaseFactor(const Matrix3<S>& I, const Vector3<S>& h, S m, FreeBaseFactor<S>& F) {
  using std::sqrt;
  if (!(m > S(0))) return 3;
  F.inv_m = S(1) / m;
  F.inv_sqrt_m = sqrt(F.inv_m);
  F.c = F.inv_m * h;
  // I_c = I + h̃ h̃ / m, with h̃ h̃ = h h^T − |h|² 1; its Cholesky factor L and L^{-1}, written out
  Matrix3<S> Ic = I + F.inv_m * (h * h.transpose());
  Ic.diagonal().array() -= F.inv_m * h.squaredNorm();
  const S scale = Ic.trace();
  if (!(scale > S(0))) return 0;
  S L[3][3] = {};
  for (int j = 0; j < 3; ++j) {
    S d = Ic(j, j);
    for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
    if (!(d > S(1e-12) * scale)) return j;
    L[j][j] = sqrt(d);
    for (int i = j + 1; i < 3; ++i) {
      S sum = Ic(i, j);
      for (int k = 0; k < j; ++k) sum -= L[i][k] * L[j][k];
      L[i][j] = sum / L[j][j];
    }
  }
  Matrix3<S>& Li = F.Lc_inv;
  Li.setZero();
  for (int j = 0; j < 3; ++j) Li(j, j) = S(1) / L[j][j];
  Li(1, 0) = -L[1][0] * Li(0, 0) * Li(1, 1);
  Li(2, 1) = -L[2][1] * Li(1, 1) * Li(2, 2);
  Li(2, 0) = -(L[2][0] * Li(0, 0) + L[2][1] * Li(1, 0)) * Li(2, 2);
  return -1;
}
/// The same from Mp as a 6 × 6 matrix, angular first ([I h̃; h̃^T m 1], as RigidInertia::toMatrix).
template <typename S, typename Mat>
Index freeBaseFactor(const Eigen::MatrixBase<Mat>& Mp, FreeBaseFactor<S>& F) {
  const Matrix3<S> I = Mp.template topLeftCorner<3, 3>(), H = Mp.template topRightCorner<3, 3>();
  return freeBaseFactor(I, Vector3<S>(H(2, 1), H(0, 2), H(1, 0)), Mp(3, 3), F);
}

/// The Schur-complement kernel, in two parts. schurFactors: from Linv = L^{-1} and Map^T,
///   Yt = Map^T L^{-T} = (L^{-1} Map)^T,  JDt = Yt L^{-1} = (Mp^{-1} Map)^T = JD^T;
/// schurUpdate: M = Ma − Yt Yt^T = Ma − Map^T Mp^{-1} Map (Eq. 28; the lower triangle formed, then mirrored).
/// np is small (6 for a free base) and na up to a few hundred: L is inverted by substitution once, and every
/// product runs as axpys down contiguous columns of length na, which vectorise, instead of through the blocked
/// triangular solves and matrix products, whose packing dominates at these shapes. The benchmark runs the same
/// kernel (or, for a free base, freeBaseFactor) on Pinocchio's CRBA, so that comparison is of the inertia passes.
template <typename S>
void schurFactors(const MatrixX<S>& Linv, const MatrixX<S>& MapT, MatrixX<S>& Yt, MatrixX<S>& JDt) {
  const Index np = Linv.rows();
  for (Index r = 0; r < np; ++r) {  // Yt.col(r) = Σ_{k ≤ r} Linv(r, k) MapT.col(k)
    Yt.col(r) = Linv(r, 0) * MapT.col(0);
    for (Index k = 1; k <= r; ++k) Yt.col(r) += Linv(r, k) * MapT.col(k);
  }
  for (Index c = 0; c < np; ++c) {  // JDt.col(c) = Σ_{k ≥ c} Linv(k, c) Yt.col(k)
    JDt.col(c) = Linv(np - 1, c) * Yt.col(np - 1);
    for (Index k = np - 1; k-- > c;) JDt.col(c) += Linv(k, c) * Yt.col(k);
  }
}
template <typename S>
void schurUpdate(const MatrixX<S>& Yt, const MatrixX<S>& Ma, MatrixX<S>& M) {
  const Index np = Yt.cols(), na = Ma.rows();
  // M is symmetric: the lower triangle column by column (the axpys shorten down the columns), then mirrored
  for (Index c = 0; c < na; ++c) {
    auto Mc = M.col(c).tail(na - c);
    Mc = Ma.col(c).tail(na - c);
    for (Index k = 0; k < np; ++k) Mc -= Yt(c, k) * Yt.col(k).tail(na - c);
  }
  for (Index c = 1; c < na; ++c)
    for (Index r = 0; r < c; ++r) M(r, c) = M(c, r);
}

// The inertia entry of DoFs r and c (velocity indices), put into Mp, Map or Ma by the partition.
template <typename S>
void putInertiaEntry(ReducedWorkspace<S>& ws, Index r, Index c, S value) {
  const Partition<S>& P = ws.partition;
  const bool pr = P.isPassive(r), pc = P.isPassive(c);
  const Index sr = P.slot(r), sc = P.slot(c);
  if (pr && pc) ws.Mp(sr, sc) = ws.Mp(sc, sr) = value;
  else if (pr) ws.Map(sr, sc) = value;
  else if (pc) ws.Map(sc, sr) = value;
  else ws.Ma(sr, sc) = ws.Ma(sc, sr) = value;
}

// The DoFs k' ≥ k that share a path to the root with DoF k are k's joint's and its subtree's, [k, end) in
// depth-first order; the generalized inertia is zero between different branches.
template <typename S>
Index subtreeDofEnd(const Model<S>& model, Index k) {
  const Index end_body = model.subtreeEnd(model.jointOfDof(k));
  return end_body < model.bodies() ? model.vIndex(end_body) : model.nv();
}

// M(k, k') = Φ'_k^T F_k' (crba.hpp, base coordinates), for k' in [k, subtreeDofEnd(k)).
template <typename S>
S inertiaEntry(const Data<S>& data, Index k, Index k2) {
  return data.Phi_base.col(k).dot(data.F_base.col(k2));
}

// Mp's factor L and L^{-1}, or a ModelError naming the passive DoF that adds no inertia of its own.
template <typename S>
void throwMpSingular(const ReducedWorkspace<S>& ws, Index dependent) {
  throw ModelError("unidyn: reduced operators: Mp (" + std::to_string(ws.np) + " × " + std::to_string(ws.np) +
                   ") is not positive definite at this configuration (passive DoF " +
                   std::to_string(ws.partition.passive()[static_cast<size_t>(dependent)]) +
                   " adds no inertia of its own): the passive set cannot be eliminated");
}

template <typename S>
void factorMp(ReducedWorkspace<S>& ws) {
  const Index dependent = choleskyWithInverse(ws.Mp, ws.Lp, ws.Linv);
  if (dependent >= 0) throwMpSingular(ws, dependent);
}

// x ← Mp^{-1} x = L^{-T} L^{-1} x (free_base: G^T G x), in place (x: np rows, any columns)
template <typename S, typename X>
void solveMp(const ReducedWorkspace<S>& ws, X& x) {
  if (ws.free_base) {
    Vector3<S> x1, x2;
    for (Index k = 0; k < x.cols(); ++k) {
      ws.mp_factor.solve(x.col(k).template head<3>(), x.col(k).template tail<3>(), x1, x2);
      x.col(k).template head<3>() = x1;
      x.col(k).template tail<3>() = x2;
    }
    return;
  }
  ws.Lp.template triangularView<Eigen::Lower>().solveInPlace(x);
  ws.Lp.template triangularView<Eigen::Lower>().adjoint().solveInPlace(x);
}

// Mp and Map (every entry with a passive DoF) after compositeInertiasInBase, and Mp's factor. A passive DoF's
// entries with its ancestors are the ancestors' row blocks.
template <typename S>
void passiveBlocks(const Model<S>& model, const Data<S>& data, ReducedWorkspace<S>& ws) {
  const Partition<S>& P = ws.partition;
  ws.Mp.setZero();
  ws.Map.setZero();
  const std::vector<Index>& passive = P.passive();
  for (Index k = 0; k < model.nv(); ++k) {
    const Index end = subtreeDofEnd(model, k);
    if (P.isPassive(k)) {
      for (Index c = k; c < end; ++c) putInertiaEntry(ws, k, c, inertiaEntry(data, k, c));
    } else {  // an active DoF's entries with the passive DoFs below it (passive joints in the arms)
      for (auto it = std::lower_bound(passive.begin(), passive.end(), k); it != passive.end() && *it < end; ++it)
        putInertiaEntry(ws, k, *it, inertiaEntry(data, k, *it));
    }
  }
  if (ws.np == 0) return;
  factorMp(ws);
  ws.MapT = ws.Map.transpose();
}

// passiveBlocks, then the factors, for ws.free_base: Mp = Ic₀ (the whole tree at the base), Map = the joints'
// columns of F_base, its factor through the centre of mass (FreeBaseFactor), and, column by column in fixed size,
// Yt's row G Map_c and JD_c = G^T G Map_c = Mp^{-1} Map_c (Eq. 38).
template <typename S>
void freeBaseBlocks(const Data<S>& data, ReducedWorkspace<S>& ws) {
  const RigidInertia<S>& I0 = data.Ic_base[0];
  ws.Mp = I0.toMatrix();
  const Index dependent = freeBaseFactor(I0.I, I0.h, I0.mass, ws.mp_factor);
  if (dependent >= 0) throwMpSingular(ws, dependent);
  Vector3<S> y1, y2, x1, x2;
  for (Index c = 0; c < ws.na; ++c) {
    const Vector3<S> n = data.F_base.col(6 + c).template head<3>(), f = data.F_base.col(6 + c).template tail<3>();
    ws.Map.col(c).template head<3>() = n;
    ws.Map.col(c).template tail<3>() = f;
    ws.mp_factor.apply(n, f, y1, y2, x1, x2);
    ws.Yt.row(c).template head<3>() = y1.transpose();
    ws.Yt.row(c).template tail<3>() = y2.transpose();
    ws.JD.col(c).template head<3>() = x1;
    ws.JD.col(c).template tail<3>() = x2;
  }
}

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
    const Index stamp = e + 1;
    for (Index j = fr.body; j > 0; j = model.parent(j))
      for (int k = 0; k < model.joint(j).nv; ++k) {
        const Index dof = model.vIndex(j) + k, c = dof - 6;
        put(Vector3<S>(data.Phi_base.col(dof).template head<3>() - ws.JD.col(c).template head<3>()),
            Vector3<S>(data.Phi_base.col(dof).template tail<3>() - ws.JD.col(c).template tail<3>()), c);
        ws.on_path[static_cast<size_t>(c)] = stamp;
      }
    for (Index c = 0; c < ws.na; ++c)
      if (ws.on_path[static_cast<size_t>(c)] != stamp)
        put(Vector3<S>(-ws.JD.col(c).template head<3>()), Vector3<S>(-ws.JD.col(c).template tail<3>()), c);
  }
}

// The frames' Jacobians (J_full, Jp, Ja) and the generalized Jacobian J = Ja − Jp JD (Eq. 41), after
// passiveBlocks.
template <typename S>
void frameJacobians(const Model<S>& model, const Data<S>& data, ReducedWorkspace<S>& ws, ReferenceFrame rf) {
  const Partition<S>& P = ws.partition;
  for (Index e = 0; e < ws.m; ++e) frameJacobianInBase(model, data, ws.frames[e], rf, ws.J_full.middleRows(6 * e, 6));
  for (Index k = 0; k < ws.np; ++k) ws.Jp.col(k) = ws.J_full.col(P.passive()[k]);
  for (Index k = 0; k < ws.na; ++k) ws.Ja.col(k) = ws.J_full.col(P.active()[k]);
  // J = Ja − Jp JD (J = Jq − Jb JD, Eq. 41), as axpys down the 6m-long columns
  for (Index c = 0; c < ws.na; ++c) {
    auto Jc = ws.J.col(c);
    Jc = ws.Ja.col(c);
    for (Index k = 0; k < ws.np; ++k) Jc -= ws.JD(k, c) * ws.Jp.col(k);
  }
}
}  // namespace detail

/// The disturbance Jacobian at q: Mp, Map (the passive rows of the block form), Mp's factor and JD = Mp^{-1} Map
/// (Eq. 38). Also fills what compositeInertiasInBase fills (crba.hpp). Throws ModelError if Mp is not positive
/// definite at q (the passive set moves no inertia along some direction).
template <typename S, typename Q>
void disturbanceJacobian(const Model<S>& model, Data<S>& data, ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q) {
  detail::checkReducedModel(model, ws);
  compositeInertiasInBase(model, data, q, ws.free_base ? 6 : 0);
  if (ws.free_base) {
    detail::freeBaseBlocks(data, ws);
    return;
  }
  detail::passiveBlocks(model, data, ws);
  if (ws.np == 0) return;
  detail::schurFactors(ws.Linv, ws.MapT, ws.Yt, ws.JDt);
  ws.JD = ws.JDt.transpose();  // JD = Mp^{-1} Map, Eq. 38
}

/// The Schur complement onto the active DoFs at q, M = Ma − Map^T Mp^{-1} Map (Eq. 28, both triangles), with
/// everything disturbanceJacobian fills and Ma. Not factorised (reducedInertia does that).
template <typename S, typename Q>
void schurComplement(const Model<S>& model, Data<S>& data, ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q) {
  disturbanceJacobian(model, data, ws, q);
  const Partition<S>& P = ws.partition;
  // Ma: each active DoF's entries with the active DoFs of its joint and subtree, mirrored
  ws.Ma.setZero();
  for (Index k = 0; k < model.nv(); ++k) {
    if (P.isPassive(k)) continue;
    const Index sk = P.slot(k), end = detail::subtreeDofEnd(model, k);
    for (Index c = k; c < end; ++c)
      if (!P.isPassive(c)) ws.Ma(P.slot(c), sk) = ws.Ma(sk, P.slot(c)) = detail::inertiaEntry(data, k, c);
  }
  if (ws.np == 0) ws.M = ws.Ma;  // nothing passive (fixed base, all joints active): M = Ma
  else detail::schurUpdate(ws.Yt, ws.Ma, ws.M);  // M = Ma − Map^T Mp^{-1} Map, Eq. 28
}

/// M's Cholesky factor (after schurComplement): what the reduced forward dynamics and M^{-1} solve with. Throws
/// ModelError if M is not positive definite.
template <typename S>
void factorReducedInertia(ReducedWorkspace<S>& ws) {
  ws.M_llt.compute(ws.M);
  if (ws.M_llt.info() != Eigen::Success)
    throw ModelError("unidyn: reduced operators: the reduced inertia M (" + std::to_string(ws.na) + " × " +
                     std::to_string(ws.na) + ") is not positive definite at this configuration");
}

/// The generalized Jacobians of the workspace's frames at q (ws.J, 6m × na, in `rf` coordinates; Eq. 41) with
/// everything disturbanceJacobian fills. Only J: the frames' full Jacobians J_full, Jp, Ja (which the solves with
/// frame wrenches and the operational-space inertia read) are reducedInertia's; Ma and M are not formed either.
template <typename S, typename Q>
void generalizedJacobians(const Model<S>& model, Data<S>& data, ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q,
                          ReferenceFrame rf = ReferenceFrame::Local) {
  disturbanceJacobian(model, data, ws, q);
  if (ws.free_base) detail::freeBaseGeneralizedJacobians(model, data, ws, rf);
  else detail::frameJacobians(model, data, ws, rf);
}

/// The configuration-dependent operators at q: Mp, Map, Ma, JD, M (and its factor), the frames' J_full, Jp, Ja and
/// generalized Jacobian J (in `rf` coordinates). Also fills what compositeInertiasInBase fills (not data.X_world).
/// Throws ModelError if Mp or M is not positive definite at q.
template <typename S, typename Q>
void reducedInertia(const Model<S>& model, Data<S>& data, ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q,
                    ReferenceFrame rf = ReferenceFrame::Local) {
  schurComplement(model, data, ws, q);
  factorReducedInertia(ws);
  detail::frameJacobians(model, data, ws, rf);
}

/// The velocity-dependent operators at (q, v): Cp, Ca and C = Ca − Map^T Mp^{-1} Cp (Eq. 28). Call reducedInertia at
/// the same q first (C uses JD). Overwrites data.tau (nonLinearEffects).
template <typename S, typename Q, typename V>
void reducedBias(const Model<S>& model, Data<S>& data, ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q,
                 const Eigen::MatrixBase<V>& v) {
  detail::checkReducedModel(model, ws);
  nonLinearEffects(model, data, q, v);  // [Cp; Ca]: one RNEA pass with zero accelerations
  ws.partition.split(data.tau, ws.Cp, ws.Ca);
  ws.C = ws.Ca;
  if (ws.np > 0) ws.C.noalias() -= ws.JD.transpose() * ws.Cp;  // C = Ca − Map^T Mp^{-1} Cp = Ca − JD^T Cp, Eq. 28
}

/// Both: every operator of Eq. 28 at (q, v).
template <typename S, typename Q, typename V>
void reducedOperators(const Model<S>& model, Data<S>& data, ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q,
                      const Eigen::MatrixBase<V>& v, ReferenceFrame rf = ReferenceFrame::Local) {
  reducedInertia(model, data, ws, q, rf);
  reducedBias(model, data, ws, q, v);
}

namespace detail {
template <typename S, typename Fe>
void checkFrameWrenches(const ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Fe>& fe) {
  if (fe.size() != 6 * ws.m)
    throw ModelError("unidyn: reduced operators: fe has " + std::to_string(fe.size()) + " entries, expected 6 × " +
                     std::to_string(ws.m) + " frames = " + std::to_string(6 * ws.m));
}
}  // namespace detail

namespace detail {
// The reduced solves with frame wrenches fe, or without (fe == nullptr: no Jacobian products at all).
template <typename S, typename A, typename Tp, typename Fe>
void reducedInverse(ReducedWorkspace<S>& ws, const A& qdd_a, const Tp& tau_p, const Fe* fe) {
  ws.tau_a.noalias() = ws.M * qdd_a;
  ws.tau_a += ws.C;                                   // T̂ − J^T fe = M q̈ + C
  if (fe && ws.m > 0) ws.tau_a.noalias() += ws.J.transpose() * *fe;
  if (ws.np == 0) return;
  ws.tau_a.noalias() += ws.JD.transpose() * tau_p;    // T = T̂ + Map^T Mp^{-1} τp
  ws.vdot_p = tau_p - ws.Cp;
  if (fe && ws.m > 0) ws.vdot_p.noalias() -= ws.Jp.transpose() * *fe;
  detail::solveMp(ws, ws.vdot_p);
  ws.vdot_p.noalias() -= ws.JD * qdd_a;               // V̇b = Mp^{-1}(fb − Jb^T fe − Cp) − JD q̈, Eq. 26
}
template <typename S, typename Ta, typename Tp, typename Fe>
void reducedForward(ReducedWorkspace<S>& ws, const Ta& tau_a, const Tp& tau_p, const Fe* fe) {
  ws.qdd_a = tau_a - ws.C;
  if (ws.np > 0) ws.qdd_a.noalias() -= ws.JD.transpose() * tau_p;  // T̂ = T − Map^T Mp^{-1} τp
  if (fe && ws.m > 0) ws.qdd_a.noalias() -= ws.J.transpose() * *fe;
  ws.M_llt.solveInPlace(ws.qdd_a);
  if (ws.np == 0) return;
  ws.vdot_p = tau_p - ws.Cp;
  if (fe && ws.m > 0) ws.vdot_p.noalias() -= ws.Jp.transpose() * *fe;
  detail::solveMp(ws, ws.vdot_p);
  ws.vdot_p.noalias() -= ws.JD * ws.qdd_a;  // the minus sign on JD q̈: Eq. 26 and B15, not Eq. 37 as printed
}
}  // namespace detail

/// Inverse dynamics in the reduced form (Eq. 28): the active forces T = M q̈ + C + J^T fe + Map^T Mp^{-1} τp into
/// ws.tau_a, and the passive accelerations that go with them, v̇p = Mp^{-1}(τp − Jp^T fe − Cp) − JD q̈ (Eq. 26), into
/// ws.vdot_p. qdd_a: na; tau_p: np (the base wrench fb and the passive joints' forces); fe: 6m.
template <typename S, typename A, typename Tp, typename Fe>
void reducedInverseDynamics(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<A>& qdd_a, const Eigen::MatrixBase<Tp>& tau_p,
                            const Eigen::MatrixBase<Fe>& fe) {
  detail::checkFrameWrenches(ws, fe);
  detail::reducedInverse(ws, qdd_a.derived(), tau_p.derived(), &fe.derived());
}
/// Without frame wrenches (fe = 0; the frames' Jacobians are not used).
template <typename S, typename A, typename Tp>
void reducedInverseDynamics(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<A>& qdd_a, const Eigen::MatrixBase<Tp>& tau_p) {
  detail::reducedInverse(ws, qdd_a.derived(), tau_p.derived(), static_cast<const VectorX<S>*>(nullptr));
}

/// Forward dynamics in the reduced form: q̈ = M^{-1}(T̂ − J^T fe − C) into ws.qdd_a (Eq. 28), then
/// v̇p = Mp^{-1}(τp − Jp^T fe − Cp) − JD q̈ into ws.vdot_p (Eq. 26). tau_a: na; tau_p: np; fe: 6m. Needs M's factor
/// (reducedInertia, or schurComplement and factorReducedInertia) and C (reducedBias).
template <typename S, typename Ta, typename Tp, typename Fe>
void reducedForwardDynamics(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Ta>& tau_a, const Eigen::MatrixBase<Tp>& tau_p,
                            const Eigen::MatrixBase<Fe>& fe) {
  detail::checkFrameWrenches(ws, fe);
  detail::reducedForward(ws, tau_a.derived(), tau_p.derived(), &fe.derived());
}
/// Without frame wrenches (fe = 0; the frames' Jacobians are not used).
template <typename S, typename Ta, typename Tp>
void reducedForwardDynamics(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Ta>& tau_a, const Eigen::MatrixBase<Tp>& tau_p) {
  detail::reducedForward(ws, tau_a.derived(), tau_p.derived(), static_cast<const VectorX<S>*>(nullptr));
}

/// The passive forces (base wrench fb for the default partition) that produce the passive accelerations vdot_p
/// together with q̈: τp = Mp v̇p + Map q̈ + Cp + Jp^T fe (the passive rows of the block form), into ws.tau_p.
template <typename S, typename P, typename A, typename Fe>
void reducedPassiveForces(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<P>& vdot_p, const Eigen::MatrixBase<A>& qdd_a,
                          const Eigen::MatrixBase<Fe>& fe) {
  detail::checkFrameWrenches(ws, fe);
  if (ws.np == 0) return;
  ws.tau_p.noalias() = ws.Mp * vdot_p;
  ws.tau_p.noalias() += ws.Map * qdd_a;
  ws.tau_p += ws.Cp;
  if (ws.m > 0) ws.tau_p.noalias() += ws.Jp.transpose() * fe;
}

/// Free-floating velocity kinematics: the passive velocities that a momentum h = Mp v_p + Map q̇ implies,
/// v_p = Mp^{-1}(h − Map q̇), into ws.v_p. For the default partition of a 6-DoF base h is the system's spatial
/// momentum about the base in base coordinates (momentumAboutBase), v_p the base twist Vb.
template <typename S, typename Qd, typename H>
void passiveVelocityFromMomentum(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Qd>& qd_a, const Eigen::MatrixBase<H>& h) {
  if (ws.np == 0) return;
  ws.v_p = h;
  ws.v_p.noalias() -= ws.Map * qd_a;
  detail::solveMp(ws, ws.v_p);  // Vb = Mp^{-1}(h − Map q̇)
}

/// The frames' twists Ve = J q̇ + Jp Mp^{-1} h under momentum h, into ws.V_e (Ve = J q̇ for h = 0).
template <typename S, typename Qd, typename H>
void frameTwistsFromMomentum(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Qd>& qd_a, const Eigen::MatrixBase<H>& h) {
  ws.V_e.noalias() = ws.J * qd_a;
  if (ws.np == 0) return;
  ws.rp = h;
  detail::solveMp(ws, ws.rp);
  ws.V_e.noalias() += ws.Jp * ws.rp;  // Ve = Jb Vb + Jq q̇ with Vb = Mp^{-1}(h − Map q̇)
}

/// The generalized Jacobian Ja − Jp JD (6 × na) of any frame f, in `rf` coordinates, into out (after reducedInertia,
/// disturbanceJacobian or any of the others at the same q).
template <typename S, typename Out>
void generalizedJacobian(const Model<S>& model, const Data<S>& data, ReducedWorkspace<S>& ws, Index f, ReferenceFrame rf,
                         const Eigen::MatrixBase<Out>& out_) {
  auto& out = const_cast<Eigen::MatrixBase<Out>&>(out_);
  frameJacobianInBase(model, data, f, rf, ws.J_frame);
  const Partition<S>& P = ws.partition;
  for (Index c = 0; c < ws.na; ++c) out.col(c) = ws.J_frame.col(P.active()[c]);
  for (Index s = 0; s < ws.np; ++s) out.noalias() -= ws.J_frame.col(P.passive()[s]) * ws.JD.row(s);  // J = Jq − Jb JD
}

/// The reaction null space: an orthonormal basis (the first ws.nullity columns of ws.N) of the active motions that
/// leave the passive coordinates undisturbed, Map q̇ = 0 (so Vb stays zero under zero momentum), and the projector
/// ws.P_null = N N^T onto it. Singular values of Map below tol · (largest) count as zero. Returns the nullity.
template <typename S>
Index reactionNullSpace(ReducedWorkspace<S>& ws, S tol = S(1e-10)) {
  if (ws.np == 0) {
    ws.N.setIdentity();
    ws.P_null.setIdentity();
    return ws.nullity = ws.na;
  }
  ws.svd.compute(ws.Map, Eigen::ComputeFullV);
  const auto& sv = ws.svd.singularValues();
  Index rank = 0;
  for (Index k = 0; k < sv.size(); ++k)
    if (sv[k] > tol * sv[0]) ++rank;
  ws.nullity = ws.na - rank;
  ws.N.leftCols(ws.nullity) = ws.svd.matrixV().rightCols(ws.nullity);
  ws.N.rightCols(ws.na - ws.nullity).setZero();
  ws.P_null.noalias() = ws.N.leftCols(ws.nullity) * ws.N.leftCols(ws.nullity).transpose();
  return ws.nullity;
}

/// The inverse of the reduced (generalized) inertia, M^{-1}, into ws.Minv (exactly symmetric).
template <typename S>
const MatrixX<S>& inverseReducedInertia(ReducedWorkspace<S>& ws) {
  ws.Minv.setIdentity();
  ws.M_llt.solveInPlace(ws.Minv);
  for (Index c = 1; c < ws.na; ++c)  // exactly symmetric: the solve's two triangles differ by rounding
    for (Index r = 0; r < c; ++r) ws.Minv(r, c) = ws.Minv(c, r);
  return ws.Minv;
}

/// The whole system's inverse generalized inertia from the reduction, without factorising the nv × nv matrix:
///   [Mp Map; Map^T Ma]^{-1} = [Mp^{-1} + JD M^{-1} JD^T,  −JD M^{-1};  −M^{-1} JD^T,  M^{-1}]
/// scattered back to velocity-index order, into ws.Minv_full (also fills ws.Minv).
template <typename S>
const MatrixX<S>& inverseGeneralizedInertia(ReducedWorkspace<S>& ws) {
  inverseReducedInertia(ws);
  const Partition<S>& P = ws.partition;
  const auto& p = P.passive();
  const auto& a = P.active();
  for (Index c = 0; c < ws.na; ++c)
    for (Index r = 0; r < ws.na; ++r) ws.Minv_full(a[r], a[c]) = ws.Minv(r, c);
  if (ws.np == 0) return ws.Minv_full;
  ws.JDMinv.noalias() = ws.JD * ws.Minv;
  for (Index c = 0; c < ws.na; ++c)
    for (Index r = 0; r < ws.np; ++r) ws.Minv_full(p[r], a[c]) = ws.Minv_full(a[c], p[r]) = -ws.JDMinv(r, c);
  ws.Pinv.setIdentity();
  detail::solveMp(ws, ws.Pinv);
  ws.Pinv.noalias() += ws.JDMinv * ws.JD.transpose();  // Mp^{-1} + JD M^{-1} JD^T: symmetric, one triangle read
  for (Index c = 0; c < ws.np; ++c)
    for (Index r = 0; r <= c; ++r) ws.Minv_full(p[r], p[c]) = ws.Minv_full(p[c], p[r]) = ws.Pinv(r, c);
  return ws.Minv_full;
}

/// The frames' inverse operational-space inertia split as in Eq. 48: ws.H_active = J M^{-1} J^T, ws.H_passive =
/// Jp Mp^{-1} Jp^T (Jb Mp^{-1} Jb^T: the base term of Eq. 48, by the matrix inversion lemma; notes erratum 4) and
/// ws.H = their sum, which is the whole system's J_full Mfull^{-1} J_full^T. Returns ws.H.
template <typename S>
const MatrixX<S>& operationalSpaceInverseInertia(ReducedWorkspace<S>& ws) {
  if (ws.m == 0) return ws.H;
  ws.MinvJt = ws.J.transpose();
  ws.M_llt.solveInPlace(ws.MinvJt);
  ws.H_active.noalias() = ws.J * ws.MinvJt;  // J M^{-1} J^T
  ws.H = ws.H_active;
  if (ws.np > 0) {
    ws.MpinvJpt = ws.Jp.transpose();
    detail::solveMp(ws, ws.MpinvJpt);
    ws.H_passive.noalias() = ws.Jp * ws.MpinvJpt;  // Jb Mp^{-1} Jb^T
    ws.H += ws.H_passive;                           // H = J M^{-1} J^T + Jb Mp^{-1} Jb^T, Eq. 48
  } else {
    ws.H_passive.setZero();
  }
  return ws.H;
}

}  // namespace unidyn
