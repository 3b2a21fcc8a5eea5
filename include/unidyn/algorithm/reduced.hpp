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
/// This is the recursive fast path: one composite-rigid-body pass scatters each inertia entry into Mp, Map or Ma
/// by the partition (so passive DoFs anywhere are handled genuinely, and Mp grows beyond the base's 6 × 6 when
/// joint DoFs are passive); for the default partition Mp is the whole tree's composite inertia at the base and
/// each column of Map a subtree's composite inertia carried to the base times Φᵢ. [Cp; Ca] is one RNEA pass with
/// zero accelerations. Mp is factorised once per configuration. Every buffer is in ReducedWorkspace; no call
/// allocates on the heap. Cost O(n · depth + np² na + np na² + m na np).
///
///   ReducedWorkspace<double> ws(model, Partition<double>(model));   // once: every buffer
///   reducedOperators(model, data, ws, q, v);                        // Mp, Map, Ma, Cp, Ca, JD, M, C, J at (q, v)
///   reducedForwardDynamics(ws, T, tau_p, fe);                       // ws.qdd_a, ws.vdot_p
///   reducedInverseDynamics(ws, qdd_a, tau_p, fe);                   // ws.tau_a, ws.vdot_p

#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "unidyn/algorithm/jacobian.hpp"
#include "unidyn/algorithm/rnea.hpp"
#include "unidyn/model/partition.hpp"

namespace unidyn {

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
        Ic(model.bodies()),
        Mp(MatrixX<S>::Zero(np, np)),
        Map(MatrixX<S>::Zero(np, na)),
        Ma(MatrixX<S>::Zero(na, na)),
        Cp(VectorX<S>::Zero(np)),
        Ca(VectorX<S>::Zero(na)),
        Mp_llt(np),
        Y(MatrixX<S>::Zero(np, na)),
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
        fe_zero(VectorX<S>::Zero(6 * m)),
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
    for (size_t e = 0; e < frames.size(); ++e)
      if (frames[e] < 0 || frames[e] >= model.frames())
        throw ModelError("unidyn: reduced workspace: frame id " + std::to_string(frames[e]) + " (entry " +
                         std::to_string(e) + ") is out of range [0, " + std::to_string(model.frames()) + ")");
  }

  Partition<S> partition;
  std::vector<Index> frames;
  Index np, na, m;  // passive DoFs, active DoFs, frames

  std::vector<RigidInertia<S>> Ic;  // composite inertias of the subtrees
  // the block form (Eq. 28's coefficients)
  MatrixX<S> Mp, Map, Ma;  // np × np, np × na, na × na
  VectorX<S> Cp, Ca;       // np, na
  // the reduction
  Eigen::LLT<MatrixX<S>> Mp_llt;  // Mp = L L^T
  MatrixX<S> Y;                   // L^{-1} Map, np × na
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
  VectorX<S> fe_zero;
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

