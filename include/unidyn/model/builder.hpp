#pragma once
/// ModelBuilder: the one way to make a Model. Every call validates its own input before it changes the
/// builder (so a rejected call leaves it as it was), and build() checks the whole tree: unknown parents,
/// cycles, names, joint and passive-DoF references. Errors are ModelError with the culprit named.
///
///   ModelBuilder<double> b;
///   b.setBase("base", base_inertia, BaseMode::FreeFloating);
///   b.addBody("link1", "base", "joint1", Joint<double>::revolute(Vector3d::UnitZ()), X_T, link_inertia);
///   b.addFrame("tool", "link7", X_tool, /*end_effector=*/true);
///   Model<double> model = b.build();

#include <Eigen/SVD>
#include <algorithm>
#include <limits>
#include <map>
#include <sstream>

#include "unidyn/model/configuration.hpp"
#include "unidyn/model/inertia_check.hpp"
#include "unidyn/model/validate.hpp"

namespace unidyn {

template <typename S>
class ModelBuilder {
 public:
  /// The base (body 0) and how it is joined to the world. For BaseMode::Mobile, `mobile_joint` is the
  /// partial base joint (planar by default); it is ignored for the other modes.
  ModelBuilder& setBase(const std::string& name, const RigidInertia<S>& inertia, BaseMode mode,
                        const Joint<S>& mobile_joint = Joint<S>::planar(), const std::string& joint_name = "base_joint") {
    const std::string what = "base '" + name + "'";
    checkName(name, what);
    checkName(joint_name, what + ": joint name");
    checkInertia(inertia, what);
    Joint<S> j;
    switch (mode) {
      case BaseMode::Fixed: j = Joint<S>::fixed(); break;
      case BaseMode::Mobile:
        j = mobile_joint;
        if (j.nv <= 0 || j.nv >= 6)
          fail(what + ": a mobile base needs a joint with 1 to 5 DoF, got " + std::to_string(j.nv));
        break;
      default: j = Joint<S>::free();
    }
    checkJoint(j, what + ", joint '" + joint_name + "'");
    base_ = BodySpec{name, "", joint_name, j, Transform<S>::Identity(), inertia};
    base_mode_ = mode;
    has_base_ = true;
    return *this;
  }

  /// A body with its joint. placement: X_T from the parent body frame to the joint's predecessor frame.
  ModelBuilder& addBody(const std::string& name, const std::string& parent, const std::string& joint_name,
                        const Joint<S>& joint, const Transform<S>& placement, const RigidInertia<S>& inertia) {
    const std::string what = "body '" + name + "' (declared as body " + std::to_string(bodies_.size() + 1) + ")";
    checkName(name, what);
    checkName(joint_name, what + ": joint name");
    checkName(parent, what + ": parent name");
    checkInertia(inertia, what);
    checkJoint(joint, what + ", joint '" + joint_name + "'");
    checkTransform(placement, what + ", joint '" + joint_name + "' placement");
    bodies_.push_back(BodySpec{name, parent, joint_name, joint, placement, inertia});
    return *this;
  }

  /// A named frame on a body (placement: X from the body frame to the frame). End-effectors are stacked
  /// in declaration order by the multi-end-effector algorithms.
  ModelBuilder& addFrame(const std::string& name, const std::string& body, const Transform<S>& placement,
                         bool end_effector = false) {
    const std::string what = "frame '" + name + "'";
    checkName(name, what);
    checkTransform(placement, what + " placement");
    frames_.push_back(FrameSpec{name, body, placement, end_effector});
    return *this;
  }

  /// Declare an existing frame (a body's own frame, or one added with addFrame) an end-effector; end-effectors
  /// are stacked in declaration order.
  ModelBuilder& addEndEffector(const std::string& frame) {
    checkName(frame, "end-effector");
    end_effector_names_.push_back(frame);
    return *this;
  }

