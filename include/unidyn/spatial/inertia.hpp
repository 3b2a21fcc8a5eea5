#pragma once
/// Spatial inertia of a rigid body about a frame origin, in that frame's coordinates (the paper's iMj):
///   M = [Ī + m c̃ c̃^T   m c̃ ; m c̃^T   m 1]
/// stored as mass m, first moment h = m c and rotational inertia about the origin I = Ī + m c̃ c̃^T.

#include "unidyn/spatial/transform.hpp"

namespace unidyn {

template <typename S>
struct RigidInertia {
  S mass = S(0);
  Vector3<S> h = Vector3<S>::Zero();  // first moment of mass, m c
  Matrix3<S> I = Matrix3<S>::Zero();  // rotational inertia about the frame origin

  RigidInertia() = default;
  RigidInertia(S m, const Vector3<S>& h_, const Matrix3<S>& I_) : mass(m), h(h_), I(I_) {}
  static RigidInertia Zero() { return RigidInertia(); }

  /// From mass, centre of mass c and rotational inertia about the COM (Ī, frame axes).
  static RigidInertia fromMassComInertia(S m, const Vector3<S>& c, const Matrix3<S>& I_com) {
    const Matrix3<S> cx = skew<S>(c);
    return RigidInertia(m, Vector3<S>(m * c), Matrix3<S>(I_com - m * cx * cx));
  }

  Vector3<S> com() const { return h / mass; }
  /// Rotational inertia about the centre of mass, Ī = I − m c̃ c̃^T.
  Matrix3<S> inertiaAboutCom() const {
    const Matrix3<S> hx = skew<S>(h);
    return I + hx * hx / mass;
  }

  /// M V: the momentum of the body moving with twist V.
  Force<S> operator*(const Motion<S>& V) const {
    const Vector3<S> w = V.angular(), v = V.linear();
    return Force<S>(Vector3<S>(I * w + h.cross(v)), Vector3<S>(mass * v - h.cross(w)));
  }

  RigidInertia operator+(const RigidInertia& o) const { return RigidInertia(mass + o.mass, h + o.h, I + o.I); }
  RigidInertia& operator+=(const RigidInertia& o) {
    mass += o.mass; h += o.h; I += o.I;
    return *this;
  }

  /// Expressed in B-coordinates about B's origin, for this inertia given in A: X* M X^{-1}.
  RigidInertia transformed(const Transform<S>& X_AB) const {
    // shift the origin to r (still A axes), then rotate into B axes
    const Vector3<S>& d = X_AB.r;
    const Matrix3<S> I_shift = shiftedRotationalInertia(I, h, mass, d);
    return RigidInertia(mass, Vector3<S>(X_AB.E * (h - mass * d)), Matrix3<S>(X_AB.E * I_shift * X_AB.E.transpose()));
  }
  /// Expressed in A-coordinates about A's origin, for this inertia given in B: X^T M X.
  RigidInertia transformedBack(const Transform<S>& X_AB) const {
    RigidInertia out;
    transformBackInto(X_AB, out);
    return out;
  }
  /// transformedBack into out (no temporaries: the inner loop of CRBA); out may be *this.
  /// Rotate (h' = E^T h, I' = E^T I E), then shift the origin from B's to A's, d = −r (parallel axes, as
  /// shiftedRotationalInertia with g = h' + m r / 2): I_A = I' − r g^T − g r^T + 2 (g·r) 1, h_A = h' + m r.
  /// Written out element by element: through Eigen's 3 × 3 expressions this costs over twice as much (three
  /// rows do not fill a vector register, and the symmetric result need only have its 6 entries computed).
  void transformBackInto(const Transform<S>& X_AB, RigidInertia& out) const {
    const Matrix3<S>& E = X_AB.E;
    const Vector3<S>& r = X_AB.r;
    const S m = mass;
    S a[3], T[3][3];  // a = E^T h; T = I E (I symmetric: its upper triangle only)
    for (int c = 0; c < 3; ++c) {
      a[c] = E(0, c) * h[0] + E(1, c) * h[1] + E(2, c) * h[2];
      T[0][c] = I(0, 0) * E(0, c) + I(0, 1) * E(1, c) + I(0, 2) * E(2, c);
      T[1][c] = I(0, 1) * E(0, c) + I(1, 1) * E(1, c) + I(1, 2) * E(2, c);
      T[2][c] = I(0, 2) * E(0, c) + I(1, 2) * E(1, c) + I(2, 2) * E(2, c);
    }
    const S hm = S(0.5) * m;
    const S g[3] = {a[0] + hm * r[0], a[1] + hm * r[1], a[2] + hm * r[2]};
    const S gr2 = S(2) * (g[0] * r[0] + g[1] * r[1] + g[2] * r[2]);
    out.mass = m;
    for (int c = 0; c < 3; ++c) {
      out.h[c] = a[c] + m * r[c];
      for (int k = 0; k <= c; ++k)  // (E^T T)(k, c), shifted
        out.I(k, c) = out.I(c, k) =
            E(0, k) * T[0][c] + E(1, k) * T[1][c] + E(2, k) * T[2][c] - r[k] * g[c] - g[k] * r[c] + (k == c ? gr2 : S(0));
    }
  }

  /// The rotational inertia about the point d (same axes) of a body with inertia I about the origin, first
  /// moment h and mass m: I + h̃ d̃ + d̃ h̃ − m d̃ d̃ (parallel axes). With ã b̃ = b a^T − (a·b) 1 and g = h − m d / 2
  /// it is the rank-two update I + d g^T + g d^T − 2 (g·d) 1.
  static Matrix3<S> shiftedRotationalInertia(const Matrix3<S>& I, const Vector3<S>& h, S m, const Vector3<S>& d) {
    const Vector3<S> g = h - (S(0.5) * m) * d;
    Matrix3<S> out = I + d * g.transpose() + g * d.transpose();
    out.diagonal().array() -= S(2) * g.dot(d);
    return out;
  }

