#pragma once
/// Data: the workspace of every algorithm. Made once per model (this allocates); after that no
/// algorithm call allocates on the heap. Quantities are in body coordinates unless the name says world.

#include <cstddef>
#include <type_traits>
#include <vector>

#include "unidyn/model/model.hpp"

namespace unidyn {

template <typename S>
struct Data {
  explicit Data(const Model<S>& model)
      : X_J(model.bodies()),
        X_up(model.bodies()),
        X_world(model.bodies()),
        V(model.bodies(), Motion<S>::Zero()),
        a(model.bodies(), Motion<S>::Zero()),
        A(model.bodies(), Motion<S>::Zero()),
        X_world_frame(model.frames()),
        J(Matrix6X<S>::Zero(6, model.nv())),
        J_ee(MatrixX<S>::Zero(6 * static_cast<Index>(model.endEffectors().size()), model.nv())),
        V_ee(VectorX<S>::Zero(6 * static_cast<Index>(model.endEffectors().size()))),
        drift_ee(VectorX<S>::Zero(6 * static_cast<Index>(model.endEffectors().size()))),
        A_g(model.bodies(), Motion<S>::Zero()),
        f(model.bodies(), Force<S>::Zero()),
        reaction(model.bodies(), Vector6<S>::Zero()),
        tau(VectorX<S>::Zero(model.nv())),
        Ic(model.bodies()),
        X_base(model.bodies()),
        S_base(Matrix6X<S>::Zero(6, model.nv())),
        F_base(Matrix6X<S>::Zero(6, model.nv())),
        M(MatrixX<S>::Zero(model.nv(), model.nv())),
        Ia(model.bodies(), Matrix6<S>::Zero()),
        pA(model.bodies(), Force<S>::Zero()),
        U(model.bodies(), Matrix6<S>::Zero()),
        Dinv(model.bodies(), Matrix6<S>::Zero()),
        u(model.bodies(), Vector6<S>::Zero()),
        c(model.bodies(), Motion<S>::Zero()),
        qdd(VectorX<S>::Zero(model.nv())),
        tau_passive(VectorX<S>::Zero(model.nv())) {}

  // kinematics, one entry per body (size model.bodies())
  std::vector<Transform<S>> X_J;      // joint transform X_J(q), predecessor → body (forwardKinematics)
  std::vector<Transform<S>> X_up;     // X_J X_T, parent → body (the paper's ⁱ⁻¹ᵢX)
  std::vector<Transform<S>> X_world;  // world → body; rotationMatrix()/position() give the body's pose
  std::vector<Motion<S>> V;           // body twist Vᵢ = X_up Vλ + Φᵢ q̇ᵢ (Eq. 8)
  std::vector<Motion<S>> a;           // velocity-product acceleration aᵢ = X_up aλ + Vᵢ × Φᵢ q̇ᵢ (q̈ = 0)
  std::vector<Motion<S>> A;           // body acceleration V̇ᵢ = X_up V̇λ + Φᵢ q̈ᵢ + Vᵢ × Φᵢ q̇ᵢ

  // frames (size model.frames())
  std::vector<Transform<S>> X_world_frame;  // world → frame

  // Jacobians
  Matrix6X<S> J;      // 6 × nv, one frame's Jacobian [Jb Jq] (base columns first)
  MatrixX<S> J_ee;    // 6m × nv, the end-effectors' Jacobians stacked in model.endEffectors() order (Eq. 14)
  VectorX<S> V_ee;    // 6m, the end-effectors' twists Ve = Jb Vb + Jq q̇
  VectorX<S> drift_ee;  // 6m, the end-effectors' J̇ q̇

  // dynamics (per body unless said otherwise)
  std::vector<Motion<S>> A_g;     // accelerations offset by the world's −g (Featherstone's a₀ = −g), RNEA and ABA
  std::vector<Force<S>> f;        // joint interaction wrench fᵢ carried by joint i (RNEA, Eq. 19), body coords
  std::vector<Vector6<S>> reaction;  // Φᶜᵢ^T fᵢ, first 6 − nvᵢ entries: the joint's constraint wrench
  VectorX<S> tau;                 // nv, RNEA's generalized forces (base wrench first)
  std::vector<RigidInertia<S>> Ic;  // composite inertia of the subtree of i, base coordinates about the base origin
                                    // (CRBA; Ic[0] is Mp for a 6-DoF base)
  std::vector<Transform<S>> X_base;  // base → body (CRBA)
  Matrix6X<S> S_base;             // 6 × nv, each DoF's free mode in base coordinates (CRBA)
  Matrix6X<S> F_base;             // 6 × nv, Icᵢ times S_base's column for each DoF of joint i (CRBA)
  MatrixX<S> M;                   // nv × nv generalized inertia (CRBA), both triangles
  std::vector<Matrix6<S>> Ia;     // articulated-body inertias (ABA)
  std::vector<Force<S>> pA;       // articulated-body bias forces (ABA)
  std::vector<Matrix6<S>> U;      // Ia Φ, first nvᵢ columns (ABA)
  std::vector<Matrix6<S>> Dinv;   // (Φ^T Ia Φ)^{-1}, top-left nvᵢ × nvᵢ (ABA)
  std::vector<Vector6<S>> u;      // τᵢ − Φ^T pA, first nvᵢ entries (ABA)
  std::vector<Motion<S>> c;       // velocity-product accelerations Vᵢ × Φᵢ q̇ᵢ (ABA)
  VectorX<S> qdd;                 // nv, ABA's accelerations (base acceleration first)
  VectorX<S> tau_passive;         // nv, the passive force laws' generalized forces

  // energy and momentum
  S kinetic_energy = S(0), potential_energy = S(0);
  Force<S> momentum_world = Force<S>::Zero();  // total spatial momentum, world coordinates about the world origin

  // centre of mass (world)
  Vector3<S> com = Vector3<S>::Zero();
  S mass = S(0);

  /// Memory held: the struct and every buffer it owns (capacities, not sizes).
  std::size_t bytes() const {
    auto vec = [](const auto& x) { return x.capacity() * sizeof(typename std::decay_t<decltype(x)>::value_type); };
    auto mat = [](const auto& x) { return static_cast<std::size_t>(x.size()) * sizeof(S); };
    return sizeof(*this) + vec(X_J) + vec(X_up) + vec(X_world) + vec(V) + vec(a) + vec(A) + vec(X_world_frame) +
           mat(J) + mat(J_ee) + mat(V_ee) + mat(drift_ee) + vec(A_g) + vec(f) + vec(reaction) + mat(tau) + vec(Ic) + vec(X_base) + mat(S_base) + mat(F_base) +
           mat(M) + vec(Ia) + vec(pA) + vec(U) + vec(Dinv) + vec(u) + vec(c) + mat(qdd) + mat(tau_passive);
  }
};

}  // namespace unidyn
