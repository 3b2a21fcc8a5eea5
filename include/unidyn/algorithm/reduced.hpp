#pragma once
/// The unified model's reduced operators (paper Eqs. 26–28, 38, 41, 48; Appendix A): the Schur complement of the
/// generalized inertia onto the active coordinates, for any partition of the DoFs (model/partition.hpp). This header
/// only pulls in the floor that computes them, include/unidyn/reduced/, one header a stage (which include
/// algorithm/ and model/, never the reverse; this forwarding header is kept so existing includes still work).
///
/// With p the passive and a the active DoFs, the equations of motion of the whole system are
///   [Mp    Map] [v̇p]   [Cp]   [τp − Jp^T fe]
///   [Map^T Ma ] [q̈ ] + [Ca] = [T  − Ja^T fe]
/// (for the default partition of a 6-DoF base: v̇p = V̇b, τp = fb, Jp = Jb; notes section 3). Eliminating v̇p:
///   T̂ − J^T fe = M q̈ + C                                               (Eq. 28)
///   M = Ma − Map^T Mp^{-1} Map,  C = Ca − Map^T Mp^{-1} Cp,  T̂ = T − Map^T Mp^{-1} τp
///   JD = Mp^{-1} Map,  J = Ja − Jp JD                                   (Eqs. 38, 41)
///   v̇p = Mp^{-1}(τp − Jp^T fe − Cp) − JD q̈                              (Eq. 26; Eq. 37's printed sign is wrong)
///
/// The floor, in stage order (each header includes the ones before it):
///   reduced/factor.hpp             FreeBaseFactor, freeBaseFactor, choleskyWithInverse, schurFactors,
///                                  negativeGramLower
///   reduced/workspace.hpp          ReducedWorkspace (the buffers, grouped per stage) and ReducedStage (its bits)
///   reduced/blocks.hpp             position: disturbanceJacobian (Mp, Map, JD), schurComplement (Ma, M),
///                                  factorReducedInertia
///   reduced/jacobians.hpp          position: generalizedJacobians (J), reducedInertia (all of it), generalizedJacobian
///   reduced/dynamics.hpp           velocity: reducedBias (Cp, Ca, C), reducedOperators; reducedForwardDynamics,
///                                  reducedInverseDynamics, reducedPassiveForces
///   reduced/momentum.hpp           passiveVelocityFromMomentum, frameTwistsFromMomentum
///   reduced/operational_space.hpp  inverseReducedInertia, inverseGeneralizedInertia, operationalSpaceInverseInertia,
///                                  reactionNullSpace
///
///   ReducedWorkspace<double> ws(model, Partition<double>(model));   // once: every buffer
///   reducedOperators(model, data, ws, q, v);                        // position + velocity stages at (q, v)
///   reducedForwardDynamics(ws, T, tau_p, fe);                       // ws.qdd_a, ws.vdot_p
///   reducedInverseDynamics(ws, qdd_a, tau_p, fe);                   // ws.tau_a, ws.vdot_p
/// The composite-inertia pass runs once per q: schurComplement(q) then generalizedJacobians(q) run it once (the
/// workspace stamps the q and the Data it ran at). A call that needs a stage not computed at the current q throws
/// ModelError naming it (reducedBias at another q than the position stage's, a solve before reducedBias, ...).
/// Every buffer is in ReducedWorkspace; no call allocates on the heap. Cost O(n · depth + np² na + np na² + m na np).

#include "unidyn/reduced/dynamics.hpp"
#include "unidyn/reduced/momentum.hpp"
#include "unidyn/reduced/operational_space.hpp"
