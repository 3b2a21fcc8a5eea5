#pragma once
/// Cooperative inverse dynamics for controllers (issue 11 item 3): from the desired object acceleration V̇o (object
/// coordinates), a caller-chosen internal (squeezing) wrench f_int and the passive forces, the grasp wrenches fe,
/// the active joint forces T (with T̂ and the passive forces), and the q̈ that goes with them.
///
///   1. the object's wrench (Newton–Euler, gravity acting on the object):
///        fo = Mo V̇o + bo,  bo = Vo ×* Mo Vo − Mo (0, E_o g)
///   2. load distribution, fe_load = K W (W^T K W)^{-1} fo: of the grasp wrenches with W^T fe = fo, the one with
///      least Σ_e fe_e^T K_e^{-1} fe_e, K = diag(K_1 … K_m) a per-grasp spatial-inertia metric (6 × 6, SPD, grasp
///      e's coordinates). Then fe = fe_load + f_int, f_int checked to lie in the null space of W^T.
///   3. the accelerations: with the reduced operators of the default Partition (passive = base and non-active
///      DoFs; reduced/, ReferenceFrame::Local, the grasps' frames) the grasp frames accelerate by
///        V̇e = J q̈ + Jp Mp^{-1}(τp − Jp^T fe − Cp) + J̇ v                 (Eqs. 26, 36 (erratum 2), 41)
///      and rigid grasps in body coordinates need V̇e = W V̇o (Ẇ Vo = 0). So J q̈ = W V̇o − J̇ v − Jp Mp^{-1}(τp −
///      Jp^T fe − Cp), solved for the minimum-norm q̈ plus the caller's desired q̈ projected into J's null space:
///      q̈ = q̈_des + J⁺ (rhs − J q̈_des) (q̈_des = 0 if not given). Where the rows are inconsistent (more constraint
///      rows than J's rank, e.g. a desired V̇o the arms cannot follow), q̈ is the least-squares one and ws.residual
///      = |J q̈ − rhs|∞ says how far off (ws.consistent is false above settings.consistency_tolerance · max(1, |rhs|∞)).
///   4. T = M q̈ + C + J^T fe + Map^T Mp^{-1} τp (Eq. 28; reducedInverseDynamics), T̂ = T − Map^T Mp^{-1} τp, and
///      v̇p = Mp^{-1}(τp − Jp^T fe − Cp) − JD q̈ (Eq. 26): ws.qdd = [v̇p; q̈] in velocity order.
/// The passive forces τp: the caller's command at the passive DoFs (a free-flying base's thrust fb, prescribed
/// forces; zero free-floating) plus the model's spring–damper laws at (q, v) (a flexible base, elastic joints), as
/// forwardDynamics adds them. ws.tau_cmd (nv) is the command to give closedChainForwardDynamics for this motion.
///
/// Which metric, and why. The plain Moore–Penrose split fe = W (W^T W)^{-1} fo (K = 1) adds moments and forces in
/// one norm: a change of the length unit scales the moments and W's lever arms differently from the forces, so the
/// split itself changes (metres vs millimetres give different forces; tests/test_cooperative_inverse.cpp measures
/// it). A metric that transforms as a spatial inertia (K_e ↦ X* K_e X^{-1}) makes fe^T K^{-1} fe a unit-free
/// quantity and the split invariant. The default, K_e = W_e^{-T} Mo W_e^{-1}, the object's own inertia seen at
/// grasp e, is such a metric, needs nothing beyond the object, and gives W^T K W = m Mo, hence
///   fe_load,e = W_e^{-T} fo / m
/// an equal share of the object's wrench carried to each grasp frame (independent of units and of where the
/// grasps are). Callers wanting another sharing (e.g. by the arms' operational-space inertias) set ws.metric[e]
/// to any SPD 6 × 6 inertia-like matrix in grasp e's coordinates; it is invariant if it transforms as an inertia.
/// splitGraspWrenches separates any fe into its load and internal parts by the same metric:
///   load = K W (W^T K W)^{-1} W^T fe,  internal = fe − load  (W^T internal = 0; an oblique projection)
/// so that a round trip through closedChainForwardDynamics can be checked to give back f_int.
///
/// Buffers are in CooperativeInverseWorkspace (made once: this allocates). No heap allocation per call on the
/// regular path (J J^T positive definite; counted zero, operator new and Eigen's malloc, on the 2-arm space robot,
/// free-floating and fixed, by a standalone check — not yet in tests/test_allocation.cpp); where J J^T is singular
/// the eigendecomposition fallback allocates.

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "unidyn/algorithm/passive.hpp"
#include "unidyn/algorithm/reduced.hpp"
#include "unidyn/cooperative/system.hpp"