  /// Mark DoF `dof` of a joint (all of its DoFs if dof < 0) passive with a force law and, for a
  /// spring–damper, stiffness K ≥ 0 and damping D ≥ 0. ForceLaw::Active makes it active again.
  ModelBuilder& setForceLaw(const std::string& joint, ForceLaw law, S stiffness = S(0), S damping = S(0), int dof = -1) {
    const std::string what = "force law of joint '" + joint + "'";
    if (!detail::isFinite(stiffness) || !detail::isFinite(damping) || stiffness < S(0) || damping < S(0))
      fail(what + ": stiffness and damping must be finite and non-negative, got K = " + num(stiffness) +
           ", D = " + num(damping));
    laws_.push_back(LawSpec{joint, dof, law, stiffness, damping});
    return *this;
  }

  /// Rest configuration q₀ of a joint's springs (nq values; quaternions x y z w). Default: neutral.
  ModelBuilder& setRestConfiguration(const std::string& joint, const VectorX<S>& q0) {
    checkFinite(q0, "rest configuration of joint '" + joint + "'");
    rest_[joint] = q0;
    return *this;
  }

  /// Position limits (nq each), velocity and effort limits (nv each) of a joint; ±∞ means none.
  ModelBuilder& setLimits(const std::string& joint, const VectorX<S>& lower, const VectorX<S>& upper,
                          const VectorX<S>& velocity, const VectorX<S>& effort) {
    const std::string what = "limits of joint '" + joint + "'";
    for (Index k = 0; k < lower.size() && k < upper.size(); ++k)
      if (std::isnan(double(lower[k])) || std::isnan(double(upper[k])) || lower[k] > upper[k])
        fail(what + ": lower[" + std::to_string(k) + "] = " + num(lower[k]) + " is not ≤ upper[" + std::to_string(k) +
             "] = " + num(upper[k]));
    for (Index k = 0; k < velocity.size(); ++k)
      if (std::isnan(double(velocity[k])) || velocity[k] < S(0)) fail(what + ": velocity[" + std::to_string(k) + "] must be ≥ 0");
    for (Index k = 0; k < effort.size(); ++k)
      if (std::isnan(double(effort[k])) || effort[k] < S(0)) fail(what + ": effort[" + std::to_string(k) + "] must be ≥ 0");
    limits_[joint] = LimitSpec{lower, upper, velocity, effort};
    return *this;
  }

  /// Flexible base: stiffness Kb and damping Db (6 × 6, symmetric positive semi-definite, angular rows first)
  /// and the rest pose (world → base rest frame).
  ModelBuilder& setBaseSpring(const Matrix6<S>& Kb, const Matrix6<S>& Db, const Transform<S>& rest = Transform<S>()) {
    checkSpd(Kb, "base stiffness Kb");
    checkSpd(Db, "base damping Db");
    checkTransform(rest, "base rest pose");
    base_K_ = Kb;
    base_D_ = Db;
    base_rest_ = rest;
    return *this;
  }

  /// Accept the degenerate limits of rigid bodies: massless bodies (URDF links without <inertial>) and
  /// positive semi-definite rotational inertias (point masses, thin rods). build() then rejects the model if a
  /// joint would move no inertia (Φᵢ^T Iᶜᵢ Φᵢ singular at the neutral configuration), naming it.
  ModelBuilder& allowDegenerateInertias(bool allow = true) {
    allow_degenerate_ = allow;
    return *this;
  }

  /// Also accept inertias that are not physically consistent (inertia_check.hpp), as a file wrote them; they must
  /// still be finite and symmetric, with m ≥ 0. Implies allowDegenerateInertias.
  ModelBuilder& allowInconsistentInertias(bool allow = true) {
    allow_inconsistent_ = allow;
    if (allow) allow_degenerate_ = true;
    return *this;
  }

  /// With degenerate inertias, skip build()'s check that every joint moves inertia (a loader that reports it
  /// itself, jointsMovingNoInertia).
  ModelBuilder& checkJointInertia(bool check) {
    check_joint_inertia_ = check;
    return *this;
  }

  ModelBuilder& setGravity(const Vector3<S>& g) {
    for (int k = 0; k < 3; ++k)
      if (!detail::isFinite(g[k])) fail("gravity[" + std::to_string(k) + "] is not finite");
    gravity_ = g;
    return *this;
  }

