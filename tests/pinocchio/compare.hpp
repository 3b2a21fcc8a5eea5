#pragma once
// Test helpers shared by the Pinocchio cross-checks on programmatic models (test_pinocchio_kinematics.cpp,
// test_pinocchio_dynamics.cpp): the per-quantity error bookkeeping (Catch2), a one-line model description, a
// hand-made tree with chains of fixed joints, and the random trees and mobile-base joints both sweep.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "support/pinocchio/mirror.hpp"
#include "support/random_model.hpp"

namespace unidyn::test {

/// The largest error of each quantity over a model's samples, and where it occurred.
class Errors {
 public:
  template <typename A, typename B>
  void add(const std::string& what, const Eigen::MatrixBase<A>& ours, const Eigen::MatrixBase<B>& ref,
           const std::string& where) {
    addValue(what, relErr(ours, ref), where);
  }
  void addScalar(const std::string& what, double ours, double ref, const std::string& where) {
    addValue(what, std::abs(ours - ref) / std::max(1.0, std::abs(ref)), where);
  }
  void addValue(const std::string& what, double e, const std::string& where) {
    Worst& w = worst_[what];
    if (w.set && std::isnan(w.err)) return;  // a NaN stays the worst
    if (!w.set || !(e <= w.err)) {
      w.err = e;
      w.where = where;
      w.set = true;
    }
  }
  /// Folds another model's errors in (per quantity, the worst of both), for a summary over several models.
  void merge(const Errors& o) {
    for (const auto& [what, w] : o.worst_)
      if (w.set) addValue(what, w.err, w.where);
  }
  /// Prints every quantity's largest error (no CHECK).
  void print(const std::string& title) const {
    std::cout << title << ": max rel. error per quantity\n";
    for (const auto& [what, w] : worst_) std::cout << "    " << what << ": " << w.err << " (" << w.where << ")\n";
    std::cout.flush();
  }
  /// One CHECK per quantity (error ≤ tol); prints the model's largest error, and every quantity's when
  /// `print_all` or UNIDYN_VERBOSE is set.
  void check(const std::string& model_name, double tol, bool print_all = false) const {
    const bool verbose = std::getenv("UNIDYN_VERBOSE") != nullptr;
    std::string worst_what;
    double worst = -1.0;
    for (const auto& [what, w] : worst_) {
      if (verbose || print_all)
        std::cout << "    " << what << ": " << w.err << (verbose ? " (" + w.where + ")" : std::string()) << "\n";
      if (!(w.err <= worst)) {
        worst = w.err;
        worst_what = what;
      }
      INFO(model_name << ", " << what << ": max rel. error " << w.err << " at " << w.where);
      CHECK(w.err <= tol);
    }
    std::cout << "  " << model_name << ": " << worst_.size() << " quantities, max rel. error " << worst << " ("
              << worst_what << ")\n";
    std::cout.flush();
  }