namespace unidyn {

/// Settings of cooperativeInverseDynamics.
template <typename S>
struct CooperativeInverseSettings {
  /// f_int is accepted as internal when both halves of W^T f_int are below internal_tolerance times the sum of the
  /// grasps' resultant magnitudes Σ_e |(W_e^T f_int,e)| (moments and forces compared separately: unit-free).
  S internal_tolerance = S(1e-9);
  /// J J^T counts as singular when its condition estimate exceeds 1 / singular_tolerance; then eigenvalues below
  /// singular_tolerance · (largest) are dropped (the minimum-norm, least-squares q̈).
  S singular_tolerance = S(1e-12);
  /// ws.consistent is false when |J q̈ − rhs|∞ > consistency_tolerance · max(1, |rhs|∞).
  S consistency_tolerance = S(1e-9);
};

/// Every buffer of cooperativeInverseDynamics for one CooperativeSystem, its settings and the results.
template <typename S>
struct CooperativeInverseWorkspace {
  explicit CooperativeInverseWorkspace(const CooperativeSystem<S>& system)
      : m(system.grasps()),
        nv(system.robot().nv()),
        reduced(system.robot(), Partition<S>(system.robot()), system.frames()),
        np(reduced.np),
        na(reduced.na),
        metric(static_cast<size_t>(m)),
        fe(VectorX<S>::Zero(6 * m)),
        fe_load(VectorX<S>::Zero(6 * m)),
        T(VectorX<S>::Zero(na)),
        T_hat(VectorX<S>::Zero(na)),
        tau_p(VectorX<S>::Zero(np)),
        qdd(VectorX<S>::Zero(nv)),
        qdd_a(VectorX<S>::Zero(na)),
        tau_cmd(VectorX<S>::Zero(nv)),
        KW(MatrixX<S>::Zero(6 * m, 6)),
        drift(VectorX<S>::Zero(6 * m)),
        rhs(VectorX<S>::Zero(6 * m)),
        y(VectorX<S>::Zero(6 * m)),
        rp(VectorX<S>::Zero(np)),
        qdd_des(VectorX<S>::Zero(na)),
        JJt(MatrixX<S>::Zero(6 * m, 6 * m)),
        JJt_llt(6 * m),
        JJt_eig(6 * m),
        eig_tmp(VectorX<S>::Zero(6 * m)) {
    useObjectInertiaMetric(system);
  }

  /// The default metric: K_e = W_e^{-T} Mo W_e^{-1}, the object's inertia seen at grasp e (the equal split).
  void useObjectInertiaMetric(const CooperativeSystem<S>& system) {
    for (Index e = 0; e < m; ++e) {
      const Matrix6<S> X_eo = system.objectToGrasp(e).inverse().toMatrix();  // W_e^{-1}: motion, grasp → object
      metric[static_cast<size_t>(e)] = X_eo.transpose() * system.objectInertia() * X_eo;
    }
  }

  Index m, nv;  // grasps, velocity DoFs
  ReducedWorkspace<S> reduced;  // the reduced operators of the default Partition, the grasps' frames
  Index np, na;                 // passive, active DoFs of that partition
  CooperativeInverseSettings<S> settings;
  std::vector<Matrix6<S>> metric;  // K_e per grasp (grasp e's coordinates, SPD); default the object's inertia