  /// 6×6 form.
  Matrix6<S> toMatrix() const {
    Matrix6<S> M;
    toMatrixInto(M);
    return M;
  }
  /// 6×6 form into M (aba's Iᴬ starts from it for every body: no temporary).
  void toMatrixInto(Matrix6<S>& M) const {
    M.template topLeftCorner<3, 3>() = I;
    M.template bottomRightCorner<3, 3>().setZero();
    M.template bottomRightCorner<3, 3>().diagonal().setConstant(mass);
    // h̃ and h̃^T
    M(0, 3) = M(1, 4) = M(2, 5) = M(3, 0) = M(4, 1) = M(5, 2) = S(0);
    M(0, 4) = M(4, 0) = -h[2];
    M(0, 5) = M(5, 0) = h[1];
    M(1, 3) = M(3, 1) = h[2];
    M(1, 5) = M(5, 1) = -h[0];
    M(2, 3) = M(3, 2) = -h[1];
    M(2, 4) = M(4, 2) = h[0];
  }

  template <typename T>
  RigidInertia<T> cast() const { return RigidInertia<T>(T(mass), h.template cast<T>(), I.template cast<T>()); }
};

namespace detail {
/// addTransformedInertiaBack with I read through an accessor I(r, c), called only at rows 0-2 (every column) and at
/// rows 3-5, columns 3-5: aba passes Iᵃ as those 27 entries, never formed as a 6 × 6 matrix.
template <typename S, typename Get>
void addTransformedInertiaBackBy(const Transform<S>& X_AB, const Get& I, Matrix6<S>& out) {
  const Matrix3<S>& E = X_AB.E;
  const Vector3<S>& r = X_AB.r;
  S TA[3][3], TB[3][3], TC[3][3];
  for (int i = 0; i < 3; ++i)
    for (int c = 0; c < 3; ++c) {
      TA[i][c] = I(i, 0) * E(0, c) + I(i, 1) * E(1, c) + I(i, 2) * E(2, c);
      TB[i][c] = I(i, 3) * E(0, c) + I(i, 4) * E(1, c) + I(i, 5) * E(2, c);
      TC[i][c] = I(3 + i, 3) * E(0, c) + I(3 + i, 4) * E(1, c) + I(3 + i, 5) * E(2, c);
    }
  S Ap[3][3], Bp[3][3], Cp[3][3];
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c) {
      Bp[a][c] = E(0, a) * TB[0][c] + E(1, a) * TB[1][c] + E(2, a) * TB[2][c];
      if (c < a) continue;
      Ap[a][c] = Ap[c][a] = E(0, a) * TA[0][c] + E(1, a) * TA[1][c] + E(2, a) * TA[2][c];
      Cp[a][c] = Cp[c][a] = E(0, a) * TC[0][c] + E(1, a) * TC[1][c] + E(2, a) * TC[2][c];
    }
  // (r̃ M)_{ic} = r_{i1} M_{i2,c} − r_{i2} M_{i1,c}, with i1, i2 the two indices after i (cyclic)
  S Y[3][3];
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int c = 0; c < 3; ++c) Y[i][c] = Bp[i][c] + r[i1] * Cp[i2][c] - r[i2] * Cp[i1][c];
  }
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = i; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      // A' + r̃ B'^T + Y r̃^T
      const S tl = Ap[i][j] + r[i1] * Bp[j][i2] - r[i2] * Bp[j][i1] + Y[i][j2] * r[j1] - Y[i][j1] * r[j2];
      out(i, j) += tl;
      if (j != i) out(j, i) += tl;
    }
    for (int c = 0; c < 3; ++c) {
      out(i, 3 + c) += Y[i][c];
      out(3 + c, i) += Y[i][c];
      out(3 + i, 3 + c) += Cp[i][c];
    }
  }
}
}  // namespace detail

/// out += X^T I X for a general symmetric 6×6 inertia I given in B-coordinates (articulated inertias): the same
/// inertia in A-coordinates, accumulated (aba's I^A_λ += X_up^T I^a X_up), element by element. Per
/// 3 × 3 block it rotates (T = block E, then E^T T: the diagonal blocks' upper triangles only) and then shifts with
/// cross products, Y = B' + r̃ C' and A' + r̃ B'^T + Y r̃^T, about 190 multiply-adds against 300 for the block
/// products; I need only be symmetric in its diagonal blocks' use (both triangles of out are written).
template <typename S>
void addTransformedInertiaBack(const Transform<S>& X_AB, const Matrix6<S>& I, Matrix6<S>& out) {
  detail::addTransformedInertiaBackBy(X_AB, [&I](int r, int c) -> const S& { return I(r, c); }, out);
}

/// X^T I X (addTransformedInertiaBack into a zero matrix).
template <typename S>
Matrix6<S> transformInertiaBack(const Transform<S>& X_AB, const Matrix6<S>& I) {
  Matrix6<S> out = Matrix6<S>::Zero();
  addTransformedInertiaBack(X_AB, I, out);
  return out;
}

/// Bias force b = V ×* (M V) (the paper's (d/dt M) V).
template <typename S>
Force<S> biasForce(const RigidInertia<S>& M, const Motion<S>& V) {
  return V.crossForce(M * V);
}

}  // namespace unidyn
