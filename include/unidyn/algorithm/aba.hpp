#pragma once
/// Forward dynamics by the articulated-body algorithm, floating base included (no mass matrix is formed):
/// q̈ from τ, with the base's acceleration first (for a 6-DoF base, V̇b as the derivative of the body-frame twist,
/// the paper's V̇b). τ holds every generalized force, the base wrench fb first; add data.tau_passive from
/// passiveForces for the passive laws. O(n), no heap allocation.

#include "unidyn/algorithm/rnea.hpp"

namespace unidyn {

namespace detail {
// out's leading D × D block = the inverse of A's (symmetric positive definite, D ≤ 6): A = L Δ Lᵀ in plain loops
// with D divisions, then A^{-1} = Zᵀ Δ^{-1} Z with Z = L^{-1}, one triangle computed. D a template argument, so every
// loop has a constant bound and unrolls: Eigen's LLT solve against the identity goes through its general
// triangular-solve kernels, and a division per entry (as this did before) cost a free-floating robot with one arm a
// quarter of its ABA, as did the loops GCC left rolled (their bounds varied). No branch on a value, so a Packet4 of
// four states runs it as it is (Eigen's LLT tests its pivots).
template <int D, typename S>
void spdInverse(const Matrix6<S>& A, Matrix6<S>& out) {
  S L[6][6], Dg[6], Dr[6];
  UNIDYN_UNROLL
  for (int j = 0; j < D; ++j) {
    S dj = A(j, j);
    UNIDYN_UNROLL
    for (int k = 0; k < j; ++k) dj -= L[j][k] * L[j][k] * Dg[k];
    Dg[j] = dj;
    Dr[j] = S(1) / dj;
    UNIDYN_UNROLL
    for (int i = j + 1; i < D; ++i) {
      S lij = A(i, j);
      UNIDYN_UNROLL
      for (int k = 0; k < j; ++k) lij -= L[i][k] * L[j][k] * Dg[k];
      L[i][j] = lij * Dr[j];
    }
  }
  S Z[6][6];  // unit lower triangular: Z[i][c] = −Σ_{c ≤ k < i} L[i][k] Z[k][c]
  UNIDYN_UNROLL
  for (int c = 0; c < D; ++c) {
    Z[c][c] = S(1);
    UNIDYN_UNROLL
    for (int i = c + 1; i < D; ++i) {
      S z = -L[i][c];
      UNIDYN_UNROLL
      for (int k = c + 1; k < i; ++k) z -= L[i][k] * Z[k][c];
      Z[i][c] = z;
    }
  }
  UNIDYN_UNROLL
  for (int c = 0; c < D; ++c)
    UNIDYN_UNROLL
    for (int i = 0; i <= c; ++i) {
      S x = S(0);
      UNIDYN_UNROLL
      for (int k = c; k < D; ++k) x += Z[k][i] * Dr[k] * Z[k][c];
      out(i, c) = out(c, i) = x;
    }
}

// The same for a size known at run time (a spherical, planar or general joint's d = 2 … 6).
template <typename S>
void spdInverse(const Matrix6<S>& A, int d, Matrix6<S>& out) {
  switch (d) {
    case 1: return spdInverse<1>(A, out);
    case 2: return spdInverse<2>(A, out);
    case 3: return spdInverse<3>(A, out);
    case 4: return spdInverse<4>(A, out);
    case 5: return spdInverse<5>(A, out);
    default: return spdInverse<6>(A, out);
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
    const Joint<S>& j = model.joint(i);
    const Index p = model.parent(i), iv = model.vIndex(i);
    // the joint's twist and the bias force in line (as rnea): out of line, each came back through memory that the
    // next wide load waited on
    Motion<S> Vi;
    if (j.mode_index >= 0 && p >= 0) {
      // Φ = ±e_k: Φ q̇ adds to one entry, and c = Vᵢ × Φ q̇ is a cross product with a unit axis (as rnea)
      const S w = j.axis_sign * v[iv];
      Vi = data.X_up[i].apply(data.V[p]);
      Vi.data[static_cast<unsigned>(j.mode_index) % 6u] += w;
      Motion<S> c = Motion<S>::Zero();
      detail::addCrossUnitAxis(Vi, j.mode_index, w, c);
      data.c[i] = c;
    } else {
      Motion<S> vJ;
      if (j.nv == 1) vJ = Motion<S>(Vector6<S>(j.Phi.col(0) * v[iv]));
      else if (j.nv == 0) vJ = Motion<S>::Zero();
      else vJ = jointMotion(j, v.segment(iv, j.nv));
      Vi = p < 0 ? vJ : Motion<S>(data.X_up[i].apply(data.V[p]) + vJ);
      data.c[i] = p < 0 ? Motion<S>::Zero() : Vi.cross(vJ);
    }
    data.V[i] = Vi;
    if (i == 0 && fixed_root) continue;
    const RigidInertia<S>& I = model.inertia(i);
    I.toMatrixInto(data.IA[i]);
    data.pA[i] = Vi.crossForce(I * Vi);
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
    if (d == 1 && j.mode_index >= 0) {
      // the common case: a one-DoF joint whose Φ = ±e_k (an aligned axis) selects a column of Iᴬ, scalar D. Iᴬ is
      // read element by element only: the children have just added into it so, and a wide load of an entry still
      // in the store buffer waits for it to drain
      const int k = j.mode_index;
      const S sg = j.axis_sign;
      S U[6];
      for (int r = 0; r < 6; ++r) U[r] = sg * IA(r, k);
      const S Dinv = S(1) / IA(k, k);
      const S u = tau[model.vIndex(i)] - sg * data.pA[i].data[k];
      for (int r = 0; r < 6; ++r) data.U[i](r, 0) = U[r];
      data.Dinv[i](0, 0) = Dinv;
      data.u[i][0] = u;
      if (!passes_on) continue;
      // Iᵃ = Iᴬ − U D⁻¹ Uᵀ at the 27 entries the transform reads (rows 0-2, and rows 3-5 at columns 3-5)
      S W[6];
      for (int r = 0; r < 6; ++r) W[r] = Dinv * U[r];
      S Ia[6][6];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 6; ++c) Ia[r][c] = IA(r, c) - W[r] * U[c];
      for (int r = 3; r < 6; ++r)
        for (int c = 3; c < 6; ++c) Ia[r][c] = IA(r, c) - W[r] * U[c];
      // pᵃ = pᴬ + Iᵃ c + U D⁻¹ u, Iᵃ's lower-left block being its upper-right's transpose
      const S* cv = data.c[i].data.data();
      Force<S> pa = data.pA[i];
      for (int r = 0; r < 3; ++r) {
        S top = W[r] * u, bottom = W[3 + r] * u;
        for (int c = 0; c < 6; ++c) top += Ia[r][c] * cv[c];
        for (int c = 0; c < 3; ++c) bottom += Ia[c][3 + r] * cv[c] + Ia[3 + r][3 + c] * cv[3 + c];
        pa.data[r] += top;
        pa.data[3 + r] += bottom;
      }
      detail::addTransformedInertiaBackBy(data.X_up[i], [&Ia](int r, int c) -> const S& { return Ia[r][c]; }, data.IA[p]);
      data.pA[p] += data.X_up[i].applyTranspose(pa);
      continue;
    }
    Matrix6<S> Ia = IA;  // RBDA's Iᵃ: IA less what the joint's free modes take, carried to the parent
    Force<S> pa = data.pA[i];
    if (d == 1) {  // a one-DoF joint about a general axis
      const Vector6<S> s = j.Phi.col(0);
      Vector6<S> U;
      U.noalias() = IA * s;
      const S D = s.dot(U);
      const S sp = s.dot(data.pA[i].data);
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
      detail::spdInverse<6>(IA, data.Dinv[i]);
      data.u[i] = tau.template segment<6>(iv) - data.pA[i].data;
      if (!passes_on) continue;
      data.pA[p] += data.X_up[i].applyTranspose(Force<S>(Vector6<S>(tau.template segment<6>(iv))));
      continue;
    } else if (d > 0) {
      const auto Phi = j.Phi.leftCols(d);
      data.U[i].leftCols(d) = IA * Phi;
      Matrix6<S> D;
      D.topLeftCorner(d, d).noalias() = Phi.transpose() * data.U[i].leftCols(d);
      detail::spdInverse(D, d, data.Dinv[i]);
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
      // Φ q̈ added as a whole 6-vector, also for Φ = ±e_k (its zeros add nothing): the child's wide load of
      // this A_g then forwards from wide stores
      data.A_g[i].data = a.data + j.Phi.col(0) * qdd;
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
