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
    const Matrix3<S> hx = skew<S>(h);
    M.template topLeftCorner<3, 3>() = I;
    M.template topRightCorner<3, 3>() = hx;
    M.template bottomLeftCorner<3, 3>() = hx.transpose();
    M.template bottomRightCorner<3, 3>() = mass * Matrix3<S>::Identity();
    return M;
  }

  template <typename T>
  RigidInertia<T> cast() const { return RigidInertia<T>(T(mass), h.template cast<T>(), I.template cast<T>()); }
};

/// X^T I X for a general symmetric 6×6 inertia I given in B-coordinates (articulated inertias): the same inertia
/// in A-coordinates. Block form, with I = [A B; B^T C] and E, r of X_AB: rotate (A', B', C' = E^T · E), then
///   [A' − B' r̃ + r̃ B'^T − r̃ C' r̃,  B' + r̃ C';  ·,  C'].
template <typename S>
Matrix6<S> transformInertiaBack(const Transform<S>& X_AB, const Matrix6<S>& I) {
  const Matrix3<S> Et = X_AB.E.transpose();
  const Matrix3<S> A = Et * I.template topLeftCorner<3, 3>() * X_AB.E;
  const Matrix3<S> B = Et * I.template topRightCorner<3, 3>() * X_AB.E;
  const Matrix3<S> C = Et * I.template bottomRightCorner<3, 3>() * X_AB.E;
  const Matrix3<S> rx = skew<S>(X_AB.r);
  const Matrix3<S> rC = rx * C;
  const Matrix3<S> Br = B * rx;
  Matrix6<S> out;
  out.template topLeftCorner<3, 3>() = A - Br - Br.transpose() - rC * rx;
  out.template topRightCorner<3, 3>() = B + rC;
  out.template bottomLeftCorner<3, 3>() = (B + rC).transpose();
  out.template bottomRightCorner<3, 3>() = C;
  return out;
}

/// Bias force b = V ×* (M V) (the paper's (d/dt M) V).
template <typename S>
Force<S> biasForce(const RigidInertia<S>& M, const Motion<S>& V) {
  return V.crossForce(M * V);
}

}  // namespace unidyn
