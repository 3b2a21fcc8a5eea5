#pragma once
/// Data: the workspace of every algorithm. Made once per model (this allocates); after that no algorithm call
/// allocates on the heap. Quantities are in body coordinates unless the name says otherwise (`_world`, `_base`).
///
/// The fields are grouped by the pass that fills them, one struct a group, so a reader sees which algorithm owns
/// which buffer. Each group lists its buffers once, in buffers(); a static_assert checks that the list covers
/// the whole group (adding a field without listing it fails to compile), and bytes() is computed from the lists.
/// Names are the book's (Featherstone, RBDA) or the paper's; N = model.bodies(), nv = model.nv(), m = the number
/// of end-effectors.

#include <cstddef>
#include <tuple>
#include <type_traits>
#include <vector>

#include "unidyn/model/model.hpp"

namespace unidyn {

namespace detail {
template <typename T>
std::size_t heapBytes(const std::vector<T>& x) { return x.capacity() * sizeof(T); }
template <typename Derived>
std::size_t heapBytes(const Eigen::PlainObjectBase<Derived>& x) {
  return static_cast<std::size_t>(x.size()) * sizeof(typename Derived::Scalar);
}
template <typename... T>
std::size_t heapBytesOf(const std::tuple<const T&...>& t) {
  return std::apply([](const auto&... x) { return (std::size_t(0) + ... + heapBytes(x)); }, t);
}
template <typename Tuple>
struct SizeOfAll;
template <typename... T>
struct SizeOfAll<std::tuple<const T&...>> {
  static constexpr std::size_t value = (std::size_t(0) + ... + sizeof(T));
};
/// True when a group's buffers() names every member: the members' sizes add up to the group's (all of them are
/// pointer-sized handles, so there is no padding to hide one).
template <typename Group>
constexpr bool listsEveryBuffer() {
  return SizeOfAll<decltype(std::declval<const Group&>().buffers())>::value == sizeof(Group);
}
}  // namespace detail

/// Placements, twists and accelerations (forwardKinematics; the first passes of rnea, aba and crba).
template <typename S>
struct KinematicsData {
  explicit KinematicsData(const Model<S>& model)
      : X_J(model.bodies()),
        X_up(model.bodies()),
        X_world(model.bodies()),
        V(model.bodies(), Motion<S>::Zero()),
        a_vp(model.bodies(), Motion<S>::Zero()),
        A(model.bodies(), Motion<S>::Zero()),
        joint_sin(model.bodies(), S(0)),
        joint_cos(model.bodies(), S(1)) {}
  std::vector<Transform<S>> X_J;      // N, joint transform X_J(q), predecessor → body
  std::vector<Transform<S>> X_up;     // N, X_J X_T, parent → body (the paper's ⁱ⁻¹ᵢX, RBDA's X_up)
  std::vector<Transform<S>> X_world;  // N, world → body; rotationMatrix()/position() give the body's pose
  std::vector<Motion<S>> V;           // N, body twist Vᵢ = X_up Vλ + Φᵢ q̇ᵢ (Eq. 8)
  std::vector<Motion<S>> a_vp;        // N, velocity-product acceleration X_up a_vp,λ + Vᵢ × Φᵢ q̇ᵢ (V̇ᵢ at q̈ = 0)
  std::vector<Motion<S>> A;           // N, body acceleration V̇ᵢ = X_up V̇λ + Φᵢ q̈ᵢ + Vᵢ × Φᵢ q̇ᵢ (Eq. 15)
  std::vector<S> joint_sin, joint_cos;  // N, sin θ and cos θ of each aligned revolute joint (0 and 1 elsewhere)
  auto buffers() const { return std::tie(X_J, X_up, X_world, V, a_vp, A, joint_sin, joint_cos); }
};

/// Frames and end-effector Jacobians (updateFramePlacements, frameJacobian, endEffectorJacobians).
template <typename S>
struct FrameData {
  explicit FrameData(const Model<S>& model)
      : X_world_frame(model.frames()),
        J(Matrix6X<S>::Zero(6, model.nv())),
        J_ee(MatrixX<S>::Zero(6 * static_cast<Index>(model.endEffectors().size()), model.nv())),
        V_ee(VectorX<S>::Zero(6 * static_cast<Index>(model.endEffectors().size()))),
        drift_ee(VectorX<S>::Zero(6 * static_cast<Index>(model.endEffectors().size()))) {}
  std::vector<Transform<S>> X_world_frame;  // model.frames(), world → frame
  Matrix6X<S> J;                            // 6 × nv, one frame's Jacobian [Jb Jq] (base columns first)
  MatrixX<S> J_ee;                          // 6m × nv, the end-effectors' Jacobians stacked (Eq. 14)
  VectorX<S> V_ee;                          // 6m, the end-effectors' twists Ve = Jb Vb + Jq q̇
  VectorX<S> drift_ee;                      // 6m, the end-effectors' J̇ q̇
  auto buffers() const { return std::tie(X_world_frame, J, J_ee, V_ee, drift_ee); }
};

/// Inverse dynamics (rnea, jointReactions).
template <typename S>
struct RneaData {
  explicit RneaData(const Model<S>& model)
      : A_g(model.bodies(), Motion<S>::Zero()),
        f(model.bodies(), Force<S>::Zero()),
        reaction(model.bodies(), Vector6<S>::Zero()),
        tau(VectorX<S>::Zero(model.nv())) {}
  std::vector<Motion<S>> A_g;         // N, V̇ᵢ offset by the world's −g (RBDA's a₀ = −g); also aba's
  std::vector<Force<S>> f;            // N, wrench fᵢ carried by joint i onto body i (Eq. 19), body coordinates
  std::vector<Vector6<S>> reaction;   // N, Φᶜᵢ^T fᵢ: the first 6 − nvᵢ entries are the joint's constraint wrench
  VectorX<S> tau;                     // nv, generalized forces τ (base wrench fb first)
  auto buffers() const { return std::tie(A_g, f, reaction, tau); }
};

/// The composite-rigid-body pass in base coordinates (compositeInertiasInBase, crba).
template <typename S>
struct CrbaData {
  explicit CrbaData(const Model<S>& model)
      : Ic_base(model.bodies()),
        X_base(model.bodies()),
        Phi_base(Matrix6X<S>::Zero(6, model.nv())),
        F_base(Matrix6X<S>::Zero(6, model.nv())),
        M(MatrixX<S>::Zero(model.nv(), model.nv())) {}
  std::vector<RigidInertia<S>> Ic_base;  // N, composite inertia Icᵢ of i's subtree, base coordinates about the base
                                         // origin (Ic_base[0] is Mp for a 6-DoF base, Eq. 28)
  std::vector<Transform<S>> X_base;      // N, base → body
  Matrix6X<S> Phi_base;                  // 6 × nv, each DoF's free mode Φ' in base coordinates
  Matrix6X<S> F_base;                    // 6 × nv, Icᵢ Φ'_k for each DoF k of joint i (Map's columns, Eq. 28)
  MatrixX<S> M;                          // nv × nv, generalized inertia, both triangles
  auto buffers() const { return std::tie(Ic_base, X_base, Phi_base, F_base, M); }
};

/// Forward dynamics by the articulated-body algorithm (aba), RBDA Table 7.1's names.
template <typename S>
struct AbaData {
  explicit AbaData(const Model<S>& model)
      : IA(model.bodies(), Matrix6<S>::Zero()),
        pA(model.bodies(), Force<S>::Zero()),
        U(model.bodies(), Matrix6<S>::Zero()),
        Dinv(model.bodies(), Matrix6<S>::Zero()),
        u(model.bodies(), Vector6<S>::Zero()),
        c(model.bodies(), Motion<S>::Zero()),
        qdd(VectorX<S>::Zero(model.nv())) {}
  std::vector<Matrix6<S>> IA;    // N, articulated-body inertia Iᴬᵢ, body coordinates
  std::vector<Force<S>> pA;      // N, articulated-body bias force pᴬᵢ
  std::vector<Matrix6<S>> U;     // N, Uᵢ = Iᴬᵢ Φᵢ, first nvᵢ columns
  std::vector<Matrix6<S>> Dinv;  // N, Dᵢ^{-1} = (Φᵢ^T Iᴬᵢ Φᵢ)^{-1}, top-left nvᵢ × nvᵢ
  std::vector<Vector6<S>> u;     // N, uᵢ = τᵢ − Φᵢ^T pᴬᵢ, first nvᵢ entries
  std::vector<Motion<S>> c;      // N, velocity-product term cᵢ = Vᵢ × Φᵢ q̇ᵢ
  VectorX<S> qdd;                // nv, q̈ (base acceleration V̇b first)
  auto buffers() const { return std::tie(IA, pA, U, Dinv, u, c, qdd); }
};

/// The tree-sparse factor M = L^T D L of the generalized inertia (ltdlFactor, ltdlSolveInPlace, forwardDynamicsCrba;
/// RBDA §6.5).
template <typename S>
struct LtdlData {
  explicit LtdlData(const Model<S>& model)
      : LD(Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>::Zero(model.nv(), model.nv())),
        run_start(static_cast<std::size_t>(model.nv()), 0),
        qdd_crba(VectorX<S>::Zero(model.nv())) {}
  // nv × nv, row-major (a row of L is what the factor and the solves sweep): L strictly below the diagonal (unit
  // diagonal implied), D on it; written only on the λ-paths (M's nonzeros), the rest left as it was
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> LD;
  std::vector<Index> run_start;  // nv, first DoF of the run of consecutive λ-ancestors (λ(j) = j − 1) that ends at k
  VectorX<S> qdd_crba;           // nv, q̈ by forwardDynamicsCrba (base acceleration first)
  auto buffers() const { return std::tie(LD, run_start, qdd_crba); }
};

/// The passive force laws (passiveForces) and the staged entry points (forwardDynamics, inverseDynamics).
template <typename S>
struct ForceData {
  explicit ForceData(const Model<S>& model)
      : tau_passive(VectorX<S>::Zero(model.nv())),
        tau_total(VectorX<S>::Zero(model.nv())),
        tau_cmd(VectorX<S>::Zero(model.nv())) {}
  VectorX<S> tau_passive;  // nv, the passive laws' generalized forces (zero at active DoFs)
  VectorX<S> tau_total;    // nv, τ_cmd + tau_passive: what forwardDynamics hands to aba
  VectorX<S> tau_cmd;      // nv, inverseDynamics' command: rnea's τ − tau_passive
  auto buffers() const { return std::tie(tau_passive, tau_total, tau_cmd); }
};

template <typename S>
struct Data : KinematicsData<S>, FrameData<S>, RneaData<S>, CrbaData<S>, AbaData<S>, LtdlData<S>, ForceData<S> {
  explicit Data(const Model<S>& model)
      : KinematicsData<S>(model),
        FrameData<S>(model),
        RneaData<S>(model),
        CrbaData<S>(model),
        AbaData<S>(model),
        LtdlData<S>(model),
        ForceData<S>(model) {}

