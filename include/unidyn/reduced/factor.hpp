#pragma once
/// The factor kernels of the reduced operators: small dense steps written out by hand because the passive block Mp
/// is small (6 × 6 for a free base) while the active side runs to a few hundred DoFs, a shape at which a library
/// factorisation or a blocked product spends more on dispatch and packing than on arithmetic. They take plain
/// matrices, not a workspace. No heap allocation; any scalar.
///
///   freeBaseFactor       a 6-DoF base's Mp = [I h̃; h̃^T m 1] factored through its centre of mass (one 3 × 3 Cholesky)
///   choleskyWithInverse  Mp = L L^T and L^{-1}, for any passive set
///   schurFactors         Yt = (L^{-1} Map)^T and JD^T = (Mp^{-1} Map)^T from L^{-1} and Map^T
///   negativeGramLower    M's lower triangle = −Yt Yt^T, Eq. 28's dense part −Map^T Mp^{-1} Map
///   negativeGramColumn   one column of −Yt Yt^T from a given row (a free base's six columns of Yt)

#include <cmath>

#include "unidyn/spatial/types.hpp"

namespace unidyn {

/// The factor of a 6-DoF base's Mp, the whole system's rigid inertia at the base origin, through its centre of mass
/// c = h / m: Mp = [1 c̃; 0 1] diag(I_c, m 1) [1 0; c̃^T 1], I_c = I + h̃ h̃ / m (the rotational inertia about c), so
/// Mp^{-1} = G^T G with G = [L_c^{-1}  −L_c^{-1} c̃; 0  m^{-1/2} 1] and L_c L_c^T = I_c. A 3 × 3 factor instead of
/// a 6 × 6 one; freeBaseFactor forms it.
template <typename S>
struct FreeBaseFactor {
  Matrix3<S> Lc_inv = Matrix3<S>::Zero();  // L_c^{-1}, 3 × 3 lower
  Vector3<S> c = Vector3<S>::Zero();       // centre of mass c = h / m, base coordinates
  S inv_m = S(0), inv_sqrt_m = S(0);       // 1 / m, m^{-1/2}

  /// y = G [n; f] (a row of Yt: y·y' = [n; f]^T Mp^{-1} [n'; f']) and x = Mp^{-1} [n; f] = G^T y.
  void apply(const Vector3<S>& n, const Vector3<S>& f, Vector3<S>& y1, Vector3<S>& y2, Vector3<S>& x1,
             Vector3<S>& x2) const {
    y1 = Lc_inv * (n - c.cross(f));
    y2 = inv_sqrt_m * f;
    x1 = Lc_inv.transpose() * y1;
    x2 = inv_m * f + c.cross(x1);
  }
  /// x = Mp^{-1} [n; f] alone.
  void solve(const Vector3<S>& n, const Vector3<S>& f, Vector3<S>& x1, Vector3<S>& x2) const {
    x1 = Lc_inv.transpose() * (Lc_inv * (n - c.cross(f)));
    x2 = inv_m * f + c.cross(x1);
  }
};

/// The FreeBaseFactor of the rigid inertia (I, h, m) about the base origin, angular first. Returns −1, or the first
/// pivot that is not positive (0–2: I_c's, relative to I_c's trace, so that a system with no inertia about some line
/// through its centre of mass, e.g. collinear point masses, is caught whatever its diagonal; 3: the mass).
template <typename S>
Index freeBaseFactor(const Matrix3<S>& I, const Vector3<S>& h, S m, FreeBaseFactor<S>& F) {
  using std::sqrt;
  if (!(m > S(0))) return 3;
  F.inv_m = S(1) / m;
  F.inv_sqrt_m = sqrt(F.inv_m);
  F.c = F.inv_m * h;
  // I_c = I + h̃ h̃ / m, with h̃ h̃ = h h^T − |h|² 1; its Cholesky factor L and L^{-1}, written out
  Matrix3<S> Ic = I + F.inv_m * (h * h.transpose());
  Ic.diagonal().array() -= F.inv_m * h.squaredNorm();
  const S scale = Ic.trace();
  if (!(scale > S(0))) return 0;
  S L[3][3] = {};
  for (int j = 0; j < 3; ++j) {
    S d = Ic(j, j);
    for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
    if (!(d > S(1e-12) * scale)) return j;
    L[j][j] = sqrt(d);
    for (int i = j + 1; i < 3; ++i) {
      S sum = Ic(i, j);
      for (int k = 0; k < j; ++k) sum -= L[i][k] * L[j][k];
      L[i][j] = sum / L[j][j];
    }
  }
  Matrix3<S>& Li = F.Lc_inv;
  Li.setZero();
  for (int j = 0; j < 3; ++j) Li(j, j) = S(1) / L[j][j];
  Li(1, 0) = -L[1][0] * Li(0, 0) * Li(1, 1);
  Li(2, 1) = -L[2][1] * Li(1, 1) * Li(2, 2);
  Li(2, 0) = -(L[2][0] * Li(0, 0) + L[2][1] * Li(1, 0)) * Li(2, 2);
  return -1;
}
/// The same from Mp as a 6 × 6 matrix, angular first ([I h̃; h̃^T m 1], as RigidInertia::toMatrix).
template <typename S, typename Mat>
Index freeBaseFactor(const Eigen::MatrixBase<Mat>& Mp, FreeBaseFactor<S>& F) {
  const Matrix3<S> I = Mp.template topLeftCorner<3, 3>(), H = Mp.template topRightCorner<3, 3>();
  return freeBaseFactor(I, Vector3<S>(H(2, 1), H(0, 2), H(1, 0)), Mp(3, 3), F);
}

/// Mp = L L^T and Linv = L^{-1} (np × np, both lower; L and Linv sized by the caller), by hand. Returns −1, or the
/// first pivot k that is not positive relative to Mp(k, k) (a passive DoF whose motion the others already produce
/// leaves a pivot at rounding level, not a negative one).
template <typename S>
Index choleskyWithInverse(const MatrixX<S>& Mp, MatrixX<S>& L, MatrixX<S>& Linv) {
  using std::sqrt;
  const Index n = Mp.rows();
  L.setZero();
  Linv.setZero();
  // column by column; Linv's diagonal holds 1 / L(j, j) from the start, so no step waits on a division but the pivots
  for (Index j = 0; j < n; ++j) {
    S d = Mp(j, j);
    for (Index k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > S(1e-12) * Mp(j, j))) return j;
    L(j, j) = sqrt(d);
    const S inv = Linv(j, j) = S(1) / L(j, j);
    for (Index i = j + 1; i < n; ++i) {
      S sum = Mp(i, j);
      for (Index k = 0; k < j; ++k) sum -= L(i, k) * L(j, k);
      L(i, j) = sum * inv;
    }
  }
  for (Index c = 0; c < n; ++c)
    for (Index r = c + 1; r < n; ++r) {
      S sum = S(0);
      for (Index k = c; k < r; ++k) sum += L(r, k) * Linv(k, c);
      Linv(r, c) = -sum * Linv(r, r);
    }
  return -1;
}