/// The configuration-dependent operators at q: Mp, Map, Ma, JD, M (and its factor), the frames' J_full, Jp, Ja and
/// generalized Jacobian J (in `rf` coordinates). Also fills data.X_up and data.X_world (forwardKinematics(q)).
/// Throws ModelError if Mp is not positive definite at q (the passive set moves no inertia along some direction).
template <typename S, typename Q>
void reducedInertia(const Model<S>& model, Data<S>& data, ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q,
                    ReferenceFrame rf = ReferenceFrame::Local) {
  detail::checkReducedModel(model, ws);
  const Partition<S>& P = ws.partition;
  forwardKinematics(model, data, q);
  for (Index i = 0; i < model.bodies(); ++i) ws.Ic[i] = model.inertia(i);
  // Icλ += X^T Icᵢ X: Ic[0] is the whole system seen at the base (Mp = Φb^T Ic₀ Φb for the default partition)
  for (Index i = model.bodies(); i-- > 1;) ws.Ic[model.parent(i)] += ws.Ic[i].transformedBack(data.X_up[i]);

  // Pairs of DoFs on different branches are never visited: their entries are zero.
  ws.Mp.setZero();
  ws.Map.setZero();
  ws.Ma.setZero();
  const auto put = [&](Index r, Index c, S value) {  // the inertia entry of DoFs r, c (velocity indices)
    const bool pr = P.isPassive(r), pc = P.isPassive(c);
    const Index sr = P.slot(r), sc = P.slot(c);
    if (pr && pc) ws.Mp(sr, sc) = ws.Mp(sc, sr) = value;
    else if (pr) ws.Map(sr, sc) = value;
    else if (pc) ws.Map(sc, sr) = value;
    else ws.Ma(sr, sc) = ws.Ma(sc, sr) = value;
  };
  Vector6<S> proj;
  Matrix6<S> F;  // Icᵢ Φᵢ carried towards the base, first dᵢ columns
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& ji = model.joint(i);
    const int di = ji.nv;
    if (di == 0) continue;
    const Index vi = model.vIndex(i);
    for (int k = 0; k < di; ++k) F.col(k) = (ws.Ic[i] * jointMotion(ji, Vector6<S>::Unit(k))).data;
    for (int k = 0; k < di; ++k) {
      jointProject(ji, Vector6<S>(F.col(k)), proj.head(di));
      for (int r = 0; r <= k; ++r) put(vi + r, vi + k, proj[r]);
    }
    // a column of Map (or of the passive-joint rows of Mp) is this subtree's inertia, carried to the ancestor, times Φ
    for (Index j = i; model.parent(j) >= 0;) {
      for (int k = 0; k < di; ++k) F.col(k) = data.X_up[j].applyTranspose(Force<S>(Vector6<S>(F.col(k)))).data;
      j = model.parent(j);
      const Joint<S>& jj = model.joint(j);
      const int dj = jj.nv;
      if (dj == 0) continue;
      const Index vj = model.vIndex(j);
      for (int k = 0; k < di; ++k) {
        jointProject(jj, Vector6<S>(F.col(k)), proj.head(dj));
        for (int r = 0; r < dj; ++r) put(vj + r, vi + k, proj[r]);
      }
    }
  }

  if (ws.np > 0) {
    ws.Mp_llt.compute(ws.Mp);  // Mp factorised once (6 × 6 for a free base, smaller for a partial one)
    // A passive DoF whose motion the other passive DoFs already produce leaves a pivot at rounding level (relative to
    // its own diagonal entry) rather than a negative one, so LLT alone does not see it.
    Index dependent = -1;
    if (ws.Mp_llt.info() == Eigen::Success) {
      const MatrixX<S>& L = ws.Mp_llt.matrixLLT();
      for (Index k = 0; k < ws.np && dependent < 0; ++k)
        if (!(L(k, k) * L(k, k) > S(1e-12) * ws.Mp(k, k))) dependent = k;
    } else {
      dependent = 0;
    }
    if (dependent >= 0)
      throw ModelError("unidyn: reduced operators: Mp (" + std::to_string(ws.np) + " × " + std::to_string(ws.np) +
                       ") is not positive definite at this configuration (passive DoF " +
                       std::to_string(P.passive()[static_cast<size_t>(dependent)]) +
                       " adds no inertia of its own): the passive set cannot be eliminated");
    ws.Y = ws.Map;
    ws.Mp_llt.matrixL().solveInPlace(ws.Y);   // Y = L^{-1} Map
    ws.JD = ws.Y;
    ws.Mp_llt.matrixU().solveInPlace(ws.JD);  // JD = L^{-T} Y = Mp^{-1} Map, Eq. 38
    ws.M = ws.Ma;
    // M = Ma − Map^T Mp^{-1} Map = Ma − Y^T Y, Eq. 28: a symmetric rank-np update, one triangle
    ws.M.template selfadjointView<Eigen::Lower>().rankUpdate(ws.Y.transpose(), S(-1));
    for (Index c = 1; c < ws.na; ++c)
      for (Index r = 0; r < c; ++r) ws.M(r, c) = ws.M(c, r);
  } else {
    ws.M = ws.Ma;  // nothing passive (fixed base, all joints active): M = Ma
  }
  ws.M_llt.compute(ws.M);
  if (ws.M_llt.info() != Eigen::Success)
    throw ModelError("unidyn: reduced operators: the reduced inertia M (" + std::to_string(ws.na) + " × " +
                     std::to_string(ws.na) + ") is not positive definite at this configuration");

  for (Index e = 0; e < ws.m; ++e) frameJacobian(model, data, ws.frames[e], rf, ws.J_full.middleRows(6 * e, 6));
  for (Index k = 0; k < ws.np; ++k) ws.Jp.col(k) = ws.J_full.col(P.passive()[k]);
  for (Index k = 0; k < ws.na; ++k) ws.Ja.col(k) = ws.J_full.col(P.active()[k]);
  ws.J = ws.Ja;
  if (ws.np > 0 && ws.m > 0) ws.J.noalias() -= ws.Jp * ws.JD;  // J = Ja − Jp JD (J = Jq − Jb JD, Eq. 41)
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

