#pragma once
// Random multibody trees for tests: every joint type, multi-DoF joints, several arms hanging from the base
// and from other links, any base mode, random inertias (full, COM offsets) and placements.

#include <random>
#include <string>
#include <vector>

#include "unidyn/unidyn.hpp"

namespace unidyn::test {

/// Every base mode, for tests that sweep them.
inline constexpr BaseMode kBaseModes[] = {BaseMode::Fixed, BaseMode::Mobile, BaseMode::FreeFloating,
                                          BaseMode::FreeFlying, BaseMode::Flexible};

template <typename S>
struct RandomTree {
  std::mt19937 rng;
  explicit RandomTree(unsigned seed) : rng(seed) {}

  S uniform(S a, S b) { return a + (b - a) * S(std::uniform_real_distribution<double>(0.0, 1.0)(rng)); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); }
  Vector3<S> vec(S a = S(-1), S b = S(1)) { return Vector3<S>(uniform(a, b), uniform(a, b), uniform(a, b)); }
  Vector3<S> unit() { return vec().normalized(); }
  Matrix3<S> rotation() { return randomQuaternion<S>(rng).toRotationMatrix(); }
  Transform<S> transform(S len = S(0.5)) { return Transform<S>::fromPose(rotation(), vec(-len, len)); }
  Motion<S> motion() { return Motion<S>(vec(), vec()); }
  Force<S> force() { return Force<S>(vec(), vec()); }

  /// Physically valid inertia: random principal moments obeying the triangle inequality, random axes, COM offset.
  RigidInertia<S> inertia(S mass_lo = S(0.5), S mass_hi = S(5)) {
    const S m = uniform(mass_lo, mass_hi);
    const S a = uniform(S(0.05), S(0.3)), b = uniform(S(0.05), S(0.3));
    const S c = uniform(std::abs(a - b) + S(0.01), a + b - S(0.01));  // |a − b| < c < a + b
    const Matrix3<S> R = rotation();
    const Matrix3<S> Ic = R * Vector3<S>(a, b, c).asDiagonal() * R.transpose() * (m * S(0.1));
    return RigidInertia<S>::fromMassComInertia(m, vec(S(-0.2), S(0.2)), Ic);
  }

  Joint<S> joint(int type) {
    switch (type) {
      case 0: return Joint<S>::revolute(unit());
      case 1: return Joint<S>::prismatic(unit());
      case 2: return Joint<S>::helical(unit(), uniform(S(-0.2), S(0.2)));
      case 3: return Joint<S>::spherical();
      case 4: return Joint<S>::planar();
      case 5: return Joint<S>::free();
      case 6: {  // cylindrical: rotation + translation along one axis
        Matrix6X<S> Phi = Matrix6X<S>::Zero(6, 2);
        const Vector3<S> a = unit();
        Phi.col(0).template head<3>() = a;
        Phi.col(1).template tail<3>() = a;
        return Joint<S>::general(Phi);
      }
      case 7: {  // 3 translations in random directions
        Matrix6X<S> Phi = Matrix6X<S>::Zero(6, 3);
        Phi.template bottomRows<3>() = rotation();
        return Joint<S>::general(Phi);
      }
      default: return Joint<S>::fixed();
    }
  }

  /// A tree of `links` bodies on a base of the given mode; `arms` chains start at the base, later links
  /// attach to a random earlier link (so branches also hang from links). Every joint type appears when
  /// links ≥ 9. One end-effector frame per leaf.
  Model<S> tree(BaseMode mode, int links, int arms = 2, bool gravity = false) {
    ModelBuilder<S> b;
    b.setBase("base", inertia(S(10), S(50)), mode, Joint<S>::planar());
    std::vector<std::string> names{"base"};
    std::vector<int> kids(1, 0);
    for (int i = 1; i <= links; ++i) {
      std::string parent;
      if (i <= arms) parent = "base";
      else parent = names[integer(std::max(1, i - 3), i - 1)];  // mostly chains, some branching
      const std::string name = "link" + std::to_string(i);
      const int type = i <= 9 ? (i - 1) % 9 : integer(0, 8);
      b.addBody(name, parent, "joint" + std::to_string(i), joint(type), transform(), inertia());
      names.push_back(name);
      kids.push_back(0);
      for (size_t k = 0; k < names.size(); ++k)
        if (names[k] == parent) ++kids[k];
    }
    int ee = 0;
    for (size_t k = 1; k < names.size(); ++k)
      if (kids[k] == 0) b.addFrame("ee" + std::to_string(ee++), names[k], transform(S(0.2)), true);
    b.addFrame("tool_on_link1", "link1", transform(S(0.2)));
    if (gravity) b.setGravity(Vector3<S>(0, 0, S(-9.81)));
    return b.build();
  }

  VectorX<S> config(const Model<S>& model) { return randomConfiguration(model, rng); }
  VectorX<S> velocity(const Model<S>& model) {
    VectorX<S> v(model.nv());
    for (Index k = 0; k < v.size(); ++k) v[k] = uniform(S(-1), S(1));
    return v;
  }
};

/// max |a − b| / max(1, max |b|): relative error against the reference b.
template <typename A, typename B>
double relErr(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  const double scale = std::max(1.0, double(b.cwiseAbs().maxCoeff()));
  return double((a - b).cwiseAbs().maxCoeff()) / scale;
}

}  // namespace unidyn::test