 private:
  struct Worst {
    double err = 0.0;
    std::string where;
    bool set = false;
  };
  std::map<std::string, Worst> worst_;
};

/// "free-floating base (free), 9 links, nq 30, nv 28, joints: fixed ×1 …".
inline std::string describe(const Model<double>& um) {
  std::map<std::string, int> count;
  for (Index i = 1; i < um.bodies(); ++i) {
    const Joint<double>& j = um.joint(i);
    std::string t = toString(j.type);
    if (j.type == JointType::General) t += "(" + std::to_string(j.nv) + " DoF)";
    ++count[t];
  }
  std::ostringstream os;
  os << toString(um.baseMode()) << " base (" << toString(um.joint(0).type) << "), " << um.bodies() - 1 << " links, nq "
     << um.nq() << ", nv " << um.nv() << ", joints:";
  for (const auto& [t, n] : count) os << " " << t << " ×" << n;
  if (!um.gravity().isZero(0.0)) os << ", gravity (" << um.gravity().transpose() << ")";
  return os.str();
}

/// A base with a bracket welded to it, a chain of two fixed joints, and arms hanging from welded bodies: exercises
/// the folding of fixed joints into Pinocchio's joints (and, on a fixed base, into the universe's inertia).
inline Model<double> weldedTree(unsigned seed, BaseMode mode,
                                const Joint<double>& mobile_joint = Joint<double>::planar(),
                                const Vector3<double>& gravity = Vector3<double>::Zero()) {
  using J = Joint<double>;
  RandomTree<double> r(seed);
  ModelBuilder<double> b;
  b.setBase("base", r.inertia(10, 50), mode, mobile_joint);
  b.addBody("bracket", "base", "weld0", J::fixed(), r.transform(), r.inertia());
  b.addBody("plate", "bracket", "weld1", J::fixed(), r.transform(), r.inertia());
  b.addBody("a1", "plate", "ja1", J::revolute(r.unit()), r.transform(), r.inertia());
  b.addBody("a2", "a1", "ja2", J::helical(r.unit(), 0.15), r.transform(), r.inertia());
  b.addBody("a3", "a2", "ja3", J::fixed(), r.transform(), r.inertia());
  b.addBody("a4", "a3", "ja4", J::spherical(), r.transform(), r.inertia());
  b.addBody("b1", "bracket", "jb1", J::prismatic(r.unit()), r.transform(), r.inertia());
  b.addBody("b2", "b1", "jb2", r.joint(6), r.transform(), r.inertia());  // cylindrical
  b.addBody("b3", "b2", "jb3", r.joint(7), r.transform(), r.inertia());  // 3 translations
  b.addBody("b4", "b3", "jb4", J::free(), r.transform(), r.inertia());
  b.addBody("c1", "base", "jc1", J::planar(), r.transform(), r.inertia());
  b.addFrame("tool_a", "a4", r.transform(0.2), true);
  b.addFrame("tool_b", "b4", r.transform(0.2), true);
  b.addFrame("tool_c", "c1", r.transform(0.2), true);
  b.addFrame("on_plate", "plate", r.transform(0.2), true);
  b.addFrame("on_a3", "a3", r.transform(0.2));
  b.setGravity(gravity);
  return b.build();
}

/// The short names both cross-checks use: `using namespace unidyn::test::cross_check;`.
namespace cross_check {
using unidyn::BaseMode;
using unidyn::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using UModel = unidyn::Model<double>;
using UData = unidyn::Data<double>;
using UJoint = unidyn::Joint<double>;
using unidyn::pin::Mirror;
using unidyn::pin::toPinQ;
using unidyn::pin::toPinV;
using unidyn::test::Errors;
using unidyn::test::describe;
}  // namespace cross_check

/// The random trees both cross-checks sweep for one base mode: three trees (9, 12, 16 links on 2, 3, 4 arms),
/// tree t drawn by RandomTree(seed) with seed = seed0 + 17 t, named "<mode> tree <t>".
struct RandomTreeCase {
  std::string name;
  unsigned seed;
  int links, arms;
  Model<double> build(BaseMode mode, bool gravity = false) const {
    return RandomTree<double>(seed).tree(mode, links, arms, gravity);
  }
};
inline std::vector<RandomTreeCase> randomTreeCases(BaseMode mode, unsigned seed0) {
  const int links[] = {9, 12, 16};
  const int arms[] = {2, 3, 4};
  std::vector<RandomTreeCase> cases;
  for (int t = 0; t < 3; ++t)
    cases.push_back({std::string(toString(mode)) + " tree " + std::to_string(t), seed0 + 17u * static_cast<unsigned>(t),
                     links[t], arms[t]});
  return cases;
}

/// The mobile-base joints besides the planar one, by name, for weldedTree: spherical, revolute, helical,
/// prismatic, cylindrical and 3 translations (general joints), their axes drawn by RandomTree(3).
inline std::vector<std::pair<const char*, Joint<double>>> otherMobileBaseJoints() {
  using J = Joint<double>;
  RandomTree<double> r(3u);
  std::vector<std::pair<const char*, J>> joints;
  joints.emplace_back("spherical", J::spherical());
  joints.emplace_back("revolute", J::revolute(r.unit()));
  joints.emplace_back("helical", J::helical(r.unit(), -0.1));
  joints.emplace_back("prismatic", J::prismatic(r.unit()));
  joints.emplace_back("cylindrical", r.joint(6));
  joints.emplace_back("3 translations", r.joint(7));
  return joints;
}

}  // namespace unidyn::test
