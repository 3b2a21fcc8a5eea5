#pragma once
/// URDF import (component unidyn::urdf, with urdfdom): a file or an XML string to the unified model.
///
/// - The root link becomes the base (body 0) and its joint `root_joint`; the base mode is the caller's choice.
/// - Joint order: depth first from the root, the children of a link in urdfdom's order (by joint name, as
///   Pinocchio's parser); `q`/`v` follow it.
/// - revolute, continuous → revolute (continuous: no position limits, q = θ); prismatic; floating → free
///   (q = position, quaternion x y z w); planar → planar (the joint's axis must be its z axis); fixed → merged:
///   the child's inertia is lumped into the moving body that carries it (exactly, by the parallel-axis rule) and
///   the child link stays reachable as a frame of that name.
/// - Links without <inertial> are massless, and point masses (zero rotational inertia) are accepted; a model in
///   which a joint would then move no inertia is rejected, naming the joint.
/// - Mimic joints are loaded as independent joints, with a warning (as Pinocchio does by default).
/// - Axes that are not unit length are normalised, with a warning; a zero axis is an error.
/// Every error is a UrdfError whose message starts with the file (or "<string>") and names the link or joint.
/// urdfdom reports parse errors through console_bridge; they are captured into the exception, not printed.
/// Before urdfdom sees the text, guards against its failure modes: rejected are XML nested deeper than kMaxXmlDepth
/// (TinyXML parses recursively and overflows the stack), joint cycles (urdfdom accepts some and leaks the model on
/// the others), '%' in numeric attributes and material names (urdfdom uses them as printf formats on errors), and
/// NUL characters (TinyXML reads past the end of the text on a cut-off UTF-8 sequence; it is also given padding).

#include <console_bridge/console.h>
#include <tinyxml.h>  // urdfdom 3's XML parser (its CMake target links it)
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
};

/// Deepest element nesting accepted (TinyXML recurses once per level; URDFs nest about 5 deep).
constexpr size_t kMaxXmlDepth = 256;

