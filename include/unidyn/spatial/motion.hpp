#pragma once
/// Spatial motion and force vectors, angular part first (the paper's and Featherstone's convention).
///   Motion V = [ω; v]: angular velocity, and the linear velocity of the point at the frame origin.
///   Force  f = [n; f]: moment about the frame origin, and force.

#include "unidyn/spatial/types.hpp"

namespace unidyn {

template <typename S> struct Force;

/// What motions and forces share: the six numbers, their halves and the linear-space arithmetic. Derived is
/// Motion<S> or Force<S>, so a sum of a motion and a force does not compile.
template <typename Derived, typename S>
struct SpatialVector {
  Vector6<S> data;  // [angular; linear]

  SpatialVector() = default;
  explicit SpatialVector(const Vector6<S>& d) : data(d) {}
  SpatialVector(const Vector3<S>& angular_part, const Vector3<S>& linear_part) {
    data.template head<3>() = angular_part;
    data.template tail<3>() = linear_part;
  }
  // copied by three-wide halves too (below)
  SpatialVector(const SpatialVector& o) { copyHalves(o); }
  SpatialVector& operator=(const SpatialVector& o) {
    copyHalves(o);
    return *this;
  }
  static Derived Zero() { return Derived(Vector6<S>::Zero()); }

  auto angular() { return data.template head<3>(); }
  auto angular() const { return data.template head<3>(); }
  auto linear() { return data.template tail<3>(); }
  auto linear() const { return data.template tail<3>(); }

  // Arithmetic by three-wide halves, as the products and cross products write them: a six-wide load of halves
  // just stored three-wide would stall store forwarding.
  Derived operator+(const Derived& o) const {
    return Derived(Vector3<S>(angular() + o.angular()), Vector3<S>(linear() + o.linear()));
  }
  Derived operator-(const Derived& o) const {
    return Derived(Vector3<S>(angular() - o.angular()), Vector3<S>(linear() - o.linear()));
  }
  Derived operator-() const { return Derived(Vector3<S>(-angular()), Vector3<S>(-linear())); }
  Derived operator*(S s) const { return Derived(Vector3<S>(angular() * s), Vector3<S>(linear() * s)); }
  Derived& operator+=(const Derived& o) {
    angular() += o.angular();
    linear() += o.linear();
    return static_cast<Derived&>(*this);
  }
  Derived& operator-=(const Derived& o) {
    angular() -= o.angular();
    linear() -= o.linear();
    return static_cast<Derived&>(*this);
  }

 private:
  void copyHalves(const SpatialVector& o) {
    data.template head<3>() = o.data.template head<3>();
    data.template tail<3>() = o.data.template tail<3>();
  }
};

template <typename S>
struct Motion : SpatialVector<Motion<S>, S> {  // [ω; v]
  using Base = SpatialVector<Motion<S>, S>;
  using Base::Base;
  using Base::angular;
  using Base::linear;

  /// Motion cross product, this × m (Featherstone's crm(this) m).
  Motion cross(const Motion& m) const {
    const Vector3<S> w = angular(), v = linear();
    return Motion(Vector3<S>(w.cross(m.angular())), Vector3<S>(w.cross(m.linear()) + v.cross(m.angular())));
  }
  /// Force cross product, this ×* f (Featherstone's crf(this) f = −crm(this)^T f).
  inline Force<S> crossForce(const Force<S>& f) const;

  template <typename T>
  Motion<T> cast() const { return Motion<T>(Vector6<T>(this->data.template cast<T>())); }

  /// 6×6 matrix of `this ×` (crm); for reference code and tests.
  Matrix6<S> crossMatrix() const {
    Matrix6<S> m = Matrix6<S>::Zero();
    m.template topLeftCorner<3, 3>() = skew<S>(angular());
    m.template bottomRightCorner<3, 3>() = skew<S>(angular());
    m.template bottomLeftCorner<3, 3>() = skew<S>(linear());
    return m;
  }
};

template <typename S>
struct Force : SpatialVector<Force<S>, S> {  // [n; f]
  using Base = SpatialVector<Force<S>, S>;
  using Base::Base;

  /// Power f · V (frame-independent).
  S dot(const Motion<S>& m) const { return this->data.dot(m.data); }

  template <typename T>
  Force<T> cast() const { return Force<T>(Vector6<T>(this->data.template cast<T>())); }
};

template <typename S>
inline Force<S> Motion<S>::crossForce(const Force<S>& f) const {
  const Vector3<S> w = angular(), v = linear();
  return Force<S>(Vector3<S>(w.cross(f.angular()) + v.cross(f.linear())), Vector3<S>(w.cross(f.linear())));
}

namespace detail {
/// out += V × (w e_k), the cross product with a unit axis: an aligned joint's Φ = ±e_k (k = mode_index: 0–2 an
/// angular axis, 3–5 a linear one) at the rate w (the sign folded in). Four products for a revolute joint, two for a
/// prismatic one, where V.cross() spends eighteen on the zeros. RNEA's and ABA's forward passes; in line, as they are.
template <typename S>
UNIDYN_INLINE void addCrossUnitAxis(const Motion<S>& V, int mode_index, const S& w, Motion<S>& out) {
  // x × e_e = x[e2] e_e1 − x[e1] e_e2; unsigned, so that the compiler sees every index in range
  const unsigned e = static_cast<unsigned>(mode_index) % 3u, e1 = (e + 1) % 3u, e2 = (e + 2) % 3u;
  if (mode_index < 3) {  // [ω; v] × [w e_e; 0] = [ω × w e_e; v × w e_e]
    out.data[e1] += w * V.data[e2];
    out.data[e2] -= w * V.data[e1];
    out.data[3 + e1] += w * V.data[3 + e2];
    out.data[3 + e2] -= w * V.data[3 + e1];
  } else {  // [ω; v] × [0; w e_e] = [0; ω × w e_e]
    out.data[3 + e1] += w * V.data[e2];
    out.data[3 + e2] -= w * V.data[e1];
  }
}
}  // namespace detail

}  // namespace unidyn
