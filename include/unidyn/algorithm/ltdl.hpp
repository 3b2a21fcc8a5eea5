#pragma once
/// The generalized inertia's tree-sparse factor M = L^T D L (Featherstone's LTDL, RBDA §6.5), its solves, and
/// forward dynamics through it (crba, nonLinearEffects, factor, solve). L is unit lower triangular with L(k, j) ≠ 0
/// only for j on k's λ-path (the DoFs of k's ancestor joints, Model::dofParent): exactly M's nonzeros below the
/// diagonal, so the factor has no fill-in and visits nothing else; it costs Σ_k |path(k)|² / 2 multiply-adds, the
/// solves Σ_k |path(k)| each, against (6 + d)³ / 6 and (6 + d)² for a dense Cholesky. In depth-first order a λ-path
/// is a few runs of consecutive DoFs (a run ends where a joint is not its parent's first child with DoFs), and
/// LD is row-major, so every inner loop is a contiguous sweep over a run. No heap allocation.

#include <string>

#include "unidyn/algorithm/crba.hpp"
#include "unidyn/algorithm/rnea.hpp"

namespace unidyn {

namespace detail {

template <typename S>
void ltdlCheckData(const Model<S>& model, const Data<S>& data, const char* who) {
  const Index nv = model.nv();
  if (data.M.rows() != nv || data.M.cols() != nv || data.LD.rows() != nv || data.LD.cols() != nv ||
      static_cast<Index>(data.run_start.size()) != nv || data.qdd_crba.size() != nv)
    throw ModelError(std::string("unidyn: ") + who + ": the Data was made for another model (M is " +
                     std::to_string(data.M.rows()) + " x " + std::to_string(data.M.cols()) + ", LD " +
                     std::to_string(data.LD.rows()) + " x " + std::to_string(data.LD.cols()) + "; the model has nv = " +
                     std::to_string(nv) + ")");
}

template <typename X>
void ltdlCheckRhs(Index nv, const Eigen::MatrixBase<X>& x, const char* who) {
  if (x.rows() != nv)
    throw ModelError(std::string("unidyn: ") + who + ": the right-hand side has " + std::to_string(x.rows()) +
                     " rows, the model has nv = " + std::to_string(nv));
}

// x ← M⁻¹ x for one column: L^T y = x (leaves to root), y ← D⁻¹ y, L x = y (root to leaves)
template <typename S, typename Col>
void ltdlSolveColumn(const Model<S>& model, const Data<S>& data, Col& x) {
  const Index nv = model.nv();
  for (Index i = nv; i-- > 0;) {
    const S xi = x.coeff(i);
    const S* Li = data.LD.row(i).data();
    for (Index e = model.dofParent(i); e >= 0;) {
      const Index s = data.run_start[e];
      for (Index j = s; j <= e; ++j) x.coeffRef(j) -= Li[j] * xi;
      e = model.dofParent(s);
    }
  }
  for (Index i = 0; i < nv; ++i) x.coeffRef(i) /= data.LD(i, i);
  for (Index i = 0; i < nv; ++i) {
    const S* Li = data.LD.row(i).data();
    S acc = S(0);
    for (Index e = model.dofParent(i); e >= 0;) {
      const Index s = data.run_start[e];
      for (Index j = s; j <= e; ++j) acc += Li[j] * x.coeff(j);
      e = model.dofParent(s);
    }
    x.coeffRef(i) -= acc;
  }
}

}  // namespace detail

/// Factors data.M (as crba fills it; its upper triangle is read, a column of it being contiguous) into data.LD:
/// M = L^T D L, L strictly below LD's diagonal, D on it. Only the λ-path entries of LD are written. Throws
/// ModelError naming the DoF and its joint when a pivot D(k, k) is not > 0 (M not positive definite: e.g. a DoF
/// that moves no mass), and when the Data was made for another model.
template <typename S>
void ltdlFactor(const Model<S>& model, Data<S>& data) {
  detail::ltdlCheckData(model, data, "ltdlFactor");
  const Index nv = model.nv();
  for (Index k = 0; k < nv; ++k)
    data.run_start[k] = k > 0 && model.dofParent(k) == k - 1 ? data.run_start[k - 1] : k;
  // M's path entries of row k (= column k above the diagonal, contiguous) into LD's row k
  for (Index k = 0; k < nv; ++k) {
    S* Lk = data.LD.row(k).data();
    const S* Mk = data.M.col(k).data();
    Lk[k] = Mk[k];
    for (Index e = model.dofParent(k); e >= 0;) {
      const Index s = data.run_start[e];
      for (Index j = s; j <= e; ++j) Lk[j] = Mk[j];
      e = model.dofParent(s);
    }
  }
  // leaves to root: row k's pivot is final once the rows below it are eliminated; eliminating k is the rank-one
  // update H(i, j) −= H(k, i) H(k, j) / D(k) over the pairs j ≤ i on k's path (no fill-in: path(i) ⊂ path(k)),
  // then row k scaled by 1 / D(k)
  for (Index k = nv; k-- > 0;) {
    S* Lk = data.LD.row(k).data();
    const S d = Lk[k];
    if (!(d > S(0))) {
      const Index jt = model.jointOfDof(k);
      throw ModelError("unidyn: ltdlFactor: the generalized inertia is not positive definite: pivot D = " +
                       std::to_string(detail::valueAsDouble(d)) + " at DoF " + std::to_string(k) + " (DoF " +
                       std::to_string(k - model.vIndex(jt)) + " of joint '" + model.jointName(jt) + "')");
    }
    const S dinv = S(1) / d;
    for (Index e = model.dofParent(k); e >= 0;) {
      const Index s = data.run_start[e];
      for (Index i = e; i >= s; --i) {  // the run's rows, within the run: a triangle
        const S a = Lk[i] * dinv;
        S* Li = data.LD.row(i).data();
        for (Index j = s; j <= i; ++j) Li[j] -= a * Lk[j];
      }
      for (Index e2 = model.dofParent(s); e2 >= 0;) {  // and against each run nearer the root: a full block
        const Index s2 = data.run_start[e2];
        for (Index i = e; i >= s; --i) {
          const S a = Lk[i] * dinv;
          S* Li = data.LD.row(i).data();
          for (Index j = s2; j <= e2; ++j) Li[j] -= a * Lk[j];
        }
        e2 = model.dofParent(s2);
      }
      e = model.dofParent(s);
    }
    for (Index e = model.dofParent(k); e >= 0;) {
      const Index s = data.run_start[e];
      for (Index j = s; j <= e; ++j) Lk[j] *= dinv;
      e = model.dofParent(s);
    }
  }
}

/// x ← M⁻¹ x by the factor of the last ltdlFactor call; x: a vector of nv entries, or nv × m (each column solved:
/// M⁻¹ times a block). Throws ModelError when x or the Data does not fit the model.
template <typename S, typename X>
void ltdlSolveInPlace(const Model<S>& model, const Data<S>& data, const Eigen::MatrixBase<X>& x_) {
  auto& x = const_cast<Eigen::MatrixBase<X>&>(x_);
  detail::ltdlCheckData(model, data, "ltdlSolveInPlace");
  detail::ltdlCheckRhs(model.nv(), x, "ltdlSolveInPlace");
  for (Index c = 0; c < x.cols(); ++c) {
    auto col = x.col(c);
    detail::ltdlSolveColumn(model, data, col);
  }
}

/// q̈ = M⁻¹ (τ − C q̇ − g + Σ Jᵢ^T fext,ᵢ) through M: crba, rnea at q̈ = 0 (C q̇ + g − Σ Jᵢ^T fext,ᵢ), ltdlFactor and
/// ltdlSolveInPlace, into data.qdd_crba. The contract is aba's, so the two are interchangeable in every base mode: τ
/// holds every generalized force, the base wrench fb first (a free-flying base's thrust, a flexible base's spring
/// force are the caller's, as data.tau_passive from passiveForces); the base acceleration comes first. Also fills
/// what crba and rnea fill (data.M, data.tau = C q̇ + g − Σ Jᵢ^T fext,ᵢ) and data.LD. q: nq; v, tau: nv; fext: null
/// or one wrench per body.
template <typename S, typename Q, typename V, typename T>
const VectorX<S>& forwardDynamicsCrba(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q,
                                      const Eigen::MatrixBase<V>& v, const Eigen::MatrixBase<T>& tau,
                                      const std::vector<Force<S>>* fext = nullptr) {
  detail::ltdlCheckData(model, data, "forwardDynamicsCrba");
  if (q.size() != model.nq() || v.size() != model.nv() || tau.size() != model.nv())
    throw ModelError("unidyn: forwardDynamicsCrba: q, v, tau have " + std::to_string(q.size()) + ", " +
                     std::to_string(v.size()) + ", " + std::to_string(tau.size()) + " entries, the model needs nq = " +
                     std::to_string(model.nq()) + ", nv = " + std::to_string(model.nv()));
  if (fext && static_cast<Index>(fext->size()) != model.bodies())
    throw ModelError("unidyn: forwardDynamicsCrba: " + std::to_string(fext->size()) +
                     " external wrenches, the model has " + std::to_string(model.bodies()) + " bodies");
  crba(model, data, q);
  rnea(model, data, q, v, VectorX<S>::Zero(model.nv()), fext);
  ltdlFactor(model, data);
  data.qdd_crba = tau - data.tau;
  ltdlSolveInPlace(model, data, data.qdd_crba);
  return data.qdd_crba;
}

}  // namespace unidyn