  // ---- results of the last call
  Vector6<S> fo = Vector6<S>::Zero();  // the object's wrench Mo V̇o + bo (object coordinates)
  Vector6<S> bo = Vector6<S>::Zero();  // its bias Vo ×* Mo Vo − Mo (0, E_o g)
  VectorX<S> fe;        // 6m, fe_load + f_int: the wrench each grasp frame exerts on the object, its own coordinates
  VectorX<S> fe_load;   // 6m, K W (W^T K W)^{-1} fo
  VectorX<S> T;         // na, the active joint forces
  VectorX<S> T_hat;     // na, T − Map^T Mp^{-1} τp (Eq. 28)
  VectorX<S> tau_p;     // np, the passive forces used: the command plus the spring–damper laws (fb first)
  VectorX<S> qdd;       // nv, [v̇p; q̈] in velocity order (base acceleration first)
  VectorX<S> qdd_a;     // na, q̈ of the active DoFs
  VectorX<S> tau_cmd;   // nv, the command for closedChainForwardDynamics: T at active DoFs, the passive command
  S residual = S(0);    // |J q̈ − rhs|∞
  bool consistent = true;  // residual within settings.consistency_tolerance
  bool singular = false;   // J J^T was singular (q̈ from the eigen fallback)
  Index rank = 0;          // rank of J J^T used
  Motion<S> Vo = Motion<S>::Zero();  // the object's twist through grasp 0
  Transform<S> X_object;             // world → object, through grasp 0

