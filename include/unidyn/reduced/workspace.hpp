#pragma once
/// ReducedWorkspace: every buffer of the reduced operators for one model, one partition and one list of frames, made
/// once (this allocates; no reduced call does after), with the record of which stage left which fields valid.
///
/// The stages, in order (MuJoCo's position → velocity → acceleration pipeline; ReducedStage names the bits):
///   position   Blocks     Mp, Map, Mp's factor, JD         disturbanceJacobian(q)       (the composite-inertia pass)
///              Schur      Ma, M                            schurComplement(q)
///              Factor     M's Cholesky factor              factorReducedInertia
///              Jacobians  J; FrameJacobians: J_full, Jp, Ja  generalizedJacobians(q), reducedInertia(q)
///   velocity   Bias       Cp, Ca, C                        reducedBias(q, v), at the position stage's q
///   solves     qdd_a, vdot_p, tau_a, tau_p, v_p, V_e, Minv, H, N: read the stages above, fill their own fields
/// A stage taking q first looks at the stamp of the position stage (q, bit for bit, and the Data it was computed
/// in, untouched since): when it matches, the composite-inertia pass and the blocks are not run again. Running the
/// position stage at a new q clears every later bit. A stage taking no q checks the bits it reads and throws
/// ModelError, naming what to run, when one is missing (a bit test: the check is always on).

#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "unidyn/model/data.hpp"
#include "unidyn/model/partition.hpp"
#include "unidyn/reduced/factor.hpp"

namespace unidyn {

/// The stages of the reduced operators: the bits of ReducedWorkspace::stages, each the fields it leaves valid.
struct ReducedStage {
  static constexpr unsigned Blocks = 1u << 0;          // Mp, Map, Mp's factor, JD (disturbanceJacobian)
  static constexpr unsigned Schur = 1u << 1;           // Ma, M (schurComplement)
  static constexpr unsigned Factor = 1u << 2;          // M_llt (factorReducedInertia)
  static constexpr unsigned Jacobians = 1u << 3;       // J (generalizedJacobians, reducedInertia)
  static constexpr unsigned FrameJacobians = 1u << 4;  // J_full, Jp, Ja (reducedInertia; generalizedJacobians
                                                       // except for a free base)
  static constexpr unsigned Bias = 1u << 5;            // Cp, Ca, C (reducedBias)
};

/// Every buffer of the reduced operators. np = passive DoFs, na = active DoFs, m = frames, N = model.bodies().
template <typename S>
struct ReducedWorkspace {
  /// frames: the frames whose Jacobians are stacked (default: the model's end-effectors, in their order).
  ReducedWorkspace(const Model<S>& model, const Partition<S>& partition_, std::vector<Index> frames_ = {})
      : partition(partition_),
        frames(frames_.empty() ? model.endEffectors() : std::move(frames_)),
        np(partition_.np()),
        na(partition_.na()),
        m(static_cast<Index>(frames.size())),
        q_stamp(VectorX<S>::Zero(model.nq())),
        X_base_stamp(static_cast<size_t>(model.bodies())),
        Mp(MatrixX<S>::Zero(np, np)),
        Map(MatrixX<S>::Zero(np, na)),
        Ma(MatrixX<S>::Zero(na, na)),
        Lp(MatrixX<S>::Zero(np, np)),
        Linv(MatrixX<S>::Zero(np, np)),
        MapT(MatrixX<S>::Zero(na, np)),
        Yt(MatrixX<S>::Zero(na, np)),
        JDt(MatrixX<S>::Zero(na, np)),
        JD(MatrixX<S>::Zero(np, na)),
        M(MatrixX<S>::Zero(na, na)),
        M_llt(na),
        J_full(MatrixX<S>::Zero(6 * m, model.nv())),
        Jp(MatrixX<S>::Zero(6 * m, np)),
        Ja(MatrixX<S>::Zero(6 * m, na)),
        J(MatrixX<S>::Zero(6 * m, na)),
        J_frame(Matrix6X<S>::Zero(6, model.nv())),
        Cp(VectorX<S>::Zero(np)),
        Ca(VectorX<S>::Zero(na)),
        C(VectorX<S>::Zero(na)),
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

  /// True when every stage bit of `s` is set.
  bool has(unsigned s) const { return (stages & s) == s; }

