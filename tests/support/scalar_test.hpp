#pragma once
// What the scalar-template tests share (test_scalar.cpp, test_scalar_cooperative.cpp): a scalar's value as a double,
// the flexible dual-arm space robot, a random state, and the largest error seen per quantity.
#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "support/random_model.hpp"
#include "unidyn/algorithm/derivatives.hpp"
#include "unidyn/models/space_robot.hpp"

namespace unidyn::test {

using LD = long double;
using AD = unidyn::AutoDiff;

inline double value(LD x) { return static_cast<double>(x); }
inline double value(const AD& x) { return x.value(); }
template <typename Derived>
Eigen::MatrixXd values(const Eigen::MatrixBase<Derived>& m) {
  using S = typename Derived::Scalar;
  return m.unaryExpr([](const S& x) { return value(x); });
}

// The dual-arm space robot on a flexible base (spring Kb, Db), gravity on.
inline Model<double> flexibleSpaceRobot() {
  models::SpaceRobotOptions flex;
  flex.base = BaseMode::Flexible;
  flex.base_stiffness = 2e4 * Matrix6<double>::Identity();
  flex.base_damping = 50.0 * Matrix6<double>::Identity();
  flex.gravity = Vector3<double>(0, 0, -9.81);
  return models::spaceRobot<double>(flex);
}

struct State {
  VectorX<double> q, v, tau, qdd;
  std::vector<Force<double>> fext;
};
inline State randomState(const Model<double>& model, unsigned seed) {
  test::RandomTree<double> r(seed);
  State s{r.config(model), r.velocity(model), r.velocity(model) * 5.0, r.velocity(model), {}};
  for (Index i = 0; i < model.bodies(); ++i) s.fext.push_back(r.force());
  return s;
}

// The largest error seen per quantity, printed at the end of a test case (for the record, not the verdict).
struct MaxErr {
  std::string what;
  double worst = 0.0;
  explicit MaxErr(std::string w) : what(std::move(w)) {}
  double operator()(double e) {
    worst = std::max(worst, e);
    return e;
  }
  ~MaxErr() { std::printf("  max %-62s %.3e\n", what.c_str(), worst); }
};

}  // namespace unidyn::test
