#pragma once
/// URDF import (component unidyn::urdf, with urdfdom): a file or an XML string to the unified model.
///
/// - The root link becomes the base (body 0) and its joint `root_joint`; the base mode is the caller's choice.
/// - Joint order: depth first from the root, the children of a link in urdfdom's order (by joint name, as
///   Pinocchio's parser); `q`/`v` follow it. The tree is walked iteratively: any depth that fits in memory loads.
/// - revolute, continuous → revolute (continuous: no position limits, q = θ); prismatic; floating → free
///   (q = position, quaternion x y z w); planar → planar (the joint's axis must be its z axis); fixed → merged:
///   the child's inertia is lumped into the moving body that carries it (exactly, by the parallel-axis rule) and
///   the child link stays reachable as a frame of that name.
/// - Links without <inertial> or with mass 0 and no inertia are massless, and point masses (zero rotational inertia)
///   are accepted. Inertias that are not physically consistent follow LoadOptions::inertia (io/inertia_policy.hpp:
///   keep as written with a warning, by default; repair; reject); a joint that would move no inertia is an error
///   naming it, unless the policy is repair (which bounds its body's inertia).
/// - Mimic joints are loaded as independent joints, with a warning (as Pinocchio does by default).
/// - Axes that are not unit length are normalised, with a warning; a zero axis is an error.
/// Every error is a UrdfError whose message starts with the file (or "<string>") and names the link or joint.
/// urdfdom reports parse errors through console_bridge; they are captured into the exception, not printed.
/// Before urdfdom sees the text, guards against its failure modes: rejected are XML nested deeper than kMaxXmlDepth
/// (TinyXML parses recursively and overflows the stack), joint cycles (urdfdom accepts some and leaks the model on
/// the others), '%' in numeric attributes and material names (urdfdom uses them as printf formats on errors), and
/// NUL characters (TinyXML reads past the end of the text on a cut-off UTF-8 sequence; it is also given padding):
/// io/urdf_guards.hpp.

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "unidyn/io/inertia_policy.hpp"
#include "unidyn/io/urdf_guards.hpp"
#include "unidyn/model/builder.hpp"

