#pragma once
/// The unified multibody model: one kinematic tree for every system of the paper (fixed, mobile,
/// free-floating, free-flying and flexible bases; any number of arms; active and passive DoFs).
/// Built once by ModelBuilder and read-only afterwards; all per-call buffers live in Data.
///
/// Body 0 is the base and its joint (joint 0) connects it to the world. Bodies are numbered so that
/// parent(i) < i (depth-first order), which turns every recursion into a plain loop.

#include <stdexcept>
#include <string>
#include <vector>

#include "unidyn/model/joint.hpp"
#include "unidyn/spatial/inertia.hpp"

namespace unidyn {

/// Thrown for invalid input; the message names the offending body, joint, frame or index.
class ModelError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// How the base (body 0) is joined to the world (the paper's section 8 and Appendix C).
enum class BaseMode {
  Fixed,         // no base DoF: M = Ma, J = Jq
  Mobile,        // a partial base joint (planar, or any joint with fewer than 6 DoF)
  FreeFloating,  // 6-DoF base, fb = 0
  FreeFlying,    // 6-DoF base, fb commanded (thrusters)
  Flexible,      // 6-DoF base on a spring–damper to a rest pose: fb = −Db ẋb − Kb Δxb
};

inline const char* toString(BaseMode m) {
  switch (m) {
    case BaseMode::Fixed: return "fixed";
    case BaseMode::Mobile: return "mobile";
    case BaseMode::FreeFloating: return "free-floating";
    case BaseMode::FreeFlying: return "free-flying";
    case BaseMode::Flexible: return "flexible";
  }
  return "unknown";
}

/// Force law of one degree of freedom.
enum class ForceLaw {
  Active,        // the generalized force is the caller's command τ
  Free,          // passive, zero force
  Prescribed,    // passive, force given by the caller each call (e.g. thrusters, a measured load)
  SpringDamper,  // passive, τ = −D q̇ − K (q ⊖ q₀)
};

inline const char* toString(ForceLaw l) {
  switch (l) {
    case ForceLaw::Active: return "active";
    case ForceLaw::Free: return "free";
    case ForceLaw::Prescribed: return "prescribed";
    case ForceLaw::SpringDamper: return "spring-damper";
  }
  return "unknown";
}

/// A named operational frame rigidly attached to a body (end-effector, grasp point, tool, sensor).
template <typename S>
struct Frame {
  std::string name;
  Index body = 0;
  Transform<S> placement;  // X from the body frame to this frame

  template <typename T>
  Frame<T> cast() const { return Frame<T>{name, body, placement.template cast<T>()}; }
};

template <typename S> class ModelBuilder;

template <typename S>
class Model {
 public:
  using Scalar = S;

  // sizes
  Index bodies() const { return static_cast<Index>(parent_.size()); }  // N + 1 (base included)
  Index nq() const { return nq_; }
  Index nv() const { return nv_; }
  Index baseDofs() const { return joints_[0].nv; }  // d_b
  Index baseConfigs() const { return joints_[0].nq; }

  // tree
  Index parent(Index i) const { return parent_[i]; }           // −1 for the base
  const std::vector<Index>& children(Index i) const { return children_[i]; }
  Index subtreeEnd(Index i) const { return subtree_end_[i]; }  // subtree of i is [i, subtreeEnd(i))
  bool isAncestor(Index a, Index i) const { return a <= i && i < subtree_end_[a]; }  // a = i counts

  // bodies and joints (joint i moves body i)
  const std::string& bodyName(Index i) const { return body_names_[i]; }
  const std::string& jointName(Index i) const { return joint_names_[i]; }
  const Joint<S>& joint(Index i) const { return joints_[i]; }
  const Transform<S>& jointPlacement(Index i) const { return joint_placements_[i]; }  // X_T: parent → predecessor
  const RigidInertia<S>& inertia(Index i) const { return inertias_[i]; }
  Index qIndex(Index i) const { return q_index_[i]; }
  Index vIndex(Index i) const { return v_index_[i]; }
  Index jointOfDof(Index k) const { return dof_joint_[k]; }  // which joint owns velocity index k
  // λ(k), the DoF parent (RBDA §6.5): k − 1 within a joint, else the last DoF of the nearest ancestor joint
  // with DoFs, −1 if none; λ(k) < k, and M's nonzeros off the diagonal lie on the λ-paths
  Index dofParent(Index k) const { return dof_parent_[k]; }

  // per-DoF force laws, rest configuration and limits
  ForceLaw forceLaw(Index k) const { return law_[k]; }
  bool isActive(Index k) const { return law_[k] == ForceLaw::Active; }
  const VectorX<S>& stiffness() const { return stiffness_; }  // nv, K of spring–damper DoFs
  const VectorX<S>& damping() const { return damping_; }      // nv, D of spring–damper DoFs
  const VectorX<S>& restConfiguration() const { return q_rest_; }  // nq, q₀ of the springs
  const VectorX<S>& lowerLimits() const { return lower_; }    // nq (−∞ where none)
  const VectorX<S>& upperLimits() const { return upper_; }    // nq (+∞ where none)
  const VectorX<S>& velocityLimits() const { return velocity_limit_; }  // nv (+∞ where none)
  const VectorX<S>& effortLimits() const { return effort_limit_; }      // nv (+∞ where none)

