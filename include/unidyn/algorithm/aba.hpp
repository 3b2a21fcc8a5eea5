#pragma once
/// Forward dynamics by the articulated-body algorithm, floating base included (no mass matrix is formed):
/// q̈ from τ, with the base's acceleration first (for a 6-DoF base, V̇b as the derivative of the body-frame twist,
/// the paper's V̇b). τ holds every generalized force, the base wrench fb first; add data.tau_passive from
/// passiveForces for the passive laws. O(n), no heap allocation.

#include "unidyn/algorithm/rnea.hpp"

namespace unidyn {

namespace detail {
// out = A^{-1} for a symmetric positive definite 6 × 6 A (a free joint's D = Iᴬ), by L D L^T in plain loops:
// Eigen's LLT solve against the identity goes through its general triangular-solve kernels, several times
// slower at this size.
template <typename S>
void spdInverse6(const Matrix6<S>& A, Matrix6<S>& out) {
  S L[6][6] = {}, D[6];
  for (int j = 0; j < 6; ++j) {
    S dj = A(j, j);
    for (int k = 0; k < j; ++k) dj -= L[j][k] * L[j][k] * D[k];
    D[j] = dj;
    for (int i = j + 1; i < 6; ++i) {
      S lij = A(i, j);
      for (int k = 0; k < j; ++k) lij -= L[i][k] * L[j][k] * D[k];
      L[i][j] = lij / dj;
    }
  }
  // A^{-1} = L^{-T} D^{-1} L^{-1}: column c of L^{-1} by forward substitution, then back substitution
  for (int c = 0; c < 6; ++c) {
    S y[6];
    for (int i = 0; i < 6; ++i) {
      S yi = i == c ? S(1) : S(0);
      for (int k = c; k < i; ++k) yi -= L[i][k] * y[k];
      y[i] = yi;
    }
    for (int i = 0; i < 6; ++i) y[i] /= D[i];
    for (int i = 5; i >= 0; --i) {
      S xi = y[i];
      for (int k = i + 1; k < 6; ++k) xi -= L[k][i] * out(k, c);
      out(i, c) = xi;
    }
  }
}

// pa += Ia c + extra, written by three-wide halves (as the transforms that read pa next)
template <typename S>
void addArticulatedBias(const Matrix6<S>& Ia, const Motion<S>& c, const Vector6<S>& extra, Force<S>& pa) {
  const Vector3<S> w = c.angular(), v = c.linear();
  pa.angular() += Ia.template topLeftCorner<3, 3>() * w + Ia.template topRightCorner<3, 3>() * v +
                  extra.template head<3>();
  pa.linear() += Ia.template bottomLeftCorner<3, 3>() * w + Ia.template bottomRightCorner<3, 3>() * v +
                 extra.template tail<3>();
}
}  // namespace detail

/// q̈ = M^{-1} (τ − C q̇ − g + Σ Jᵢ^T fext,ᵢ) into data.qdd. q: nq; v, tau: nv; fext: null or one wrench per body.
template <typename S, typename Q, typename V, typename T>
const VectorX<S>& aba(const Model<S>& model, Data<S>& data, const Eigen::MatrixBase<Q>& q, const Eigen::MatrixBase<V>& v,
                      const Eigen::MatrixBase<T>& tau, const std::vector<Force<S>>* fext = nullptr) {
  // base to tip: placements, twists, velocity-product accelerations, rigid-body inertias and bias forces
  detail::linkTransforms(model, data, q);
  // a root without DoFs (a fixed base) never moves under its children's forces: what they would pass on to it, Iᵃ
  // and pᵃ, is never read, so their step ends at their own U, D and u (a sixth of a 6-DoF arm's backward pass)
  const bool fixed_root = model.bodies() > 0 && model.joint(0).nv == 0;
  for (Index i = 0; i < model.bodies(); ++i) {
    const Motion<S> vJ = detail::velocityStep(model, data, i, v);
    data.c[i] = model.parent(i) < 0 ? Motion<S>::Zero() : data.V[i].cross(vJ);
    if (i == 0 && fixed_root) continue;
    const RigidInertia<S>& I = model.inertia(i);
    I.toMatrixInto(data.IA[i]);
    data.pA[i] = biasForce(I, data.V[i]);
    if (fext) data.pA[i] -= (*fext)[i];
  }
  // tip to base: articulated inertias Iᴬ and bias forces pᴬ (RBDA Table 7.1)
  for (Index i = model.bodies(); i-- > 0;) {
    const Joint<S>& j = model.joint(i);
    const int d = j.nv;
    const Index p = model.parent(i);
    const bool passes_on = p > 0 || (p == 0 && !fixed_root);  // does the parent read this body's Iᵃ and pᵃ?
    if (d == 0 && !passes_on) continue;  // a fixed root (its Iᴬ and pᴬ were not even formed), or a body welded to it
    const Matrix6<S>& IA = data.IA[i];
    Matrix6<S> Ia = IA;  // RBDA's Iᵃ: IA less what the joint's free modes take, carried to the parent
    Force<S> pa = data.pA[i];
    if (d == 1) {
      // the common case: a one-DoF joint, scalar D; Φ = ±e_k (an aligned axis) selects a column of Iᴬ
      Vector6<S> U;
      S D, sp;
      if (j.mode_index >= 0) {
        U = j.axis_sign * IA.col(j.mode_index);
        D = IA(j.mode_index, j.mode_index);
        sp = j.axis_sign * data.pA[i].data[j.mode_index];
      } else {
        const Vector6<S> s = j.Phi.col(0);
        U.noalias() = IA * s;
        D = s.dot(U);
        sp = s.dot(data.pA[i].data);
      }
      const S Dinv = S(1) / D;
      const S u = tau[model.vIndex(i)] - sp;
      data.U[i].col(0) = U;
      data.Dinv[i](0, 0) = Dinv;
      data.u[i][0] = u;
      if (!passes_on) continue;
      Ia -= (Dinv * U) * U.transpose();
      detail::addArticulatedBias(Ia, data.c[i], Vector6<S>(U * (Dinv * u)), pa);
    } else if (d == 6) {
      // a free joint (Φ = 1, the usual root): U = D = Iᴬ, u = τ − pᴬ; it passes no inertia on (Iᵃ = Iᴬ − Iᴬ Iᴬ⁻¹ Iᴬ
      // = 0, exactly) and pᵃ = pᴬ + U D⁻¹ u = τ: the parent feels the joint's own force
      const Index iv = model.vIndex(i);
      data.U[i] = IA;
      detail::spdInverse6(IA, data.Dinv[i]);
      data.u[i] = tau.template segment<6>(iv) - data.pA[i].data;
      if (!passes_on) continue;
      data.pA[p] += data.X_up[i].applyTranspose(Force<S>(Vector6<S>(tau.template segment<6>(iv))));
      continue;
    } else if (d > 0) {
      const auto Phi = j.Phi.leftCols(d);
      data.U[i].leftCols(d) = IA * Phi;
      const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> D = Phi.transpose() * data.U[i].leftCols(d);
      data.Dinv[i].topLeftCorner(d, d) = D.llt().solve(Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>::Identity(d, d));
      jointProject(j, data.pA[i].data, data.u[i].head(d));
      data.u[i].head(d) = tau.segment(model.vIndex(i), d) - data.u[i].head(d);
      if (!passes_on) continue;
      const auto U = data.U[i].leftCols(d);
      const auto Dinv = data.Dinv[i].topLeftCorner(d, d);
      Ia.noalias() -= U * (Dinv * U.transpose());
      pa.data += Ia * data.c[i].data + U * (Dinv * data.u[i].head(d));
    } else {
      if (!passes_on) continue;
      pa.data += Ia * data.c[i].data;
    }
    addTransformedInertiaBack(data.X_up[i], Ia, data.IA[p]);
    data.pA[p] += data.X_up[i].applyTranspose(pa);
  }
  // base to tip: accelerations (offset by the world's −g)
  const Motion<S> a_world = detail::gravityAcceleration(model);
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<S>& j = model.joint(i);
    const int d = j.nv;
    const Index p = model.parent(i);
    const Motion<S> a = data.X_up[i].apply(p < 0 ? a_world : data.A_g[p]) + data.c[i];
    const Index iv = model.vIndex(i);
    if (d == 1) {
      const auto Ui = data.U[i].col(0);
      const S Ua = Ui.template head<3>().dot(a.angular()) + Ui.template tail<3>().dot(a.linear());
      const S qdd = data.Dinv[i](0, 0) * (data.u[i][0] - Ua);
      data.qdd[iv] = qdd;
      data.A_g[i] = a;
      if (j.mode_index >= 0) data.A_g[i].data[j.mode_index] += j.axis_sign * qdd;
      else data.A_g[i].data += j.Phi.col(0) * qdd;
    } else if (d == 6) {
      auto qdd = data.qdd.template segment<6>(iv);
      qdd.noalias() = data.Dinv[i] * (data.u[i] - data.U[i].transpose() * a.data);
      data.A_g[i] = a + Motion<S>(Vector6<S>(qdd));
    } else if (d > 0) {
      data.qdd.segment(iv, d).noalias() =
          data.Dinv[i].topLeftCorner(d, d) * (data.u[i].head(d) - data.U[i].leftCols(d).transpose() * a.data);
      data.A_g[i] = a + jointMotion(j, data.qdd.segment(iv, d));
    } else {
      data.A_g[i] = a;
    }
  }
  return data.qdd;
}

}  // namespace unidyn