namespace unidyn::urdf {

class UrdfError : public ModelError {
 public:
  using ModelError::ModelError;
};

/// A joint (or one of its DoF) to make passive, with its force law.
struct PassiveJoint {
  std::string joint;
  ForceLaw law = ForceLaw::Free;
  double stiffness = 0.0;  // K, for ForceLaw::SpringDamper
  double damping = 0.0;    // D, for ForceLaw::SpringDamper
  int dof = -1;            // −1: every DoF of the joint
};

struct LoadOptions {
  BaseMode base = BaseMode::Fixed;
  Joint<double> mobile_joint = Joint<double>::planar();  // the base joint for BaseMode::Mobile
  /// BaseMode::Flexible: the base's 6 × 6 stiffness Kb and damping Db (angular rows first) and its rest pose.
  Matrix6<double> base_stiffness = Matrix6<double>::Zero(), base_damping = Matrix6<double>::Zero();
  Transform<double> base_rest;
  /// Links (or their frames) to declare as end-effectors, in this order (Model::endEffectors()).
  std::vector<std::string> end_effectors;
  std::vector<PassiveJoint> passive;
  Vector3<double> gravity = Vector3<double>::Zero();
  /// Links whose inertia is not physically consistent, joints that move no inertia: io/inertia_policy.hpp.
  InertiaPolicy inertia = InertiaPolicy::Keep;
  /// InertiaPolicy::Repair's lower bounds for the body of a joint that moves no inertia (MuJoCo's boundmass and
  /// boundinertia): its mass in kg and its principal moments about the centre of mass in kg m^2 (those of a
  /// 0.1 g body 1 cm across: small against any robot part, large enough to keep the dynamics well conditioned).
  double bound_mass = 1e-4, bound_inertia = 1e-8;
  /// Called with each warning (mimic joints, normalised axes); by default they go to std::cerr.
  std::function<void(const std::string&)> warning;
};

/// What the loader did beyond the model itself.
struct LoadReport {
  struct Mimic {
    std::string joint, mimicked;
    double multiplier, offset;
  };
  std::vector<std::string> warnings;
  std::vector<std::string> merged_links;  // links carried by fixed joints, now frames on their moving body
  std::vector<Mimic> mimics;
  std::vector<InertiaIssue> inertia;  // what the inertia policy found and did (also in warnings)
};

namespace detail {

inline Transform<double> toTransform(const ::urdf::Pose& p, const std::string& what) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  const Vector3<double> pos(p.position.x, p.position.y, p.position.z);
  validate::finite(pos, what + " position");
  validate::finite(Eigen::Vector4d(x, y, z, w), what + " rotation");
  const Quaternion<double> q(w, x, y, z);
  if (!(q.norm() > 0.5)) validate::fail(what + ": rotation quaternion has norm " + validate::num(q.norm()));
  return Transform<double>::fromPose(q.normalized().toRotationMatrix(), pos);
}

inline RigidInertia<double> toInertia(const ::urdf::Link& link, const std::string& what) {
  if (!link.inertial) return RigidInertia<double>::Zero();
  const ::urdf::Inertial& in = *link.inertial;
  const Transform<double> X = toTransform(in.origin, what + " inertial origin");
  Matrix3<double> I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  validate::finite(I, what + " inertia");
  if (!std::isfinite(in.mass)) validate::fail(what + ": mass is not finite");
  if (in.mass < 0.0) validate::fail(what + ": mass must not be negative, got " + validate::num(in.mass));
  if (in.mass == 0.0 && I.isZero(0.0)) return RigidInertia<double>::Zero();
  const Matrix3<double> R = X.rotationMatrix();
  const RigidInertia<double> M = RigidInertia<double>::fromMassComInertia(in.mass, X.r, R * I * R.transpose());
  validate::inertia(M, what, /*degenerate=*/true, /*consistent=*/false);  // physics: the policy's (Loader::addLink)
  return M;
}

inline Vector3<double> unitAxis(const ::urdf::Joint& j, const std::string& what, LoadReport& report) {
  Vector3<double> a(j.axis.x, j.axis.y, j.axis.z);
  validate::finite(a, what + " axis");
  const double n = a.norm();
  if (!(n > 1e-12)) validate::fail(what + ": axis is zero");
  if (std::abs(n - 1.0) > 1e-9) {
    report.warnings.push_back(what + ": axis " + validate::vec(a) + " is not unit length; normalised");
    a /= n;
  }
  return a;
}

struct Loader {
  const LoadOptions& opt;
  LoadReport& report;
  struct Body {
    std::string name, parent, joint_name;
    Joint<double> joint;
    Transform<double> placement;
    RigidInertia<double> inertia;
    bool limited = false;
    double lower = 0, upper = 0, velocity = 0, effort = 0;
    bool has_limits = false;
  };
  std::vector<Body> bodies;  // depth-first order, [0] = root
  struct FrameSpec {
    std::string name, body;
    Transform<double> placement;
  };
  std::vector<FrameSpec> frames;
  std::map<std::string, std::string> parent_joint;  // link → the joint that reached it from the root

  // Link `link` rides on bodies[b] with X_BL from the body frame to the link frame.
  void addLink(const ::urdf::Link& link, size_t b, const Transform<double>& X_BL) {
    const RigidInertia<double> M = linkInertiaUnderPolicy(toInertia(link, "link '" + link.name + "'"), opt.inertia,
                                                          link.name, bodies[b].name, report.inertia, report.warnings);
    bodies[b].inertia += M.transformedBack(X_BL);
    if (link.name != bodies[b].name) {
      frames.push_back({link.name, bodies[b].name, X_BL});
      report.merged_links.push_back(link.name);
    }
  }