/// From Linv = L^{-1} (np × np) and Map^T (na × np): Yt = Map^T L^{-T} = (L^{-1} Map)^T and
/// JDt = Yt L^{-1} = (Mp^{-1} Map)^T = JD^T (both na × np). L is inverted once by substitution and every product
/// runs as axpys down contiguous columns of length na, which vectorise.
template <typename S>
void schurFactors(const MatrixX<S>& Linv, const MatrixX<S>& MapT, MatrixX<S>& Yt, MatrixX<S>& JDt) {
  const Index np = Linv.rows();
  for (Index r = 0; r < np; ++r) {  // Yt.col(r) = Σ_{k ≤ r} Linv(r, k) MapT.col(k)
    Yt.col(r) = Linv(r, 0) * MapT.col(0);
    for (Index k = 1; k <= r; ++k) Yt.col(r) += Linv(r, k) * MapT.col(k);
  }
  for (Index c = 0; c < np; ++c) {  // JDt.col(c) = Σ_{k ≥ c} Linv(k, c) Yt.col(k)
    JDt.col(c) = Linv(np - 1, c) * Yt.col(np - 1);
    for (Index k = np - 1; k-- > c;) JDt.col(c) += Linv(k, c) * Yt.col(k);
  }
}

/// Rows r0 … na − 1 of column c of M = −Yt Yt^T for np = 6 (a free base's six columns of Yt), into m: the column's
/// six entries of Yt stay in registers and each entry of M is stored once, rather than read and written by six
/// axpys. With r0 = 0 (the whole column, schurComplement's free-base path) the loop is contiguous and fully
/// vectorized: both triangles so cost less than the lower one (r0 = c: loops that start unaligned and end in
/// remainders) and the mirror's strided copy, 1.06 against 1.5 µs for na = 56, 145 against 176 ns for na = 14 (the
/// whole matrix, this VM).
template <typename S>
void negativeGramColumn(const MatrixX<S>& Yt, Index c, S* m, Index r0 = 0) {
  const Index na = Yt.rows();
  const S* Y0 = Yt.data();
  const S *Y1 = Y0 + na, *Y2 = Y1 + na, *Y3 = Y2 + na, *Y4 = Y3 + na, *Y5 = Y4 + na;
  const S y0 = Y0[c], y1 = Y1[c], y2 = Y2[c], y3 = Y3[c], y4 = Y4[c], y5 = Y5[c];
  for (Index r = r0; r < na; ++r) m[r] = -(Y0[r] * y0 + Y1[r] * y1 + Y2[r] * y2 + Y3[r] * y3 + Y4[r] * y4 + Y5[r] * y5);
}

/// M's lower triangle (diagonal included) = −Yt Yt^T = −Map^T Mp^{-1} Map, the dense part of Eq. 28's Schur
/// complement (Ma, sparse along the tree, is added by the caller). Yt: na × np, from schurFactors or
/// FreeBaseFactor::apply. Column by column; for np = 6 by negativeGramColumn.
template <typename S>
void negativeGramLower(const MatrixX<S>& Yt, MatrixX<S>& M) {
  const Index np = Yt.cols(), na = Yt.rows();
  if (np == 6) {
    for (Index c = 0; c < na; ++c) negativeGramColumn(Yt, c, M.col(c).data(), c);
    return;
  }
  for (Index c = 0; c < na; ++c) {
    auto Mc = M.col(c).tail(na - c);
    Mc.setZero();
    for (Index k = 0; k < np; ++k) Mc -= Yt(c, k) * Yt.col(k).tail(na - c);
  }
}

}  // namespace unidyn