  // base
  BaseMode baseMode() const { return base_mode_; }
  const Matrix6<S>& baseStiffness() const { return base_stiffness_; }  // Kb (flexible base)
  const Matrix6<S>& baseDamping() const { return base_damping_; }      // Db (flexible base)

  // frames (every body also has a frame of its own name, with identity placement)
  Index frames() const { return static_cast<Index>(frames_.size()); }
  const Frame<S>& frame(Index f) const { return frames_[f]; }
  const std::vector<Index>& endEffectors() const { return end_effectors_; }  // frame ids, in declaration order

  const Vector3<S>& gravity() const { return gravity_; }  // world coordinates
  S totalMass() const { return total_mass_; }

  // look-ups by name; throw ModelError naming the missing entry
  Index bodyId(const std::string& name) const { return find(body_names_, name, "body"); }
  Index jointId(const std::string& name) const { return find(joint_names_, name, "joint"); }
  Index frameId(const std::string& name) const {
    for (Index f = 0; f < frames(); ++f)
      if (frames_[f].name == name) return f;
    throw ModelError("unidyn: no frame named '" + name + "'");
  }
  bool hasFrame(const std::string& name) const {
    for (const auto& f : frames_)
      if (f.name == name) return true;
    return false;
  }

  /// The same model in scalar T: every member converted (joints with their free and constrained modes and axis
  /// classes, placements, inertias, force laws, stiffness and damping, rest configuration, limits, the flexible
  /// base's Kb and Db, frames, gravity, total mass), names and topology copied. Nothing is re-derived, so a
  /// cast to double is an exact copy and double → long double → double is exact; a Model<T> is what the algorithms
  /// take for long double or an automatic-differentiation scalar (algorithm/derivatives.hpp).
  template <typename T>
  Model<T> cast() const {
    Model<T> m;
    m.nq_ = nq_;
    m.nv_ = nv_;
    m.parent_ = parent_;
    m.subtree_end_ = subtree_end_;
    m.q_index_ = q_index_;
    m.v_index_ = v_index_;
    m.dof_joint_ = dof_joint_;
    m.dof_parent_ = dof_parent_;
    m.children_ = children_;
    m.body_names_ = body_names_;
    m.joint_names_ = joint_names_;
    m.joints_.reserve(joints_.size());
    for (const Joint<S>& j : joints_) m.joints_.push_back(j.template cast<T>());
    m.joint_placements_.reserve(joint_placements_.size());
    for (const Transform<S>& X : joint_placements_) m.joint_placements_.push_back(X.template cast<T>());
    m.inertias_.reserve(inertias_.size());
    for (const RigidInertia<S>& I : inertias_) m.inertias_.push_back(I.template cast<T>());
    m.law_ = law_;
    m.stiffness_ = stiffness_.template cast<T>();
    m.damping_ = damping_.template cast<T>();
    m.q_rest_ = q_rest_.template cast<T>();
    m.lower_ = lower_.template cast<T>();
    m.upper_ = upper_.template cast<T>();
    m.velocity_limit_ = velocity_limit_.template cast<T>();
    m.effort_limit_ = effort_limit_.template cast<T>();
    m.base_mode_ = base_mode_;
    m.base_stiffness_ = base_stiffness_.template cast<T>();
    m.base_damping_ = base_damping_.template cast<T>();
    m.frames_.reserve(frames_.size());
    for (const Frame<S>& f : frames_) m.frames_.push_back(f.template cast<T>());
    m.end_effectors_ = end_effectors_;
    m.gravity_ = gravity_.template cast<T>();
    m.total_mass_ = T(total_mass_);
    return m;
  }

 private:
  friend class ModelBuilder<S>;
  template <typename> friend class Model;  // cast<T> fills a Model<T>
  static Index find(const std::vector<std::string>& names, const std::string& name, const char* what) {
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return static_cast<Index>(i);
    throw ModelError(std::string("unidyn: no ") + what + " named '" + name + "'");
  }

  Index nq_ = 0, nv_ = 0;
  std::vector<Index> parent_, subtree_end_, q_index_, v_index_, dof_joint_, dof_parent_;
  std::vector<std::vector<Index>> children_;
  std::vector<std::string> body_names_, joint_names_;
  std::vector<Joint<S>> joints_;
  std::vector<Transform<S>> joint_placements_;
  std::vector<RigidInertia<S>> inertias_;
  std::vector<ForceLaw> law_;
  VectorX<S> stiffness_, damping_, q_rest_, lower_, upper_, velocity_limit_, effort_limit_;
  BaseMode base_mode_ = BaseMode::Fixed;
  Matrix6<S> base_stiffness_ = Matrix6<S>::Zero(), base_damping_ = Matrix6<S>::Zero();
  std::vector<Frame<S>> frames_;
  std::vector<Index> end_effectors_;
  Vector3<S> gravity_ = Vector3<S>::Zero();
  S total_mass_ = S(0);
};

}  // namespace unidyn