/// Inverse dynamics in the reduced form (Eq. 28): the active forces T = M q̈ + C + J^T fe + Map^T Mp^{-1} τp into
/// ws.tau_a, and the passive accelerations that go with them, v̇p = Mp^{-1}(τp − Jp^T fe − Cp) − JD q̈ (Eq. 26), into
/// ws.vdot_p. qdd_a: na; tau_p: np (the base wrench fb and the passive joints' forces); fe: 6m.
template <typename S, typename A, typename Tp, typename Fe>
void reducedInverseDynamics(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<A>& qdd_a, const Eigen::MatrixBase<Tp>& tau_p,
                            const Eigen::MatrixBase<Fe>& fe) {
  detail::checkFrameWrenches(ws, fe);
  ws.tau_a.noalias() = ws.M * qdd_a;
  ws.tau_a += ws.C;                                   // T̂ − J^T fe = M q̈ + C
  if (ws.m > 0) ws.tau_a.noalias() += ws.J.transpose() * fe;
  if (ws.np == 0) return;
  ws.tau_a.noalias() += ws.JD.transpose() * tau_p;    // T = T̂ + Map^T Mp^{-1} τp
  ws.vdot_p = tau_p - ws.Cp;
  if (ws.m > 0) ws.vdot_p.noalias() -= ws.Jp.transpose() * fe;
  ws.Mp_llt.solveInPlace(ws.vdot_p);
  ws.vdot_p.noalias() -= ws.JD * qdd_a;               // V̇b = Mp^{-1}(fb − Jb^T fe − Cp) − JD q̈, Eq. 26
}
template <typename S, typename A, typename Tp>
void reducedInverseDynamics(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<A>& qdd_a, const Eigen::MatrixBase<Tp>& tau_p) {
  reducedInverseDynamics(ws, qdd_a, tau_p, ws.fe_zero);
}

/// Forward dynamics in the reduced form: q̈ = M^{-1}(T̂ − J^T fe − C) into ws.qdd_a (Eq. 28), then
/// v̇p = Mp^{-1}(τp − Jp^T fe − Cp) − JD q̈ into ws.vdot_p (Eq. 26). tau_a: na; tau_p: np; fe: 6m.
template <typename S, typename Ta, typename Tp, typename Fe>
void reducedForwardDynamics(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Ta>& tau_a, const Eigen::MatrixBase<Tp>& tau_p,
                            const Eigen::MatrixBase<Fe>& fe) {
  detail::checkFrameWrenches(ws, fe);
  ws.qdd_a = tau_a - ws.C;
  if (ws.np > 0) ws.qdd_a.noalias() -= ws.JD.transpose() * tau_p;  // T̂ = T − Map^T Mp^{-1} τp
  if (ws.m > 0) ws.qdd_a.noalias() -= ws.J.transpose() * fe;
  ws.M_llt.solveInPlace(ws.qdd_a);
  if (ws.np == 0) return;
  ws.vdot_p = tau_p - ws.Cp;
  if (ws.m > 0) ws.vdot_p.noalias() -= ws.Jp.transpose() * fe;
  ws.Mp_llt.solveInPlace(ws.vdot_p);
  ws.vdot_p.noalias() -= ws.JD * ws.qdd_a;  // the minus sign on JD q̈: Eq. 26 and B15, not Eq. 37 as printed
}
template <typename S, typename Ta, typename Tp>
void reducedForwardDynamics(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Ta>& tau_a, const Eigen::MatrixBase<Tp>& tau_p) {
  reducedForwardDynamics(ws, tau_a, tau_p, ws.fe_zero);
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
  ws.Mp_llt.solveInPlace(ws.v_p);  // Vb = Mp^{-1}(h − Map q̇)
}

/// The frames' twists Ve = J q̇ + Jp Mp^{-1} h under momentum h, into ws.V_e (Ve = J q̇ for h = 0).
template <typename S, typename Qd, typename H>
void frameTwistsFromMomentum(ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Qd>& qd_a, const Eigen::MatrixBase<H>& h) {
  ws.V_e.noalias() = ws.J * qd_a;
  if (ws.np == 0) return;
  ws.rp = h;
  ws.Mp_llt.solveInPlace(ws.rp);
  ws.V_e.noalias() += ws.Jp * ws.rp;  // Ve = Jb Vb + Jq q̇ with Vb = Mp^{-1}(h − Map q̇)
}

/// The generalized Jacobian Ja − Jp JD (6 × na) of any frame f, in `rf` coordinates, into out (after reducedInertia).
template <typename S, typename Out>
void generalizedJacobian(const Model<S>& model, const Data<S>& data, ReducedWorkspace<S>& ws, Index f, ReferenceFrame rf,
                         const Eigen::MatrixBase<Out>& out_) {
  auto& out = const_cast<Eigen::MatrixBase<Out>&>(out_);
  frameJacobian(model, data, f, rf, ws.J_frame);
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
  ws.Mp_llt.solveInPlace(ws.Pinv);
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
    ws.Mp_llt.solveInPlace(ws.MpinvJpt);
    ws.H_passive.noalias() = ws.Jp * ws.MpinvJpt;  // Jb Mp^{-1} Jb^T
    ws.H += ws.H_passive;                           // H = J M^{-1} J^T + Jb Mp^{-1} Jb^T, Eq. 48
  } else {
    ws.H_passive.setZero();
  }
  return ws.H;
}

}  // namespace unidyn