  // ---- scratch
  MatrixX<S> KW;                 // 6m × 6, K W
  Eigen::LLT<Matrix6<S>> WtKW_llt;
  VectorX<S> drift, rhs, y;      // 6m: J̇ v; the right-hand side of J q̈ = rhs; (J J^T)⁺ (rhs − J q̈_des)
  VectorX<S> rp;                 // np, Mp^{-1}(τp − Jp^T fe − Cp)
  VectorX<S> qdd_des;            // na, the caller's desired q̈ (zero if none)
  MatrixX<S> JJt;                // 6m × 6m
  Eigen::LLT<MatrixX<S>> JJt_llt;
  Eigen::SelfAdjointEigenSolver<MatrixX<S>> JJt_eig;
  VectorX<S> eig_tmp;
};

namespace detail {

// ws.KW = K W and the factor of W^T K W, checking each K_e (symmetric positive definite).
template <typename S>
void prepareLoadMetric(const CooperativeSystem<S>& sys, CooperativeInverseWorkspace<S>& ws) {
  Matrix6<S> WtKW = Matrix6<S>::Zero();
  for (Index e = 0; e < ws.m; ++e) {
    const Matrix6<S>& K = ws.metric[static_cast<size_t>(e)];
    Eigen::LLT<Matrix6<S>> chk(K);
    if (!K.allFinite() || !K.isApprox(K.transpose(), S(1e-12) * (S(1) + K.cwiseAbs().maxCoeff())) ||
        chk.info() != Eigen::Success)
      throw ModelError("unidyn: cooperativeInverseDynamics: ws.metric[" + std::to_string(e) +
                       "] is not a symmetric positive definite 6 × 6 matrix");
    const Matrix6<S> We = sys.objectToGrasp(e).toMatrix();
    const Matrix6<S> KWe = K * We;
    ws.KW.template middleRows<6>(6 * e) = KWe;
    WtKW.noalias() += We.transpose() * KWe;
  }
  ws.WtKW_llt.compute(WtKW);
  if (ws.WtKW_llt.info() != Eigen::Success)
    throw ModelError("unidyn: cooperativeInverseDynamics: W^T K W is not positive definite (the metric ws.metric)");
}

// Throws ModelError unless W^T f_int vanishes relative to the grasps' own resultants (moments and forces apart).
// The moments' scale includes each force times the largest lever arm L (grasp origin to object origin): a squeeze
// along a line through the object's origin has zero moments, and its rounding error (about eps |f| L) must pass.
template <typename S, typename F>
void checkInternalWrench(const CooperativeSystem<S>& sys, const CooperativeInverseWorkspace<S>& ws, const F& f_int) {
  Vector6<S> sum = Vector6<S>::Zero();
  S scale_n = S(0), scale_f = S(0), lever = S(0);
  for (Index e = 0; e < ws.m; ++e) {
    const Force<S> fo_e = sys.objectToGrasp(e).applyTranspose(Force<S>(Vector6<S>(f_int.template segment<6>(6 * e))));
    sum += fo_e.data;
    scale_n += fo_e.angular().norm();
    scale_f += fo_e.linear().norm();
    using std::max;
    lever = max(lever, sys.objectToGrasp(e).r.norm());  // grasp e's origin in object coordinates
  }
  scale_n += lever * scale_f;
  if (!sum.allFinite() || sum.template head<3>().norm() > ws.settings.internal_tolerance * scale_n ||
      sum.template tail<3>().norm() > ws.settings.internal_tolerance * scale_f)
    throw ModelError("unidyn: cooperativeInverseDynamics: f_int is not an internal wrench: its resultant on the object "
                     "W^T f_int has moment " + std::to_string(detail::valueAsDouble(sum.template head<3>().norm())) +
                     " and force " + std::to_string(detail::valueAsDouble(sum.template tail<3>().norm())) +
                     " against grasp resultants of " + std::to_string(detail::valueAsDouble(scale_n)) + " and " +
                     std::to_string(detail::valueAsDouble(scale_f)) + " (relative tolerance " +
                     std::to_string(detail::valueAsDouble(ws.settings.internal_tolerance)) + ")");
}

// ws.y = (J J^T)⁺ ws.y in place, Cholesky or the eigen fallback (sets ws.singular, ws.rank).
template <typename S>
void solveJJt(CooperativeInverseWorkspace<S>& ws) {
  ws.JJt_llt.compute(ws.JJt);
  bool ok = ws.JJt_llt.info() == Eigen::Success;
  if (ok) {
    const auto d = ws.JJt_llt.matrixLLT().diagonal();
    const S lo = d.minCoeff(), hi = d.maxCoeff();
    ok = lo > S(0) && (hi / lo) * (hi / lo) * ws.settings.singular_tolerance < S(1);
  }
  if (ok) {
    ws.singular = false;
    ws.rank = 6 * ws.m;
    ws.JJt_llt.solveInPlace(ws.y);
    return;
  }
  ws.singular = true;
  ws.JJt_eig.compute(ws.JJt);
  const auto& lam = ws.JJt_eig.eigenvalues();  // ascending
  const S cut = ws.settings.singular_tolerance * lam[lam.size() - 1];
  ws.eig_tmp.noalias() = ws.JJt_eig.eigenvectors().transpose() * ws.y;
  ws.rank = 0;
  for (Index k = 0; k < lam.size(); ++k) {
    if (lam[k] > cut) {
      ws.eig_tmp[k] /= lam[k];
      ++ws.rank;
    } else {
      ws.eig_tmp[k] = S(0);
    }
  }
  ws.y.noalias() = ws.JJt_eig.eigenvectors() * ws.eig_tmp;
}

template <typename S, typename Q, typename V, typename F, typename P>
void cooperativeInverse(const CooperativeSystem<S>& sys, Data<S>& data, CooperativeInverseWorkspace<S>& ws,
                        const Eigen::MatrixBase<Q>& q, const Eigen::MatrixBase<V>& v, const Motion<S>& Vdot_o,
                        const Eigen::MatrixBase<F>& f_int, const Eigen::MatrixBase<P>& tau_p_cmd) {
  const Model<S>& model = sys.robot();
  const char* const who = "unidyn: cooperativeInverseDynamics: ";  // a std::string would allocate on every call
  if (q.size() != model.nq() || v.size() != model.nv())
    throw ModelError(std::string(who) + "q has " + std::to_string(q.size()) + " entries and v " + std::to_string(v.size()) +
                     ", the robot has nq = " + std::to_string(model.nq()) + ", nv = " + std::to_string(model.nv()));
  if (f_int.size() != 6 * ws.m)
    throw ModelError(std::string(who) + "f_int has " + std::to_string(f_int.size()) + " entries, expected 6 × " +
                     std::to_string(ws.m) + " grasps = " + std::to_string(6 * ws.m));
  if (tau_p_cmd.size() != ws.np)
    throw ModelError(std::string(who) + "tau_p has " + std::to_string(tau_p_cmd.size()) + " entries, the default partition has " +
                     std::to_string(ws.np) + " passive DoFs (base first, then the non-active joints' DoFs)");
  checkInternalWrench(sys, ws, f_int);
  ReducedWorkspace<S>& rw = ws.reduced;

  // the reduced operators (position and velocity stages), then the kinematics of the grasps (the bias pass
  // overwrote data's twists, so forwardKinematics comes second)
  reducedOperators(model, data, rw, q, v, ReferenceFrame::Local);
  forwardKinematics(model, data, q, v);
  for (Index e = 0; e < ws.m; ++e)
    ws.drift.template segment<6>(6 * e) =
        frameJacobianDrift(model, data, sys.frames()[static_cast<size_t>(e)], ReferenceFrame::Local).data;
  ws.X_object = sys.objectPlacement(data, 0);
  ws.Vo = sys.objectTwist(data, 0);

  // the passive forces: the command plus the spring–damper laws (as forwardDynamics adds them)
  springDamperForces(model, data, q, v);
  for (Index k = 0; k < ws.np; ++k) ws.tau_p[k] = tau_p_cmd[k] + data.tau_passive[rw.partition.passive()[k]];

  // 1. fo = Mo V̇o + bo, gravity on the object
  const Matrix6<S>& Mo = sys.objectInertia();
  Vector6<S> g_o;
  g_o << Vector3<S>::Zero(), ws.X_object.E * model.gravity();
  ws.bo = ws.Vo.crossForce(Force<S>(Vector6<S>(Mo * ws.Vo.data))).data - Mo * g_o;
  ws.fo.noalias() = Mo * Vdot_o.data;
  ws.fo += ws.bo;
  // 2. fe = K W (W^T K W)^{-1} fo + f_int
  prepareLoadMetric(sys, ws);
  const Vector6<S> lam = ws.WtKW_llt.solve(ws.fo);
  ws.fe_load.noalias() = ws.KW * lam;
  ws.fe = ws.fe_load + f_int;
  // 3. J q̈ = W V̇o − J̇ v − Jp Mp^{-1}(τp − Jp^T fe − Cp)
  ws.rhs.noalias() = sys.graspMatrix() * Vdot_o.data;
  ws.rhs -= ws.drift;
  if (ws.np > 0) {
    ws.rp = ws.tau_p - rw.Cp;
    ws.rp.noalias() -= rw.Jp.transpose() * ws.fe;
    solveMp(rw, ws.rp);
    ws.rhs.noalias() -= rw.Jp * ws.rp;
  }
  // q̈ = q̈_des + J^T (J J^T)⁺ (rhs − J q̈_des)
  ws.JJt.noalias() = rw.J * rw.J.transpose();
  ws.y = ws.rhs;
  ws.y.noalias() -= rw.J * ws.qdd_des;
  solveJJt(ws);  // in place: ws.y = (J J^T)⁺ (rhs − J q̈_des)
  ws.qdd_a = ws.qdd_des;
  ws.qdd_a.noalias() += rw.J.transpose() * ws.y;
  ws.drift.noalias() = rw.J * ws.qdd_a;  // the drift is spent: its buffer takes the constraint rows' residual
  ws.drift -= ws.rhs;
  ws.residual = ws.drift.size() > 0 ? ws.drift.cwiseAbs().maxCoeff() : S(0);
  const S rhs_scale = ws.rhs.size() > 0 ? ws.rhs.cwiseAbs().maxCoeff() : S(0);
  ws.consistent = ws.residual <= ws.settings.consistency_tolerance * (rhs_scale > S(1) ? rhs_scale : S(1));
  // 4. T = M q̈ + C + J^T fe + Map^T Mp^{-1} τp, v̇p (Eqs. 26, 28)
  reducedInverseDynamics(rw, ws.qdd_a, ws.tau_p, ws.fe);
  ws.T = rw.tau_a;
  ws.T_hat = ws.T;
  if (ws.np > 0) ws.T_hat.noalias() -= rw.JD.transpose() * ws.tau_p;  // Map^T Mp^{-1} = JD^T
  rw.partition.merge(rw.vdot_p, ws.qdd_a, ws.qdd);
  rw.partition.merge(tau_p_cmd, ws.T, ws.tau_cmd);
}

}  // namespace detail

/// Cooperative inverse dynamics at (q, v) (see the header comment): the desired object acceleration Vdot_o (object
/// coordinates, the derivative of Vo), the internal wrench f_int (6m, in the null space of W^T: ModelError
/// otherwise), the commanded passive forces tau_p (np of the default Partition: a free-flying base's fb first, then
/// the passive joints' prescribed forces; zero for none); the spring–damper laws are added. Results in ws: fe,
/// fe_load, T, T_hat, tau_p (total), qdd, qdd_a, tau_cmd, residual, consistent. Overwrites data.
template <typename S, typename Q, typename V, typename F, typename P>
void cooperativeInverseDynamics(const CooperativeSystem<S>& sys, Data<S>& data, CooperativeInverseWorkspace<S>& ws,
                                const Eigen::MatrixBase<Q>& q, const Eigen::MatrixBase<V>& v, const Motion<S>& Vdot_o,
                                const Eigen::MatrixBase<F>& f_int, const Eigen::MatrixBase<P>& tau_p) {
  ws.qdd_des.setZero();
  detail::cooperativeInverse(sys, data, ws, q, v, Vdot_o, f_int, tau_p);
}

/// The same with desired active-joint accelerations qdd_des (na, the default Partition's active DoFs in order) for
/// a redundant system: q̈ = q̈_des + J⁺ (rhs − J q̈_des), the desired q̈ projected into the constraint-consistent
/// set (its part in J's null space kept, the rest replaced by the minimum-norm correction).
template <typename S, typename Q, typename V, typename F, typename P, typename D>
void cooperativeInverseDynamics(const CooperativeSystem<S>& sys, Data<S>& data, CooperativeInverseWorkspace<S>& ws,
                                const Eigen::MatrixBase<Q>& q, const Eigen::MatrixBase<V>& v, const Motion<S>& Vdot_o,
                                const Eigen::MatrixBase<F>& f_int, const Eigen::MatrixBase<P>& tau_p,
                                const Eigen::MatrixBase<D>& qdd_des) {
  if (qdd_des.size() != ws.na)
    throw ModelError("unidyn: cooperativeInverseDynamics: qdd_des has " + std::to_string(qdd_des.size()) +
                     " entries, the default partition has " + std::to_string(ws.na) + " active DoFs");
  ws.qdd_des = qdd_des;
  detail::cooperativeInverse(sys, data, ws, q, v, Vdot_o, f_int, tau_p);
}

/// Any grasp wrenches fe (6m) split by ws.metric into the part that moves the object and the internal part:
/// load = K W (W^T K W)^{-1} W^T fe, internal = fe − load (W^T internal = 0). load, internal: 6m.
template <typename S, typename Fe, typename L, typename I>
void splitGraspWrenches(const CooperativeSystem<S>& sys, CooperativeInverseWorkspace<S>& ws, const Eigen::MatrixBase<Fe>& fe,
                        const Eigen::MatrixBase<L>& load_, const Eigen::MatrixBase<I>& internal_) {
  auto& load = const_cast<Eigen::MatrixBase<L>&>(load_);
  auto& internal = const_cast<Eigen::MatrixBase<I>&>(internal_);
  if (fe.size() != 6 * ws.m)
    throw ModelError("unidyn: splitGraspWrenches: fe has " + std::to_string(fe.size()) + " entries, expected 6 × " +
                     std::to_string(ws.m) + " grasps = " + std::to_string(6 * ws.m));
  detail::prepareLoadMetric(sys, ws);
  Vector6<S> fo;
  fo.noalias() = sys.graspMatrix().transpose() * fe;
  const Vector6<S> lam = ws.WtKW_llt.solve(fo);
  load.noalias() = ws.KW * lam;
  internal = fe - load;
}

}  // namespace unidyn