  /// Validate the whole description and build the read-only model. The builder is left unchanged.
  Model<S> build() const;

 private:
  struct BodySpec {
    std::string name, parent, joint_name;
    Joint<S> joint;
    Transform<S> placement;
    RigidInertia<S> inertia;
  };
  struct FrameSpec {
    std::string name, body;
    Transform<S> placement;
    bool end_effector;
  };
  struct LawSpec {
    std::string joint;
    int dof;
    ForceLaw law;
    S stiffness, damping;
  };
  struct LimitSpec {
    VectorX<S> lower, upper, velocity, effort;
  };

  [[noreturn]] static void fail(const std::string& msg) { validate::fail(msg); }
  static std::string num(S x) { return validate::num(x); }
  template <typename Derived>
  static std::string vec(const Eigen::MatrixBase<Derived>& v) { return validate::vec(v); }
  template <typename Derived>
  static void checkFinite(const Eigen::MatrixBase<Derived>& m, const std::string& what) { validate::finite(m, what); }
  static void checkName(const std::string& name, const std::string& what) {
    if (name.empty()) fail(what + ": empty name");
  }
  static void checkSpd(const Matrix6<S>& K, const std::string& what) { validate::positiveSemiDefinite(K, what); }
  static void checkTransform(const Transform<S>& X, const std::string& what) { validate::transform(X, what); }
  void checkInertia(const RigidInertia<S>& M, const std::string& what) const {
    validate::inertia(M, what, allow_degenerate_, !allow_inconsistent_);
  }
  static void checkJoint(const Joint<S>& j, const std::string& what) {
    using std::abs;
    if (j.type == JointType::General) {
      if (j.nv < 0) fail(what + ": a general joint's free-mode matrix must be 6 × d with d ≤ 6");
      checkFinite(j.Phi.leftCols(j.nv), what + ": free-mode matrix");
      if (j.nv > 0) {
        // dynamic size on purpose: JacobiSVD<MatrixX> is instantiated by build() anyway, a 6 × d one would cost every
        // translation unit that builds a model about 7 s more to compile (and this runs once per joint)
        Eigen::JacobiSVD<MatrixX<S>> svd(j.Phi.leftCols(j.nv));
        const auto& sv = svd.singularValues();
        if (!(sv[j.nv - 1] > S(1e-9) * sv[0]))
          fail(what + ": free-mode matrix does not have full column rank (singular values " + vec(sv) + ")");
      }
      // Φ constant in child coordinates is integrable only if its columns commute (crm(Φa) Φb = 0).
      for (int a = 0; a < j.nv; ++a)
        for (int b = a + 1; b < j.nv; ++b) {
          const Motion<S> c = Motion<S>(Vector6<S>(j.Phi.col(a))).cross(Motion<S>(Vector6<S>(j.Phi.col(b))));
          if (!c.data.isZero(S(1e-9)))
            fail(what + ": free modes " + std::to_string(a) + " and " + std::to_string(b) +
                 " do not commute, so a constant free-mode matrix cannot describe them (use a spherical or free joint)");
        }
    }
    if (j.hasAxis()) {
      checkFinite(j.axis, what + ": axis");
      if (!detail::isFinite(j.pitch)) fail(what + ": pitch is not finite");
      const S n = j.axis.norm();
      if (!(abs(n - S(1)) <= S(1e-9))) fail(what + ": axis " + vec(j.axis) + " is not a unit vector (norm " + num(n) + ")");
    }
  }

