#pragma once
/// Spatial motion and force vectors, angular part first (the paper's and Featherstone's convention).
///   Motion V = [ω; v]: angular velocity, and the linear velocity of the point at the frame origin.
///   Force  f = [n; f]: moment about the frame origin, and force.

#include "unidyn/spatial/types.hpp"

namespace unidyn {

template <typename S> struct Force;

template <typename S>
struct Motion {
  Vector6<S> data;  // [ω; v]

  Motion() = default;
  explicit Motion(const Vector6<S>& d) : data(d) {}
  Motion(const Vector3<S>& w, const Vector3<S>& v) {
    data.template head<3>() = w;
    data.template tail<3>() = v;
  }
  static Motion Zero() { return Motion(Vector6<S>::Zero()); }

  auto angular() { return data.template head<3>(); }
  auto angular() const { return data.template head<3>(); }
  auto linear() { return data.template tail<3>(); }
  auto linear() const { return data.template tail<3>(); }

  // Arithmetic by three-wide halves, as the products and cross products write them: a six-wide load of halves
  // just stored three-wide would stall store forwarding.
  Motion operator+(const Motion& o) const { return Motion(Vector3<S>(angular() + o.angular()), Vector3<S>(linear() + o.linear())); }
  Motion operator-(const Motion& o) const { return Motion(Vector3<S>(angular() - o.angular()), Vector3<S>(linear() - o.linear())); }
  Motion operator-() const { return Motion(Vector3<S>(-angular()), Vector3<S>(-linear())); }
  Motion operator*(S s) const { return Motion(Vector3<S>(angular() * s), Vector3<S>(linear() * s)); }
  Motion& operator+=(const Motion& o) {
    angular() += o.angular();
    linear() += o.linear();
    return *this;
  }
  Motion& operator-=(const Motion& o) {
    angular() -= o.angular();
    linear() -= o.linear();
    return *this;
  }

  /// Motion cross product, this × m (Featherstone's crm(this) m).
  Motion cross(const Motion& m) const {
    const Vector3<S> w = angular(), v = linear();
    return Motion(Vector3<S>(w.cross(m.angular())), Vector3<S>(w.cross(m.linear()) + v.cross(m.angular())));
  }
  /// Force cross product, this ×* f (Featherstone's crf(this) f = −crm(this)^T f).
  inline Force<S> crossForce(const Force<S>& f) const;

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
struct Force {
  Vector6<S> data;  // [n; f]

  Force() = default;
  explicit Force(const Vector6<S>& d) : data(d) {}
  Force(const Vector3<S>& n, const Vector3<S>& f) {
    data.template head<3>() = n;
    data.template tail<3>() = f;
  }
  static Force Zero() { return Force(Vector6<S>::Zero()); }

  auto angular() { return data.template head<3>(); }
  auto angular() const { return data.template head<3>(); }
  auto linear() { return data.template tail<3>(); }
  auto linear() const { return data.template tail<3>(); }

  // Arithmetic by three-wide halves, as the products and cross products write them: a six-wide load of halves
  // just stored three-wide would stall store forwarding.
  Force operator+(const Force& o) const { return Force(Vector3<S>(angular() + o.angular()), Vector3<S>(linear() + o.linear())); }
  Force operator-(const Force& o) const { return Force(Vector3<S>(angular() - o.angular()), Vector3<S>(linear() - o.linear())); }
  Force operator-() const { return Force(Vector3<S>(-angular()), Vector3<S>(-linear())); }
  Force operator*(S s) const { return Force(Vector3<S>(angular() * s), Vector3<S>(linear() * s)); }
  Force& operator+=(const Force& o) {
    angular() += o.angular();
    linear() += o.linear();
    return *this;
  }
  Force& operator-=(const Force& o) {
    angular() -= o.angular();
    linear() -= o.linear();
    return *this;
  }

  /// Power f · V (frame-independent).
  S dot(const Motion<S>& m) const { return data.dot(m.data); }
};

template <typename S>
inline Force<S> Motion<S>::crossForce(const Force<S>& f) const {
  const Vector3<S> w = angular(), v = linear();
  return Force<S>(Vector3<S>(w.cross(f.angular()) + v.cross(f.linear())), Vector3<S>(w.cross(f.linear())));
}

}  // namespace unidyn
