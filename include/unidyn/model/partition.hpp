#pragma once
/// The partition of the degrees of freedom into passive (p) and active (a) coordinates (paper sections 5.3 and 10,
/// Appendix A). The reduced model (algorithm/reduced.hpp) eliminates the passive accelerations by a Schur complement
/// onto the active ones.
///
/// Default: the base's DoFs ("the variables of the free base represent all passive joints") plus every DoF whose
/// force law is not Active (free, prescribed, spring–damper joints). Any other partition may be given: passive DoFs
/// anywhere in the tree, a base that is partly active, multi-DoF joints mixing active and passive DoFs.
/// Both index sets are kept in increasing velocity-index order, which fixes the row order of Mp, Map, Cp.

#include <algorithm>
#include <string>
#include <vector>

#include "unidyn/model/model.hpp"

namespace unidyn {

template <typename S>
class Partition {
 public:
  /// The default partition of a model (see above).
  explicit Partition(const Model<S>& model) : nv_(model.nv()) {
    std::vector<Index> p;
    for (Index k = 0; k < model.nv(); ++k)
      if (k < model.baseDofs() || !model.isActive(k)) p.push_back(k);
    assign(p);
  }

  /// A caller-chosen passive set (velocity indices, any order); the rest is active. Throws ModelError for an index
  /// out of range, a duplicate, or an empty active set.
  Partition(const Model<S>& model, const std::vector<Index>& passive) : nv_(model.nv()) { assign(passive); }

  /// Only the base's DoFs passive (the paper's Eq. 28 exactly), whatever the force laws say.
  static Partition baseOnly(const Model<S>& model) {
    std::vector<Index> p;
    for (Index k = 0; k < model.baseDofs(); ++k) p.push_back(k);
    return Partition(model, p);
  }

  Index nv() const { return nv_; }
  Index np() const { return static_cast<Index>(passive_.size()); }
  Index na() const { return static_cast<Index>(active_.size()); }
  const std::vector<Index>& passive() const { return passive_; }  // velocity indices, increasing
  const std::vector<Index>& active() const { return active_; }    // velocity indices, increasing
  bool isPassive(Index k) const { return slot_[k] < 0; }
  /// Row of DoF k within its own set (p or a).
  Index slot(Index k) const { return slot_[k] < 0 ? -slot_[k] - 1 : slot_[k]; }
  /// True when the passive set is exactly the first `base_dofs` indices (the paper's base-only partition).
  bool isBaseOnly(Index base_dofs) const {
    if (np() != base_dofs) return false;
    for (Index k = 0; k < np(); ++k)
      if (passive_[k] != k) return false;
    return true;
  }

  /// x_p = x[p], x_a = x[a] (x of size nv).
  template <typename X, typename P, typename A>
  void split(const Eigen::MatrixBase<X>& x, const Eigen::MatrixBase<P>& xp_, const Eigen::MatrixBase<A>& xa_) const {
    auto& xp = const_cast<Eigen::MatrixBase<P>&>(xp_);
    auto& xa = const_cast<Eigen::MatrixBase<A>&>(xa_);
    for (Index k = 0; k < np(); ++k) xp[k] = x[passive_[k]];
    for (Index k = 0; k < na(); ++k) xa[k] = x[active_[k]];
  }
  /// x[p] = x_p, x[a] = x_a.
  template <typename P, typename A, typename X>
  void merge(const Eigen::MatrixBase<P>& xp, const Eigen::MatrixBase<A>& xa, const Eigen::MatrixBase<X>& x_) const {
    auto& x = const_cast<Eigen::MatrixBase<X>&>(x_);
    for (Index k = 0; k < np(); ++k) x[passive_[k]] = xp[k];
    for (Index k = 0; k < na(); ++k) x[active_[k]] = xa[k];
  }

 private:
  void assign(const std::vector<Index>& passive) {
    slot_.assign(static_cast<size_t>(nv_), 0);
    std::vector<char> seen(static_cast<size_t>(nv_), 0);
    for (size_t n = 0; n < passive.size(); ++n) {
      const Index k = passive[n];
      if (k < 0 || k >= nv_)
        throw ModelError("unidyn: partition: passive index " + std::to_string(k) + " (entry " + std::to_string(n) +
                         ") is out of range [0, " + std::to_string(nv_) + ")");
      if (seen[static_cast<size_t>(k)])
        throw ModelError("unidyn: partition: passive index " + std::to_string(k) + " is listed twice (entry " +
                         std::to_string(n) + ")");
      seen[static_cast<size_t>(k)] = 1;
    }
    passive_.clear();
    active_.clear();
    for (Index k = 0; k < nv_; ++k) {
      if (seen[static_cast<size_t>(k)]) {
        slot_[static_cast<size_t>(k)] = -static_cast<Index>(passive_.size()) - 1;
        passive_.push_back(k);
      } else {
        slot_[static_cast<size_t>(k)] = static_cast<Index>(active_.size());
        active_.push_back(k);
      }
    }
    if (active_.empty())
      throw ModelError("unidyn: partition: the active set is empty (all " + std::to_string(nv_) +
                       " DoFs passive): there is nothing to reduce onto");
  }

  Index nv_ = 0;
  std::vector<Index> passive_, active_;
  std::vector<Index> slot_;  // ≥ 0: row in a; < 0: −(row in p) − 1
};

}  // namespace unidyn
