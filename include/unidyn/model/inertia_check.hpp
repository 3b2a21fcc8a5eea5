#pragma once
/// Physical consistency of rigid-body inertias and the nearest consistent one: the rules behind the builder's
/// inertia checks and the loaders' inertia policy (io/urdf.hpp, LoadOptions::inertia).
///
/// A rigid body's inertia (m, c, Ī about the centre of mass) is physically consistent when m > 0 and the principal
/// moments l₁ ≤ l₂ ≤ l₃ of Ī obey the triangle inequality l₁ + l₂ ≥ l₃, which implies l ≥ 0 (the moments are sums of
/// second moments of a mass density: l₁ + l₂ − l₃ = 2 ∫ρ z² ≥ 0; Traversaro et al., IROS 2016); m = 0 only with no
/// inertia at all (a massless body). Every test is relative to the inertia's own scale s = tr I, I the rotational
/// inertia about the body frame's origin (= tr Ī + 2 m |c|²): the parallel-axis shifts that give Ī round at that
/// scale, so a violation smaller than validate::kInertiaTolerance · s is rounding (iCub's point masses, lumped fixed links)
/// and never reported.

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>
#include <vector>

#include "unidyn/model/configuration.hpp"
#include "unidyn/model/validate.hpp"

namespace unidyn {

/// What a loader does with a link whose inertia is not physically consistent, or with a joint that moves no inertia.
enum class InertiaPolicy {
  Keep,    ///< load it as written, with a warning per offending link (as Pinocchio does); massless joints: error
  Repair,  ///< the nearest consistent inertia instead (nearestConsistentInertia); massless joints: boundInertia
  Reject,  ///< error, naming the link
};

inline const char* toString(InertiaPolicy p) {
  return p == InertiaPolicy::Keep ? "keep" : p == InertiaPolicy::Repair ? "repair" : "reject";
}

/// Principal moments of Ī (ascending) and their axes (columns).
template <typename S>
Eigen::SelfAdjointEigenSolver<Matrix3<S>> principalMoments(const RigidInertia<S>& M) {
  const Matrix3<S> Ic = M.inertiaAboutCom();
  return Eigen::SelfAdjointEigenSolver<Matrix3<S>>(Matrix3<S>(S(0.5) * (Ic + Ic.transpose())));
}

/// What makes M (finite, m ≥ 0) physically inconsistent, "" if nothing; point masses, thin rods and massless bodies
/// (all zero) are consistent. The builder's rule too (validate.hpp).
template <typename S>
std::string inertiaViolation(const RigidInertia<S>& M) {
  return validate::inertiaViolation(M, /*degenerate=*/true);
}

namespace detail {
// The Euclidean projection of l onto the cone {x : x_i + x_j ≥ x_k for every permutation} (which implies x ≥ 0):
// the KKT point x = l + Σ_A λ_k a_k, λ ≥ 0, over the 8 active sets A of the three constraints a_k · x ≥ 0.
template <typename S>
Vector3<S> projectOntoTriangleCone(const Vector3<S>& l) {
  const Matrix3<S> a = (Matrix3<S>() << -1, 1, 1, 1, -1, 1, 1, 1, -1).finished();  // row k: a_k
  const S eps = S(1e-14) * (S(1) + l.cwiseAbs().sum());
  Vector3<S> best = Vector3<S>::Zero();  // the apex: always feasible
  S best_d = (best - l).squaredNorm();
  for (int set = 0; set < 8; ++set) {
    // the active constraints' rows, zero elsewhere; the inactive ones get an identity row in the Gram matrix, so
    // their λ is 0 (fixed size throughout: GCC 12 misreads Eigen's bounded dynamic sizes under AVX-512)
    Matrix3<S> A = Matrix3<S>::Zero();
    for (int k = 0; k < 3; ++k)
      if (set & (1 << k)) A.row(k) = a.row(k);
    Matrix3<S> G = A * A.transpose();
    for (int k = 0; k < 3; ++k)
      if (!(set & (1 << k))) G(k, k) = S(1);
    const Vector3<S> lambda = G.ldlt().solve(Vector3<S>(-A * l));
    const bool ok = lambda.minCoeff() >= -eps;
    const Vector3<S> x = l + A.transpose() * lambda;
    if (!ok || (a * x).minCoeff() < -eps) continue;
    const S d = (x - l).squaredNorm();
    if (d < best_d) best_d = d, best = x;
  }
  return best;
}
}  // namespace detail

/// The physically consistent inertia nearest to M: the same mass and centre of mass, Ī replaced by the symmetric
/// matrix nearest to it (Frobenius norm) whose principal moments obey the triangle inequality — the same principal
/// axes, the moments projected onto that cone (negative ones clamped to 0, l₁ + l₂ ≥ l₃ restored by the smallest
/// change; MuJoCo's balanceinertia instead sets all three to their mean). Mass 0: no inertia at all.
template <typename S>
RigidInertia<S> nearestConsistentInertia(const RigidInertia<S>& M) {
  if (!(M.mass > S(0))) return RigidInertia<S>::Zero();
  const auto es = principalMoments(M);
  const Vector3<S> l = detail::projectOntoTriangleCone<S>(es.eigenvalues());
  const Matrix3<S>& V = es.eigenvectors();
  return RigidInertia<S>::fromMassComInertia(M.mass, M.com(), Matrix3<S>(V * l.asDiagonal() * V.transpose()));
}

/// M with its mass at least `min_mass` and its principal moments at least `min_moment` (MuJoCo's boundmass and
/// boundinertia): a body a joint moves without inertia becomes a small regular one. A massless body gets the mass at
/// its origin.
template <typename S>
RigidInertia<S> boundInertia(const RigidInertia<S>& M, S min_mass, S min_moment) {
  using std::max;
  const Vector3<S> c = M.mass > S(0) ? Vector3<S>(M.com()) : Vector3<S>::Zero();
  const auto es = principalMoments(M.mass > S(0) ? M : RigidInertia<S>(S(1), Vector3<S>::Zero(), Matrix3<S>::Zero()));
  const Vector3<S> l = es.eigenvalues().cwiseMax(min_moment);
  const Matrix3<S>& V = es.eigenvectors();
  return RigidInertia<S>::fromMassComInertia(max(M.mass, min_mass), c, Matrix3<S>(V * l.asDiagonal() * V.transpose()));
}

/// The bodies (ascending) whose joint moves no inertia at configuration q: Φᵢ^T Iᶜᵢ Φᵢ not positive definite, Iᶜᵢ
/// the composite inertia of the subtree of i. Their dynamics are singular (ABA divides by it). One backward pass.
template <typename S>
std::vector<Index> jointsMovingNoInertia(const Model<S>& m, const VectorX<S>& q) {
  const Index N = m.bodies();
  std::vector<RigidInertia<S>> Ic;
  for (Index i = 0; i < N; ++i) Ic.push_back(m.inertia(i));
  for (Index i = N; i-- > 1;) {
    const Joint<S>& j = m.joint(i);
    Ic[m.parent(i)] += Ic[i].transformedBack(linkTransform(j, q.segment(m.qIndex(i), j.nq), m.jointPlacement(i)));
  }
  std::vector<Index> out;
  for (Index i = 0; i < N; ++i) {
    const Joint<S>& j = m.joint(i);
    if (j.nv == 0) continue;
    const MatrixX<S> Mjj = j.Phi.leftCols(j.nv).transpose() * Ic[i].toMatrix() * j.Phi.leftCols(j.nv);
    Eigen::SelfAdjointEigenSolver<MatrixX<S>> es(Mjj);
    if (!(es.eigenvalues().minCoeff() > S(1e-12) * (S(1) + Mjj.norm()))) out.push_back(i);
  }
  return out;
}

}  // namespace unidyn