  // ---- set-up
  Partition<S> partition;
  std::vector<Index> frames;  // m frame ids, the rows 6e..6e+5 of every stacked Jacobian
  Index np, na, m;
  // The paper's case: a 6-DoF base whose free modes are the unit twists (Φb = 1), the passive set exactly its DoFs.
  // Then Mp = Ic₀ and Map's columns are the joints' F_base columns, with no projection, and fixed-size steps
  // (FreeBaseFactor) replace the general ones.
  bool free_base = false;

  // ---- the record of the stages
  unsigned stages = 0;                         // ReducedStage bits: which fields below are valid
  VectorX<S> q_stamp;                          // nq, the q of the position stage (compared bit for bit)
  const Data<S>* data_stamp = nullptr;         // the Data its composite-inertia pass wrote
  std::vector<Transform<S>> X_base_stamp;      // N, that pass's data.X_base: a later crba at another q shows here
  Transform<S> X_up0_stamp;                    // the base's placement X_up[0] at q, which any kinematic pass rewrites
  Index position_passes = 0;                   // composite-inertia passes run so far (none when the stamp matched)

  // ---- position stage, Blocks: the passive rows of the block form and Mp's factor
  MatrixX<S> Mp;                 // np × np, passive block (Eq. 28; for a free base Ic₀, the composite inertia)
  MatrixX<S> Map;                // np × na, coupling block
  MatrixX<S> Ma;                 // na × na, active block (Schur)
  MatrixX<S> Lp, Linv;           // np × np, Mp = Lp Lp^T and Lp^{-1} (lower); not formed for free_base
  FreeBaseFactor<S> mp_factor;   // free_base: Mp^{-1} = G^T G through the centre of mass (freeBaseFactor)
  MatrixX<S> MapT, Yt, JDt;      // na × np: Map^T, (Lp^{-1} Map)^T, JD^T, so the products run down columns
  MatrixX<S> JD;                 // np × na, disturbance Jacobian JD = Mp^{-1} Map (Eq. 38)
  // ---- position stage, Schur and Factor
  MatrixX<S> M;                  // na × na, M = Ma − Map^T Mp^{-1} Map (Eq. 28), both triangles
  Eigen::LLT<MatrixX<S>> M_llt;  // M's Cholesky factor (Factor)
  // ---- position stage, Jacobians and FrameJacobians (rows 6e..6e+5 for frames[e], in the call's ReferenceFrame)
  MatrixX<S> J_full;             // 6m × nv, [Jp Ja] in velocity-index order (FrameJacobians)
  MatrixX<S> Jp, Ja;             // 6m × np, 6m × na: its passive and active columns (FrameJacobians)
  MatrixX<S> J;                  // 6m × na, generalized Jacobian J = Ja − Jp JD (Eq. 41)
  Matrix6X<S> J_frame;           // 6 × nv, scratch of generalizedJacobian
  std::vector<Index> on_path;    // na, scratch of the free-base Jacobians: per active DoF, the last frame it moves (+1)
  // ---- velocity stage, Bias
  VectorX<S> Cp, Ca;             // np, na: the bias rows [Cp; Ca] = nonLinearEffects partitioned (gravity included)
  VectorX<S> C;                  // na, C = Ca − Map^T Mp^{-1} Cp (Eq. 28)
  // ---- solves (dynamics.hpp, momentum.hpp)
  VectorX<S> tau_a, tau_p;       // na, np: active forces T (inverse dynamics), passive forces τp (reducedPassiveForces)
  VectorX<S> qdd_a, vdot_p;      // na, np: q̈ (forward dynamics) and v̇p (Eq. 26)
  VectorX<S> v_p, V_e;           // np, 6m: passive velocities and frame twists under a momentum h
  VectorX<S> rp, ra;             // np, na: scratch
  // ---- inverse inertias and operational space (operational_space.hpp)
  MatrixX<S> Minv;                    // na × na, M^{-1}
  MatrixX<S> JDMinv;                  // np × na, JD M^{-1}
  MatrixX<S> Pinv;                    // np × np, Mp^{-1} + JD M^{-1} JD^T: the passive block of the inverse
  MatrixX<S> Minv_full;               // nv × nv, the whole system's inverse inertia, velocity-index order
  MatrixX<S> MinvJt, MpinvJpt;        // na × 6m, np × 6m: M^{-1} J^T, Mp^{-1} Jp^T
  MatrixX<S> H_active, H_passive, H;  // 6m × 6m: J M^{-1} J^T, Jp Mp^{-1} Jp^T, H = their sum (Eq. 48)
  // ---- reaction null space
  Eigen::JacobiSVD<MatrixX<S>> svd;   // of Map
  MatrixX<S> N;                       // na × na, first `nullity` columns: orthonormal basis of {q̇ : Map q̇ = 0}
  MatrixX<S> P_null;                  // na × na, N N^T
  Index nullity = 0;
};

namespace detail {

template <typename S>
void checkReducedModel(const Model<S>& model, const ReducedWorkspace<S>& ws) {
  if (ws.partition.nv() != model.nv())
    throw ModelError("unidyn: reduced operators: the workspace is for nv = " + std::to_string(ws.partition.nv()) +
                     ", the model has nv = " + std::to_string(model.nv()));
}

template <typename S, typename Fe>
void checkFrameWrenches(const ReducedWorkspace<S>& ws, const Eigen::MatrixBase<Fe>& fe) {
  if (fe.size() != 6 * ws.m)
    throw ModelError("unidyn: reduced operators: fe has " + std::to_string(fe.size()) + " entries, expected 6 × " +
                     std::to_string(ws.m) + " frames = " + std::to_string(6 * ws.m));
}

/// Throws ModelError unless every stage of `needed` is valid, naming the missing ones and the call that fills each.
template <typename S>
void requireStages(const ReducedWorkspace<S>& ws, unsigned needed, const char* who) {
  if (ws.has(needed)) return;
  static const char* const what[] = {
      "Mp, Map and JD (disturbanceJacobian, schurComplement or reducedInertia at q)",
      "M (schurComplement or reducedInertia at q)",
      "M's factor (factorReducedInertia or reducedInertia)",
      "the generalized Jacobians J (generalizedJacobians or reducedInertia at q)",
      "the frames' Jacobians J_full, Jp, Ja (reducedInertia at q)",
      "C, Cp, Ca (reducedBias at the position stage's q)"};
  std::string missing;
  for (unsigned b = 0; b < 6; ++b)
    if ((needed & (1u << b)) && !(ws.stages & (1u << b))) missing += std::string(missing.empty() ? "" : "; ") + what[b];
  throw ModelError(std::string("unidyn: ") + who + ": not computed at the current configuration: " + missing);
}

/// The stages that frame wrenches fe add to a solve: J, and Jp where there is a passive side.
template <typename S>
unsigned frameWrenchStages(const ReducedWorkspace<S>& ws, bool with_fe) {
  if (!with_fe || ws.m == 0) return 0;
  return ReducedStage::Jacobians | (ws.np > 0 ? ReducedStage::FrameJacobians : 0u);
}

/// True when data's composite-inertia fields are as the position stage left them (X_base bit for bit: the other
/// fields of that pass, Ic_base, Phi_base and F_base, are functions of X_base, and no algorithm but crba and
/// compositeInertiasInBase writes any of them). O(N).
template <typename S>
bool crbaFieldsUnchanged(const ReducedWorkspace<S>& ws, const Data<S>& data) {
  if (ws.data_stamp != &data) return false;
  for (size_t i = 0; i < ws.X_base_stamp.size(); ++i)
    if (!(data.X_base[i].E == ws.X_base_stamp[i].E) || !(data.X_base[i].r == ws.X_base_stamp[i].r)) return false;
  return true;
}

/// True when the position stage is valid for q in this data: Blocks set, the same q bit for bit, and the pass's
/// fields untouched since (crbaFieldsUnchanged). O(nq + N), against the pass's O(N) transforms and inertias.
/// A scalar that carries more than its value (an AutoDiffScalar's derivatives) compares equal at equal values with
/// other derivatives, so for such a scalar the stage is never taken as current.
template <typename S, typename Q>
bool positionStageCurrent(const ReducedWorkspace<S>& ws, const Data<S>& data, const Eigen::MatrixBase<Q>& q) {
  if constexpr (!std::is_floating_point_v<S>) return false;
  if (!ws.has(ReducedStage::Blocks) || q.size() != ws.q_stamp.size()) return false;
  if (!(q.array() == ws.q_stamp.array()).all()) return false;
  return crbaFieldsUnchanged(ws, data);
}

}  // namespace detail

}  // namespace unidyn
