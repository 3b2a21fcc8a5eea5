#pragma once
/// Kinetic and potential energy (gravity; the springs of the spring–damper laws), the total spatial momentum (world,
/// and about the base) and the centroidal momentum. Call forwardKinematics(q, v) first. O(n), no heap allocation.

#include "unidyn/algorithm/kinematics.hpp"
#include "unidyn/model/configuration.hpp"

namespace unidyn {

/// T = ½ Σ Vᵢ · Mᵢ Vᵢ into data.kinetic_energy.
template <typename S>
S kineticEnergy(const Model<S>& model, Data<S>& data) {
  S T = S(0);
  for (Index i = 0; i < model.bodies(); ++i) T += (model.inertia(i) * data.V[i]).dot(data.V[i]);
  return data.kinetic_energy = T / S(2);
}

/// Gravity's potential U = −Σ mᵢ g · cᵢ (world COM of each body) into data.potential_energy (zero at the world
/// origin). The springs' part needs q: springPotentialEnergy, or potentialEnergy(model, data, q) for both.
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

/// The springs' potential U = ½ Σ K (q ⊖ q₀)² over the spring–damper DoFs, plus ½ Δxbᵀ Kb Δxb of a flexible base
/// (Δxb = log(X_rest⁻¹ X_base)): the potential whose negative gradient is the spring part of passiveForces (exactly so
/// unless a multi-DoF joint mixes spring–damper and other laws). Zero without springs. q: nq; needs no kinematics.
/// The log chart is cut where a rotation error reaches π: there a free joint's or the base's U jumps (the translation
/// part of log flips), so those springs conserve energy only while their rotation errors stay below π.
template <typename S, typename Q>
S springPotentialEnergy(const Model<S>& model, const Eigen::MatrixBase<Q>& q) {
  S U = S(0);
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    if (j.nv == 0) continue;
    const Index iq = model.qIndex(i), iv = model.vIndex(i);
    bool spring = false;
    for (int k = 0; k < j.nv; ++k) spring = spring || model.forceLaw(iv + k) == ForceLaw::SpringDamper;
    if (!spring) continue;
    Vector6<S> dq = Vector6<S>::Zero();
    jointDifference(j, model.restConfiguration().segment(iq, j.nq), q.segment(iq, j.nq), dq.head(j.nv));
    if (i == 0 && model.baseMode() == BaseMode::Flexible) {
      U += dq.dot(model.baseStiffness() * dq) / S(2);
      continue;
    }
    for (int k = 0; k < 6; ++k)  // (bound 6, not j.nv: GCC's -Warray-bounds cannot see nv ≤ 6)
      if (k < j.nv && model.forceLaw(iv + k) == ForceLaw::SpringDamper) U += model.stiffness()[iv + k] * dq[k] * dq[k] / S(2);
  }
  return U;
}

/// Gravity's and the springs' potential together (potentialEnergy + springPotentialEnergy) into
/// data.potential_energy; call forwardKinematics(q) first. q: nq.
template <typename S, typename Q>
S potentialEnergy(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q) {
  const S U = potentialEnergy(model, data) + springPotentialEnergy(model, q);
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
