#pragma once
/// Cooperative manipulation: m grasping frames rigidly holding one object (paper sections 5.4, 7, Table I). One
/// include for include/unidyn/cooperative/:
///   cooperative/system.hpp            RigidObject, Grasp, CooperativeSystem (W, Mo, the internal-wrench basis)
///   cooperative/workspace.hpp         ClosedChainWorkspace, ClosedChainSettings, SingularGrasp
///   cooperative/grasp_inertia.hpp     graspInverseInertia (H by recursion), graspWrenchResponse
///   cooperative/forward_dynamics.hpp  closedChainForwardDynamics (Table I)
///   cooperative/constraints.hpp       graspErrors, largestGraspPoseMismatch, projectConfiguration, projectVelocity
///   cooperative/inverse_dynamics.hpp  cooperativeInverseDynamics (load distribution, internal wrench),
///                                     splitGraspWrenches
/// The dense KKT solve of the same system, the tests' reference, is reference/closed_chain.hpp.

#include "unidyn/cooperative/constraints.hpp"
#include "unidyn/cooperative/forward_dynamics.hpp"
#include "unidyn/cooperative/inverse_dynamics.hpp"
