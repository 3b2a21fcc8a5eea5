#pragma once
/// ClosedChainWorkspace: every buffer of the closed-chain dynamics of one CooperativeSystem, made once (this
/// allocates; the calls do not, except the singular fallback's eigendecomposition), and the settings and results
/// of the last call.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "unidyn/cooperative/system.hpp"

namespace unidyn {

/// What closedChainForwardDynamics does where the matrix it solves for fe is singular.
enum class SingularGrasp {
  MinimumNorm,  // return q̈ (unique there) with the minimum-norm fe, and set ClosedChainWorkspace::singular
  Throw,        // throw ModelError naming the condition estimate
};

/// Settings of the closed-chain solve.
template <typename S>
struct ClosedChainSettings {
  /// Baumgarte stabilisation of the acceleration-level grasp constraint: V̇e − W V̇o = −kd ε̇ − kp ε per grasp,
  /// ε the grasp's pose error and ε̇ its twist error (grasp 0 defines the object, so its error is zero). kp in
  /// 1/s², kd in 1/s; zero (the default) is the exact constraint.
  S kp = S(0), kd = S(0);
  /// A = H + W Mo^{-1} W^T counts as singular when its condition estimate exceeds 1 / singular_tolerance; then
  /// eigenvalues below singular_tolerance · (largest) are dropped (the minimum-norm fe).
  S singular_tolerance = S(1e-10);
  SingularGrasp on_singular = SingularGrasp::MinimumNorm;
};

/// Six wrench or acceleration columns side by side, stored by rows: the recursions transform all six columns at
/// once with 6-wide row operations (a 3 × 3 rotation is three row combinations, a cross product two).
template <typename S>
using ColumnBlock6 = Eigen::Matrix<S, 6, 6, Eigen::RowMajor>;
template <typename S>
using RowMatrixX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

template <typename S>
struct ClosedChainWorkspace {
  explicit ClosedChainWorkspace(const CooperativeSystem<S>& system)
      : m(system.grasps()),
        qdd(VectorX<S>::Zero(system.robot().nv())),
        fe(VectorX<S>::Zero(6 * m)),
        H(MatrixX<S>::Zero(6 * m, 6 * m)),
        G(MatrixX<S>::Zero(system.robot().nv(), 6 * m)),
        A(MatrixX<S>::Zero(6 * m, 6 * m)),
        A_L(RowMatrixX<S>::Zero(6 * m, 6 * m)),
        A_eig(6 * m),
        Vdot_e_open(VectorX<S>::Zero(6 * m)),
        rhs(VectorX<S>::Zero(6 * m)),
        pos_error(VectorX<S>::Zero(6 * m)),
        vel_error(VectorX<S>::Zero(6 * m)),
        eig_tmp(VectorX<S>::Zero(6 * m)),
        qdd_open(VectorX<S>::Zero(system.robot().nv())),
        dqdd(VectorX<S>::Zero(system.robot().nv())),
        Ut(static_cast<size_t>(system.robot().bodies()), ColumnBlock6<S>::Zero()),
        Acc(static_cast<size_t>(system.robot().bodies()), ColumnBlock6<S>::Zero()),
        p(static_cast<size_t>(system.robot().bodies()), Vector6<S>::Zero()),
        a(static_cast<size_t>(system.robot().bodies()), Vector6<S>::Zero()),
        ut(static_cast<size_t>(system.robot().bodies()), Vector6<S>::Zero()),
        X_world(static_cast<size_t>(system.robot().bodies())),
        on_path(static_cast<size_t>(system.robot().bodies()), -1) {}

  Index m;  // grasps
  ClosedChainSettings<S> settings;

  // ---- results of the last closedChainForwardDynamics
  VectorX<S> qdd;             // nv, the closed-chain q̈ (base acceleration V̇b first, as aba)
  Motion<S> Vdot_o = Motion<S>::Zero();           // the object's spatial acceleration, object coordinates (derivative of Vo)
  VectorX<S> fe;              // 6m, the wrench each grasp frame exerts on the object, its own coordinates
  bool singular = false;      // A was singular: fe is the minimum-norm solution
  S condition = S(1);         // condition estimate of A (squared ratio of the extreme Cholesky pivots; the
                              // eigenvalue ratio on the singular path)
  Index rank = 0;             // rank of A used (6m unless singular)

  // ---- intermediate quantities (Table I), valid after the call
  MatrixX<S> H;               // 6m × 6m, J M^{-1} J^T of the whole system (= J M^{-1} J^T + Jb Mp^{-1} Jb^T, Eq. 48)
  MatrixX<S> G;               // nv × 6m, M^{-1} J^T: the DoFs' responses to the grasps' unit wrenches on the robot
  MatrixX<S> A;               // 6m × 6m, H + W Mo^{-1} W^T
  RowMatrixX<S> A_L;          // 6m × 6m, the Cholesky factor of A (lower triangle) on the regular path
  Eigen::SelfAdjointEigenSolver<MatrixX<S>> A_eig;
  VectorX<S> Vdot_e_open;     // 6m, grasp-frame accelerations with fe = 0 (true accelerations, not offset by −g)
  VectorX<S> rhs;             // 6m, A fe = rhs
  VectorX<S> pos_error;       // 6m, per grasp the pose error ε (log of actual relative to where grasp 0 puts it)
  VectorX<S> vel_error;       // 6m, per grasp Ve − W_e Vo
  VectorX<S> eig_tmp;         // 6m, scratch
  VectorX<S> qdd_open;        // nv, q̈ with fe = 0
  VectorX<S> dqdd;            // nv, q̈ − q̈_open = −M^{-1} J^T fe
  Motion<S> Vo = Motion<S>::Zero();               // the object's twist (through grasp 0)
  Transform<S> X_object;      // world → object frame (through grasp 0)

  // ---- scratch of the recursions (per body)
  std::vector<ColumnBlock6<S>> Ut;   // u'ᵢ = −Φᵢ^T p'ᵢ, top nvᵢ rows
  std::vector<ColumnBlock6<S>> Acc;  // a'ᵢ, the acceleration response (6 columns)
  std::vector<Vector6<S>> p, a, ut;  // the same for one wrench vector
  std::vector<Transform<S>> X_world;  // world → body, for the support bodies (aba does not form it)
  std::vector<Index> on_path;   // per body: the grasp whose path the backward sweep last marked
};

}  // namespace unidyn