  // Depth first from the root, a link's child joints in urdfdom's order, each joint's subtree before the next: an
  // explicit stack of the joints still to take, with the body and placement of their parent link (a recursion
  // would overflow the call stack on deep chains).
  void walk(const ::urdf::Link& root) {
    struct Todo {
      const ::urdf::Link* parent;
      const ::urdf::Joint* joint;
      size_t body;
      Transform<double> X_BL;
    };
    std::vector<Todo> todo;
    const auto push = [&](const ::urdf::Link& l, size_t b, const Transform<double>& X_BL) {
      for (auto it = l.child_joints.rbegin(); it != l.child_joints.rend(); ++it) todo.push_back({&l, it->get(), b, X_BL});
    };
    addLink(root, 0, Transform<double>());
    push(root, 0, Transform<double>());
    while (!todo.empty()) {
      const Todo t = todo.back();
      todo.pop_back();
      const ::urdf::Joint& j = *t.joint;
      const std::string jwhat = "joint '" + j.name + "'";
      ::urdf::LinkConstSharedPtr c;
      for (const auto& cl : t.parent->child_links)
        if (cl->name == j.child_link_name) c = cl;
      if (!c) validate::fail(jwhat + ": child link '" + j.child_link_name + "' not found");
      // urdfdom accepts a link with several parent joints: each would repeat its subtree (exponentially, when nested)
      if (!parent_joint.emplace(c->name, j.name).second)
        validate::fail(jwhat + ": child link '" + c->name + "' already has the parent joint '" + parent_joint[c->name] +
                       "' (a link has at most one)");
      const Transform<double> X_LJ = toTransform(j.parent_to_joint_origin_transform, jwhat + " origin");
      if (j.mimic && j.type != ::urdf::Joint::FIXED) {  // a mimic tag on a merged fixed joint has no effect
        report.mimics.push_back({j.name, j.mimic->joint_name, j.mimic->multiplier, j.mimic->offset});
        report.warnings.push_back(jwhat + " mimics '" + j.mimic->joint_name + "': loaded as an independent joint");
      }
      if (j.type == ::urdf::Joint::FIXED) {
        addLink(*c, t.body, X_LJ * t.X_BL);
        push(*c, t.body, X_LJ * t.X_BL);
        continue;
      }
      Body nb;
      nb.name = c->name;
      nb.parent = bodies[t.body].name;
      nb.joint_name = j.name;
      nb.placement = X_LJ * t.X_BL;
      switch (j.type) {
        case ::urdf::Joint::REVOLUTE:
        case ::urdf::Joint::CONTINUOUS: nb.joint = Joint<double>::revolute(unitAxis(j, jwhat, report)); break;
        case ::urdf::Joint::PRISMATIC: nb.joint = Joint<double>::prismatic(unitAxis(j, jwhat, report)); break;
        case ::urdf::Joint::FLOATING: nb.joint = Joint<double>::free(); break;
        case ::urdf::Joint::PLANAR: {
          const Vector3<double> a = unitAxis(j, jwhat, report);
          if (std::abs(a.z() - 1.0) > 1e-9)
            validate::fail(jwhat + ": planar joints are supported with axis (0 0 1) only, got " + validate::vec(a));
          nb.joint = Joint<double>::planar();
          break;
        }
        default: validate::fail(jwhat + ": unknown joint type");
      }
      if (j.limits && (j.type == ::urdf::Joint::REVOLUTE || j.type == ::urdf::Joint::PRISMATIC ||
                       j.type == ::urdf::Joint::CONTINUOUS)) {
        nb.has_limits = true;
        nb.limited = j.type != ::urdf::Joint::CONTINUOUS;
        nb.lower = j.limits->lower;
        nb.upper = j.limits->upper;
        nb.velocity = j.limits->velocity;
        nb.effort = j.limits->effort;
      }
      bodies.push_back(nb);
      addLink(*c, bodies.size() - 1, Transform<double>());
      push(*c, bodies.size() - 1, Transform<double>());
    }
  }

  // The model, with the inertia policy's last rule: joints that move no inertia are an error, or under repair
  // their bodies are bounded (boundInertia) and the model built again.
  Model<double> build() {
    Model<double> m = buildOnce();
    const std::vector<Index> singular = jointsMovingNoInertia(m, neutral(m));
    if (singular.empty()) return m;
    if (opt.inertia != InertiaPolicy::Repair) validate::fail(movesNoInertia(m, singular[0]));
    for (Index i : singular) {
      for (Body& bd : bodies) {
        if (bd.name != m.bodyName(i)) continue;
        bd.inertia = boundInertia(bd.inertia, opt.bound_mass, opt.bound_inertia);
        const std::string problem = "the bodies it moves have no inertia along its motion (singular dynamics)";
        const std::string action = "bounded: body '" + bd.name + "' now has mass " + validate::num(bd.inertia.mass) +
                                   " kg, principal moments " + validate::vec(principalMoments(bd.inertia).eigenvalues()) +
                                   " kg m^2 (LoadOptions bound_mass, bound_inertia)";
        report.warnings.push_back("joint '" + m.jointName(i) + "' (body '" + bd.name + "'): " + problem + "; " + action);
        report.inertia.push_back({"", m.jointName(i), bd.name, problem, action, report.warnings.back()});
      }
    }
    return buildOnce(/*check_joints=*/true);
  }