  // energy, momentum, centre of mass (energy.hpp, kinematics.hpp): fixed size, no buffers
  S kinetic_energy = S(0), potential_energy = S(0);
  Force<S> momentum_world = Force<S>::Zero();  // total spatial momentum, world coordinates about the world origin
  Vector3<S> com = Vector3<S>::Zero();         // centre of mass, world coordinates
  S mass = S(0);

  /// Memory held: the struct and every buffer it owns (capacities, not sizes).
  std::size_t bytes() const {
    return sizeof(*this) + detail::heapBytesOf(KinematicsData<S>::buffers()) +
           detail::heapBytesOf(FrameData<S>::buffers()) + detail::heapBytesOf(RneaData<S>::buffers()) +
           detail::heapBytesOf(CrbaData<S>::buffers()) + detail::heapBytesOf(AbaData<S>::buffers()) +
           detail::heapBytesOf(LtdlData<S>::buffers()) + detail::heapBytesOf(ForceData<S>::buffers());
  }

  static_assert(detail::listsEveryBuffer<KinematicsData<S>>() && detail::listsEveryBuffer<FrameData<S>>() &&
                    detail::listsEveryBuffer<RneaData<S>>() && detail::listsEveryBuffer<CrbaData<S>>() &&
                    detail::listsEveryBuffer<AbaData<S>>() && detail::listsEveryBuffer<LtdlData<S>>() &&
                    detail::listsEveryBuffer<ForceData<S>>(),
                "a Data group has a member its buffers() does not list");
};

}  // namespace unidyn
