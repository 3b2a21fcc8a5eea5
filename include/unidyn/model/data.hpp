#pragma once
/// Data: the workspace of every algorithm. Made once per model (this allocates); after that no
/// algorithm call allocates on the heap. Quantities are in body coordinates unless the name says world.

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
        drift_ee(VectorX<S>::Zero(6 * static_cast<Index>(model.endEffectors().size()))) {}

  // kinematics, one entry per body (size model.bodies())
  std::vector<Transform<S>> X_J;      // joint transform X_J(q), predecessor → body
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

  // centre of mass (world)
  Vector3<S> com = Vector3<S>::Zero();
  S mass = S(0);
};

}  // namespace unidyn