  Model<double> buildOnce(bool check_joints = false) {
    ModelBuilder<double> b;
    b.allowDegenerateInertias();
    b.allowInconsistentInertias(opt.inertia == InertiaPolicy::Keep);  // a lumped body holds its links' violations
    b.checkJointInertia(check_joints);
    const Body& root = bodies[0];
    b.setBase(root.name, root.inertia, opt.base, opt.mobile_joint, "root_joint");
    const double inf = std::numeric_limits<double>::infinity();
    for (size_t k = 1; k < bodies.size(); ++k) {
      const Body& bd = bodies[k];
      b.addBody(bd.name, bd.parent, bd.joint_name, bd.joint, bd.placement, bd.inertia);
      if (bd.has_limits) {
        const auto one = [](double x) { return VectorX<double>::Constant(1, x); };
        b.setLimits(bd.joint_name, one(bd.limited ? bd.lower : -inf), one(bd.limited ? bd.upper : inf),
                    one(bd.velocity), one(bd.effort));
      }
    }
    for (const FrameSpec& f : frames) b.addFrame(f.name, f.body, f.placement);
    for (const PassiveJoint& p : opt.passive) b.setForceLaw(p.joint, p.law, p.stiffness, p.damping, p.dof);
    if (opt.base == BaseMode::Flexible) b.setBaseSpring(opt.base_stiffness, opt.base_damping, opt.base_rest);
    for (const std::string& f : opt.end_effectors) b.addEndEffector(f);
    b.setGravity(opt.gravity);
    return b.build();
  }
};

}  // namespace detail

/// Load a model from URDF text. `source` names the text in error messages (a file path, or "<string>").
inline Model<double> loadModelFromString(const std::string& xml, const LoadOptions& options = {},
                                         LoadReport* report = nullptr, const std::string& source = "<string>") {
  LoadReport local;
  LoadReport& rep = report ? *report : local;
  rep = LoadReport();
  try {
    if (detail::xmlNestingDepth(xml) > kMaxXmlDepth)
      throw UrdfError("unidyn: " + source + ": invalid URDF: XML elements nested more than " + std::to_string(kMaxXmlDepth) +
                      " deep");
    // TinyXML takes a UTF-8 lead byte's whole sequence without looking for the end of the text, so a sequence cut
    // short by the terminator made it read (and parse) past the end of the buffer. XML has no NUL characters: reject
    // them, and give TinyXML a copy padded with NULs (a sequence is at most 4 bytes), where it stops.
    const size_t nul = xml.find('\0');
    if (nul != std::string::npos)
      throw UrdfError("unidyn: " + source + ": invalid URDF: NUL character at byte " + std::to_string(nul));
    const std::string text = xml + std::string(4, '\0');
    const std::string problem = detail::urdfdomPrecheck(text);
    if (!problem.empty()) throw UrdfError("unidyn: " + source + ": invalid URDF: " + problem);
    ::urdf::ModelInterfaceSharedPtr urdf;
    {
      detail::CaptureLog log;
      try {
        urdf = ::urdf::parseURDF(text);
      } catch (const std::exception& e) {
        throw UrdfError("unidyn: " + source + ": invalid URDF: " + e.what());
      }
      if (!urdf)
        throw UrdfError("unidyn: " + source + ": invalid URDF: " + (log.messages().empty() ? "urdfdom rejected it" : log.messages()));
    }
    const ::urdf::LinkConstSharedPtr root = urdf->getRoot();
    if (!root) throw UrdfError("unidyn: " + source + ": invalid URDF: no root link");
    detail::Loader loader{options, rep, {}, {}, {}};
    loader.bodies.push_back(detail::Loader::Body{root->name, "", "root_joint", Joint<double>::fixed(), Transform<double>(),
                                                 RigidInertia<double>::Zero()});
    // urdfdom's links own their children (shared_ptr): destroying a deep chain would recurse once per link. Every
    // link is also owned by links_, so cutting the child lists (on every exit) lets each go on its own.
    struct CutLinks {
      ::urdf::ModelInterface& m;
      ~CutLinks() {
        for (auto& named : m.links_) named.second->child_links.clear();
      }
    } cut{*urdf};
    loader.walk(*root);
    Model<double> model = loader.build();
    for (const std::string& w : rep.warnings) {
      if (options.warning) options.warning(source + ": " + w);
      else std::cerr << "unidyn: warning: " << source << ": " << w << "\n";
    }
    return model;
  } catch (const UrdfError&) {
    throw;
  } catch (const ModelError& e) {
    // "unidyn: <what>: <problem>" → "unidyn: <source>: <what>: <problem>"
    std::string msg = e.what();
    const std::string prefix = "unidyn: ";
    if (msg.compare(0, prefix.size(), prefix) == 0) msg = msg.substr(prefix.size());
    throw UrdfError("unidyn: " + source + ": " + msg);
  }
}

/// Load a model from a URDF file.
inline Model<double> loadModel(const std::string& path, const LoadOptions& options = {}, LoadReport* report = nullptr) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw UrdfError("unidyn: " + path + ": is a directory, not a URDF file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UrdfError("unidyn: " + path + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw UrdfError("unidyn: " + path + ": cannot read file");
  return loadModelFromString(ss.str(), options, report, path);
}

}  // namespace unidyn::urdf