  bool allow_degenerate_ = false, allow_inconsistent_ = false, check_joint_inertia_ = true;
  bool has_base_ = false;
  BodySpec base_;
  BaseMode base_mode_ = BaseMode::Fixed;
  std::vector<BodySpec> bodies_;
  std::vector<FrameSpec> frames_;
  std::vector<std::string> end_effector_names_;
  std::vector<LawSpec> laws_;
  std::map<std::string, VectorX<S>> rest_;
  std::map<std::string, LimitSpec> limits_;
  Matrix6<S> base_K_ = Matrix6<S>::Zero(), base_D_ = Matrix6<S>::Zero();
  Transform<S> base_rest_;
  Vector3<S> gravity_ = Vector3<S>::Zero();
};

template <typename S>
Model<S> ModelBuilder<S>::build() const {
  if (!has_base_) fail("no base: call setBase() first");
  const size_t nb = bodies_.size();

  // names: bodies (and their frames), joints
  std::map<std::string, size_t> body_of;  // name → spec index (0 = base, k + 1 = bodies_[k])
  std::map<std::string, size_t> joint_of;
  auto spec = [&](size_t s) -> const BodySpec& { return s == 0 ? base_ : bodies_[s - 1]; };
  for (size_t s = 0; s <= nb; ++s) {
    if (!body_of.emplace(spec(s).name, s).second) fail("duplicate body name '" + spec(s).name + "'");
    if (!joint_of.emplace(spec(s).joint_name, s).second) fail("duplicate joint name '" + spec(s).joint_name + "'");
  }

  // parents: unknown names and cycles
  std::vector<size_t> parent_spec(nb + 1, 0);
  for (size_t s = 1; s <= nb; ++s) {
    auto it = body_of.find(spec(s).parent);
    if (it == body_of.end()) fail("body '" + spec(s).name + "': unknown parent '" + spec(s).parent + "'");
    parent_spec[s] = it->second;
  }
  // each body's path towards the base, once per body overall (O(n) at any depth): 1 on the current path, 2 known
  // to reach the base
  std::vector<char> state(nb + 1, 0);
  state[0] = 2;
  for (size_t s = 1; s <= nb; ++s) {
    std::vector<size_t> path;
    size_t k = s;
    while (state[k] == 0) {
      state[k] = 1;
      path.push_back(k);
      k = parent_spec[k];
    }
    if (state[k] == 1) {  // k is on this path: the cycle is path[k ...]
      std::string cyc;
      const auto first = std::find(path.begin(), path.end(), k);
      for (auto p = first; p != path.end(); ++p) cyc += "'" + spec(*p).name + "' -> ";
      fail("cycle in the kinematic tree: " + cyc + "'" + spec(k).name + "'");
    }
    for (size_t p : path) state[p] = 2;
  }

  // depth-first order from the base (children in declaration order): parent(i) < i, subtrees contiguous
  std::vector<std::vector<size_t>> kids(nb + 1);
  for (size_t s = 1; s <= nb; ++s) kids[parent_spec[s]].push_back(s);
  std::vector<size_t> order;
  std::vector<size_t> stack{0};
  while (!stack.empty()) {
    const size_t s = stack.back();
    stack.pop_back();
    order.push_back(s);
    for (auto it = kids[s].rbegin(); it != kids[s].rend(); ++it) stack.push_back(*it);
  }
  std::vector<Index> index_of(nb + 1);
  for (size_t i = 0; i < order.size(); ++i) index_of[order[i]] = static_cast<Index>(i);

  Model<S> m;
  const Index N = static_cast<Index>(nb + 1);
  m.parent_.resize(N);
  m.children_.assign(N, {});
  m.subtree_end_.resize(N);
  m.q_index_.resize(N);
  m.v_index_.resize(N);
  for (Index i = 0; i < N; ++i) {
    const BodySpec& b = spec(order[i]);
    m.parent_[i] = i == 0 ? -1 : index_of[parent_spec[order[i]]];
    if (i > 0) m.children_[m.parent_[i]].push_back(i);
    m.body_names_.push_back(b.name);
    m.joint_names_.push_back(b.joint_name);
    Joint<S> j = b.joint;
    if (j.hasAxis()) {  // accepted within 1e-9 of unit length; jointTransform needs it exactly unit
      j.setAxis(j.axis);
    }
    // constrained modes: an orthonormal basis of the null space of Φ^T
    if (j.nv == 0) {
      j.PhiC.setIdentity();
    } else if (j.nv < 6) {
      Eigen::JacobiSVD<MatrixX<S>> svd(MatrixX<S>(j.Phi.leftCols(j.nv).transpose()), Eigen::ComputeFullV);
      j.PhiC.leftCols(6 - j.nv) = svd.matrixV().rightCols(6 - j.nv);
    }
    m.joints_.push_back(j);
    m.joint_placements_.push_back(b.placement);
    m.inertias_.push_back(b.inertia);
    m.q_index_[i] = m.nq_;
    m.v_index_[i] = m.nv_;
    m.nq_ += j.nq;
    m.nv_ += j.nv;
    m.total_mass_ += b.inertia.mass;
  }
  for (Index i = N; i-- > 0;) {
    m.subtree_end_[i] = i + 1;
    for (Index c : m.children_[i]) m.subtree_end_[i] = std::max(m.subtree_end_[i], m.subtree_end_[c]);
  }
  for (Index i = 0; i < N; ++i)
    for (int k = 0; k < m.joints_[i].nv; ++k) m.dof_joint_.push_back(i);
  // λ: a joint without DoFs (fixed) passes its parent's last DoF on to its children
  std::vector<Index> last_dof(N, -1);  // last DoF on the path from the base to body i, −1 if none
  m.dof_parent_.resize(m.nv_);
  for (Index i = 0; i < N; ++i) {
    const Index up = i == 0 ? -1 : last_dof[m.parent_[i]];
    const Index nvi = m.joints_[i].nv;
    for (Index k = 0; k < nvi; ++k) m.dof_parent_[m.v_index_[i] + k] = k == 0 ? up : m.v_index_[i] + k - 1;
    last_dof[i] = nvi > 0 ? m.v_index_[i] + nvi - 1 : up;
  }

  // force laws: the base's from its mode, joints active unless set otherwise
  m.base_mode_ = base_mode_;
  m.law_.assign(m.nv_, ForceLaw::Active);
  m.stiffness_ = VectorX<S>::Zero(m.nv_);
  m.damping_ = VectorX<S>::Zero(m.nv_);
  const ForceLaw base_law = base_mode_ == BaseMode::FreeFloating ? ForceLaw::Free
                            : base_mode_ == BaseMode::FreeFlying ? ForceLaw::Prescribed
                            : base_mode_ == BaseMode::Flexible   ? ForceLaw::SpringDamper
                                                                 : ForceLaw::Active;
  for (Index k = 0; k < m.joints_[0].nv; ++k) m.law_[k] = base_law;
  for (const LawSpec& l : laws_) {
    auto it = joint_of.find(l.joint);
    if (it == joint_of.end()) fail("force law names an unknown joint '" + l.joint + "'");
    const Index i = index_of[it->second];
    const Joint<S>& j = m.joints_[i];
    if (i == 0 && base_mode_ != BaseMode::Mobile)
      fail("joint '" + l.joint + "' is the " + toString(base_mode_) + " base: its force law follows from the base mode");
    if (l.dof >= j.nv || (j.nv == 0))
      fail("force law of joint '" + l.joint + "': DoF " + std::to_string(l.dof) + " out of range (joint has " +
           std::to_string(j.nv) + " DoF)");
    const int k0 = l.dof < 0 ? 0 : l.dof, k1 = l.dof < 0 ? j.nv : l.dof + 1;
    for (int k = k0; k < k1; ++k) {
      m.law_[m.v_index_[i] + k] = l.law;
      m.stiffness_[m.v_index_[i] + k] = l.law == ForceLaw::SpringDamper ? l.stiffness : S(0);
      m.damping_[m.v_index_[i] + k] = l.law == ForceLaw::SpringDamper ? l.damping : S(0);
    }
  }

  // rest configuration and limits
  m.q_rest_ = neutral(m);
  if (base_mode_ == BaseMode::Flexible) {
    m.base_stiffness_ = base_K_;
    m.base_damping_ = base_D_;
    const Quaternion<S> quat(base_rest_.rotationMatrix());
    m.q_rest_.template head<3>() = base_rest_.r;
    detail::writeQuaternion<S>(quat, m.q_rest_, 3);
  }
  for (const auto& [name, q0] : rest_) {
    auto it = joint_of.find(name);
    if (it == joint_of.end()) fail("rest configuration names an unknown joint '" + name + "'");
    const Index i = index_of[it->second];
    if (q0.size() != m.joints_[i].nq)
      fail("rest configuration of joint '" + name + "': expected " + std::to_string(m.joints_[i].nq) + " values, got " +
           std::to_string(q0.size()));
    m.q_rest_.segment(m.q_index_[i], q0.size()) = q0;
  }
  normalize(m, m.q_rest_);
  const S inf = std::numeric_limits<S>::infinity();
  m.lower_ = VectorX<S>::Constant(m.nq_, -inf);
  m.upper_ = VectorX<S>::Constant(m.nq_, inf);
  m.velocity_limit_ = VectorX<S>::Constant(m.nv_, inf);
  m.effort_limit_ = VectorX<S>::Constant(m.nv_, inf);
  for (const auto& [name, lim] : limits_) {
    auto it = joint_of.find(name);
    if (it == joint_of.end()) fail("limits name an unknown joint '" + name + "'");
    const Index i = index_of[it->second];
    const Joint<S>& j = m.joints_[i];
    const std::string& jname = name;  // C++17 lambdas cannot capture structured bindings (clang rejects it)
    auto check = [&](const VectorX<S>& x, Index n, const char* which) {
      if (x.size() != n)
        fail("limits of joint '" + jname + "': " + which + " needs " + std::to_string(n) + " values, got " +
             std::to_string(x.size()));
    };
    check(lim.lower, j.nq, "lower");
    check(lim.upper, j.nq, "upper");
    check(lim.velocity, j.nv, "velocity");
    check(lim.effort, j.nv, "effort");
    m.lower_.segment(m.q_index_[i], j.nq) = lim.lower;
    m.upper_.segment(m.q_index_[i], j.nq) = lim.upper;
    m.velocity_limit_.segment(m.v_index_[i], j.nv) = lim.velocity;
    m.effort_limit_.segment(m.v_index_[i], j.nv) = lim.effort;
  }

  // frames: one per body, then the declared ones
  for (Index i = 0; i < N; ++i) m.frames_.push_back(Frame<S>{m.body_names_[i], i, Transform<S>()});
  std::map<std::string, Index> frame_of;  // declared frames by name (bodies are in body_of)
  for (const FrameSpec& f : frames_) {
    if (body_of.count(f.name)) fail("frame '" + f.name + "': name already used by a body");
    if (!frame_of.emplace(f.name, static_cast<Index>(m.frames_.size())).second)
      fail("duplicate frame name '" + f.name + "'");
    auto it = body_of.find(f.body);
    if (it == body_of.end()) fail("frame '" + f.name + "': unknown body '" + f.body + "'");
    m.frames_.push_back(Frame<S>{f.name, index_of[it->second], f.placement});
    if (f.end_effector) m.end_effectors_.push_back(static_cast<Index>(m.frames_.size() - 1));
  }
  for (const std::string& name : end_effector_names_) {
    const auto fb = body_of.find(name);
    const auto fd = frame_of.find(name);
    const Index id = fb != body_of.end() ? index_of[fb->second] : fd != frame_of.end() ? fd->second : -1;
    if (id < 0) fail("end-effector names an unknown frame '" + name + "'");
    for (Index e : m.end_effectors_)
      if (e == id) fail("frame '" + name + "' is declared an end-effector twice");
    m.end_effectors_.push_back(id);
  }
  m.gravity_ = gravity_;

  // with degenerate inertias, every joint must still move some inertia: Φᵢ^T Iᶜᵢ Φᵢ ≻ 0 (composite inertia of the
  // subtree of i, at the rest configuration)
  if (allow_degenerate_ && check_joint_inertia_)
    for (Index i : jointsMovingNoInertia(m, m.q_rest_))
      fail("joint '" + m.joint_names_[i] + "' (body '" + m.body_names_[i] +
           "'): the bodies it moves have no inertia along its motion, which makes the dynamics singular");
  return m;
}

}  // namespace unidyn