namespace detail {

// An upper bound of the element nesting depth TinyXML reaches parsing `s`: start tags that are not self-closing
// ("<" + letter, '_' or a non-ASCII byte, up to ">" outside quoted values) open a level, end tags close one;
// comments, CDATA and other "<" constructs are skipped the way TinyXML skips them.
inline size_t xmlNestingDepth(const std::string& s) {
  size_t depth = 0, deepest = 0, i = 0;
  const size_t n = s.size();
  const auto skipPast = [&](const char* end, size_t from) {
    const size_t e = s.find(end, from);
    return e == std::string::npos ? n : e + std::char_traits<char>::length(end);
  };
  while ((i = s.find('<', i)) != std::string::npos) {
    const unsigned char c = i + 1 < n ? static_cast<unsigned char>(s[i + 1]) : 0;
    if (s.compare(i, 4, "<!--") == 0) {
      i = skipPast("-->", i + 4);
    } else if (s.compare(i, 9, "<![CDATA[") == 0) {
      i = skipPast("]]>", i + 9);
    } else if (c == '/') {
      if (depth > 0) --depth;
      i += 2;
    } else if (std::isalpha(c) || c == '_' || c >= 127) {
      size_t j = i + 1;
      char quote = 0;
      for (; j < n; ++j) {
        if (quote) {
          if (s[j] == quote) quote = 0;
        } else if (s[j] == '"' || s[j] == '\'') {
          quote = s[j];
        } else if (s[j] == '>') {
          break;
        }
      }
      if (!(j < n && s[j - 1] == '/')) deepest = std::max(deepest, ++depth);
      i = j;
    } else {
      i = skipPast(">", i + 1);  // declaration, DOCTYPE, anything else TinyXML reads as "unknown"
    }
  }
  return deepest;
}

// What urdfdom 3 would mishandle in `xml`, as an error message ("" if nothing), checked on TinyXML's parse of it:
// - a cycle of joints (parent link → child link). urdfdom links each link to its children by shared_ptr, so a cycle
//   is a reference cycle: it accepts some (a link its own parent, a cycle the root does not reach) and leaks the
//   parsed model when it rejects the URDF for another reason.
// - '%' in a numeric attribute of a link, joint or material, or in a material name. On a parse error urdfdom passes
//   such text to console_bridge as the printf format ("%n" writes through a garbage pointer). A numeric value with a
//   '%' is invalid anyway.
inline std::string urdfdomPrecheck(const std::string& xml) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (!robot) return "";
  static const std::set<std::string> numeric{
      "xyz", "rpy", "value", "size", "radius", "length", "scale", "rgba", "ixx", "ixy", "ixz", "iyy", "iyz", "izz",
      "lower", "upper", "effort", "velocity", "damping", "friction", "soft_lower_limit", "soft_upper_limit",
      "k_position", "k_velocity", "rising", "falling", "multiplier", "offset"};
  for (const TiXmlElement* top = robot->FirstChildElement(); top; top = top->NextSiblingElement()) {
    const std::string kind = top->ValueStr();
    if (kind != "link" && kind != "joint" && kind != "material") continue;
    std::vector<const TiXmlElement*> todo{top};  // depth-first over the subtree (at most kMaxXmlDepth deep)
    while (!todo.empty()) {
      const TiXmlElement* e = todo.back();
      todo.pop_back();
      for (const TiXmlAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
        const std::string name = a->Name(), value = a->Value();
        if (value.find('%') == std::string::npos) continue;
        if (numeric.count(name) || (e->ValueStr() == "material" && name == "name"))
          return "'%' in attribute '" + name + "' of <" + e->ValueStr() + "> (\"" + value + "\") is not supported";
      }
      for (const TiXmlElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) todo.push_back(c);
    }
  }
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> children;  // link → (joint, child link)
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const TiXmlElement* p = j->FirstChildElement("parent");
    const TiXmlElement* c = j->FirstChildElement("child");
    const char* name = j->Attribute("name");
    const char* parent = p ? p->Attribute("link") : nullptr;
    const char* child = c ? c->Attribute("link") : nullptr;
    if (name && parent && child) children[parent].emplace_back(name, child);
  }
  std::map<std::string, int> state;  // 1: on the depth-first path, 2: done
  for (const auto& start : children) {
    if (state[start.first]) continue;
    state[start.first] = 1;
    std::vector<std::pair<std::string, size_t>> path{{start.first, 0}};
    while (!path.empty()) {
      const std::string link = path.back().first;
      const size_t k = path.back().second++;
      const auto it = children.find(link);
      if (it == children.end() || k >= it->second.size()) {
        state[link] = 2;
        path.pop_back();
        continue;
      }
      const std::string& child = it->second[k].second;
      int& st = state[child];
      if (st == 1) return "joint '" + it->second[k].first + "' closes a cycle (the joints must form a tree)";
      if (st == 0) {
        st = 1;
        path.emplace_back(child, 0);
      }
    }
  }
  return "";
}

// Collects console_bridge messages while alive (urdfdom logs its parse errors there) and restores the
// previous handler afterwards. console_bridge's handler is process-global: do not load from two threads at once.
class CaptureLog : public console_bridge::OutputHandler {
 public:
  CaptureLog() { console_bridge::useOutputHandler(this); }
  ~CaptureLog() override { console_bridge::restorePreviousOutputHandler(); }
  CaptureLog(const CaptureLog&) = delete;
  CaptureLog& operator=(const CaptureLog&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages_ += (messages_.empty() ? "" : "; ") + text;
  }
  const std::string& messages() const { return messages_; }

 private:
  std::string messages_;
};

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
  validate::inertia(M, what, /*degenerate=*/true);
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
  void visit(const ::urdf::Link& link, size_t b, const Transform<double>& X_BL) {
    const std::string lwhat = "link '" + link.name + "'";
    bodies[b].inertia += toInertia(link, lwhat).transformedBack(X_BL);
    if (link.name != bodies[b].name) {
      frames.push_back({link.name, bodies[b].name, X_BL});
      report.merged_links.push_back(link.name);
    }
    for (const auto& jp : link.child_joints) {
      const ::urdf::Joint& j = *jp;
      const std::string jwhat = "joint '" + j.name + "'";
      ::urdf::LinkConstSharedPtr c;
      for (const auto& cl : link.child_links)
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
        visit(*c, b, X_LJ * X_BL);
        continue;
      }
      Body nb;
      nb.name = c->name;
      nb.parent = bodies[b].name;
      nb.joint_name = j.name;
      nb.placement = X_LJ * X_BL;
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
      visit(*c, bodies.size() - 1, Transform<double>());
    }
  }

  Model<double> build() {
    ModelBuilder<double> b;
    b.allowDegenerateInertias();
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
    loader.visit(*root, 0, Transform<double>());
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
