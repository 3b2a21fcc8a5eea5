#pragma once
/// Kinetic and potential energy, the total spatial momentum (world, and about the base) and the centroidal
/// momentum. Call forwardKinematics(q, v) first. O(n), no heap allocation.

#include "unidyn/algorithm/kinematics.hpp"

namespace unidyn {

/// T = ½ Σ Vᵢ · Mᵢ Vᵢ into data.kinetic_energy.
template <typename S>
S kineticEnergy(const Model<S>& model, Data<S>& data) {
  S T = S(0);
  for (Index i = 0; i < model.bodies(); ++i) T += (model.inertia(i) * data.V[i]).dot(data.V[i]);
  return data.kinetic_energy = T / S(2);
}

/// U = −Σ mᵢ g · cᵢ (world COM of each body) into data.potential_energy (zero at the world origin).
template <typename S>
S potentialEnergy(const Model<S>& model, Data<S>& data) {
  S U = S(0);
  for (Index i = 0; i < model.bodies(); ++i) {
    const RigidInertia<S>& I = model.inertia(i);
    const Vector3<S> mc = I.mass * data.X_world[i].r + data.X_world[i].E.transpose() * I.h;
    U -= model.gravity().dot(mc);
  }
  return data.potential_energy = U;
}

/// Total spatial momentum Σ Xᵢ^T Mᵢ Vᵢ in world coordinates about the world origin (angular first), into
/// data.momentum_world.
template <typename S>
const Force<S>& spatialMomentum(const Model<S>& model, Data<S>& data) {
  Force<S> h = Force<S>::Zero();
  for (Index i = 0; i < model.bodies(); ++i) h += data.X_world[i].applyTranspose(model.inertia(i) * data.V[i]);
  return data.momentum_world = h;
}

/// The same momentum in base coordinates about the base origin: the paper's h = Mp Vb + Map q̇ (call
/// spatialMomentum first).
template <typename S>
Force<S> momentumAboutBase(const Data<S>& data) {
  return data.X_world[0].applyForce(data.momentum_world);
}

/// Centroidal momentum: about the centre of mass, world axes, [k_G; p] (call spatialMomentum and centerOfMass first).
template <typename S>
Force<S> centroidalMomentum(const Data<S>& data) {
  return Transform<S>::translation(data.com).applyForce(data.momentum_world);
}

}  // namespace unidyn
