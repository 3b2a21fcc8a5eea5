// `unidyn info ROBOT.urdf [--base MODE] [--inertia POLICY] [--json]`: load a URDF and describe the model it becomes — sizes, base,
// mass, the joints with their coordinates, force laws and limits, the frames, mimic joints and loader warnings.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli.hpp"
#include "unidyn/io/urdf.hpp"

namespace unidyn::cli {
namespace {

using Json = nlohmann::ordered_json;  // keys in the order written: the output reads top-down

constexpr const char* kUsage =
    "usage: unidyn info ROBOT.urdf [--base MODE] [--inertia keep|repair|reject] [--json]\n"
    "\n"
    "Load a URDF file and describe the unidyn model it becomes: bodies, nq, nv, base mode, total mass, gravity;\n"
    "the joints in model order with type, q and v index and width, force law per DoF and limits; the frames\n"
    "(bodies and the links merged into them by fixed joints); mimic joints and loader warnings.\n"
    "\n"
    "options:\n"
    "  --base MODE   how the root link is joined to the world: fixed (default), free-floating, free-flying,\n"
    "                flexible, or mobile (planar base joint)\n"
    "  --inertia POLICY  links whose inertia is not physically consistent (relative to its trace: rounding\n"
    "                never counts): keep (default) loads them as written, as Pinocchio does, with a warning each;\n"
    "                repair replaces each by the nearest consistent inertia and gives a body that a joint moves\n"
    "                without any inertia a small bound (1e-4 kg, 1e-8 kg m^2); reject refuses the file. A joint\n"
    "                that moves no inertia is an error unless repair. Warnings and changes go to stderr too.\n"
    "  --json        print one JSON object instead of tables (infinite limits are null)\n"
    "  -h, --help    print this help\n"
    "\n"
    "Joint types are the model's: URDF continuous joints are revolute joints without position limits, floating\n"
    "joints are free joints, fixed joints are merged (their child links become frames). The base joint is\n"
    "named root_joint.\n";

struct InfoArgs {
  std::string path;
  BaseMode base = BaseMode::Fixed;
  InertiaPolicy inertia = InertiaPolicy::Keep;
  bool json = false;
};

InfoArgs parseInfoArgs(const std::vector<std::string>& args) {
  const ParsedArgs p = parseArgs(args, {{"--base", true}, {"--inertia", true}, {"--json", false}});
  InfoArgs a;
  a.path = onePositional(p, "the URDF file");
  if (const auto base = p.value("--base")) a.base = parseBaseMode(*base);
  if (const auto inertia = p.value("--inertia")) a.inertia = parseInertiaPolicy(*inertia);
  a.json = p.has("--json");
  return a;
}

// ---- what both outputs share -------------------------------------------------------------------------------

using Loaded = LoadedModel;  // the loader's warnings are in the report: both outputs list them

Loaded load(const InfoArgs& args) { return loadUrdf(args.path, args.base, Vector3<double>::Zero(), args.inertia); }

/// Orientation of frame B in A (the axes of B in A-coordinates) as URDF roll, pitch, yaw: R = Rz(y) Ry(p) Rx(r).
Vector3<double> rollPitchYaw(const Matrix3<double>& R) {
  const double cp = std::hypot(R(0, 0), R(1, 0));
  const double pitch = std::atan2(-R(2, 0), cp);
  Vector3<double> rpy(std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0)));
  if (cp < 1e-10) rpy = {0.0, pitch, std::atan2(-R(0, 1), R(1, 1))};  // pitch = ±π/2: only roll ∓ yaw is defined
  return rpy + Vector3<double>::Zero();  // + 0: no -0
}

/// Orientation of frame B in A as a unit quaternion with w ≥ 0.
Quaternion<double> orientation(const Transform<double>& X_AB) {
  Quaternion<double> q(X_AB.rotationMatrix());
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

/// A frame is a body's own frame, a link merged into a body by a fixed joint, or another declared frame.
enum class FrameKind { Body, MergedLink, Declared };

FrameKind frameKind(const Loaded& m, Index f) {
  const Frame<double>& fr = m.model.frame(f);
  if (f < m.model.bodies() && fr.name == m.model.bodyName(fr.body)) return FrameKind::Body;
  return contains(m.report.merged_links, fr.name) ? FrameKind::MergedLink : FrameKind::Declared;
}

const char* kindName(FrameKind k, bool json) {
  switch (k) {
    case FrameKind::Body: return "body";
    case FrameKind::MergedLink: return json ? "merged_link" : "merged link";
    case FrameKind::Declared: return "frame";
  }
  return "unknown";
}

Index activeDofs(const Model<double>& model) {
  Index n = 0;
  for (Index k = 0; k < model.nv(); ++k) n += model.isActive(k) ? 1 : 0;
  return n;
}

// ---- --json ------------------------------------------------------------------------------------------------

/// A number, or null where it is not finite (JSON has no NaN or infinity).
Json number(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }

template <typename Derived>
Json numbers(const Eigen::DenseBase<Derived>& v) {
  Json a = Json::array();
  for (Index k = 0; k < v.size(); ++k) a.push_back(number(double(v[k])));
  return a;
}

Json describeJson(const Loaded& m, const std::string& path) {
  const Model<double>& model = m.model;
  const Index active = activeDofs(model);

  Json joints = Json::array();
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<double>& j = model.joint(i);
    Json laws = Json::array(), is_active = Json::array();
    for (int k = 0; k < j.nv; ++k) {
      laws.push_back(toString(model.forceLaw(model.vIndex(i) + k)));
      is_active.push_back(model.isActive(model.vIndex(i) + k));
    }
    Json o;
    o["name"] = model.jointName(i);
    o["type"] = toString(j.type);
    o["q_index"] = model.qIndex(i);
    o["nq"] = j.nq;
    o["v_index"] = model.vIndex(i);
    o["nv"] = j.nv;
    o["body"] = model.bodyName(i);
    o["parent_body"] = i == 0 ? Json(nullptr) : Json(model.bodyName(model.parent(i)));
    if (j.hasAxis()) o["axis"] = numbers(j.axis);
    if (j.hasPitch()) o["pitch"] = number(j.pitch);
    o["force_laws"] = laws;
    o["active"] = is_active;
    o["lower"] = numbers(model.lowerLimits().segment(model.qIndex(i), j.nq));
    o["upper"] = numbers(model.upperLimits().segment(model.qIndex(i), j.nq));
    o["velocity_limit"] = numbers(model.velocityLimits().segment(model.vIndex(i), j.nv));
    o["effort_limit"] = numbers(model.effortLimits().segment(model.vIndex(i), j.nv));
    joints.push_back(o);
  }

  Json frames = Json::array();
  for (Index f = 0; f < model.frames(); ++f) {
    const Frame<double>& fr = model.frame(f);
    const Quaternion<double> q = orientation(fr.placement);
    const FrameKind kind = frameKind(m, f);
    Json o;
    o["name"] = fr.name;
    o["body"] = model.bodyName(fr.body);
    o["kind"] = kindName(kind, /*json=*/true);
    o["merged_link"] = kind == FrameKind::MergedLink;
    o["position"] = numbers(fr.placement.position());
    o["quaternion"] = numbers(q.coeffs());  // Eigen's coefficient order: x y z w
    o["rpy"] = numbers(rollPitchYaw(fr.placement.rotationMatrix()));
    frames.push_back(o);
  }

  Json mimic = Json::array();
  for (const auto& mm : m.report.mimics)
    mimic.push_back(Json{{"joint", mm.joint}, {"mimicked", mm.mimicked}, {"multiplier", number(mm.multiplier)},
                         {"offset", number(mm.offset)}});

  Json out;
  out["file"] = path;
  out["bodies"] = model.bodies();
  out["nq"] = model.nq();
  out["nv"] = model.nv();
  out["base"] = toString(model.baseMode());
  out["base_body"] = model.bodyName(0);
  out["base_joint"] = model.jointName(0);
  out["base_dofs"] = model.baseDofs();
  out["active_dofs"] = active;
  out["passive_dofs"] = model.nv() - active;
  out["mass"] = number(model.totalMass());
  out["gravity"] = numbers(model.gravity());
  out["joints"] = joints;
  out["frames"] = frames;
  out["merged_links"] = m.report.merged_links;
  out["mimic"] = mimic;
  out["warnings"] = m.report.warnings;
  return out;
}

// ---- tables ------------------------------------------------------------------------------------------------

/// A limit for people: "none" where infinite.
std::string limit(double x) { return std::isfinite(x) ? formatNumber(x) : "none"; }

/// The limits of one joint's coordinates (or DoFs): "-" for none at all, "none" if all are infinite, otherwise
/// the values, comma-separated.
template <typename Derived>
std::string limits(const Eigen::DenseBase<Derived>& v) {
  if (v.size() == 0) return "-";
  bool any = false;
  std::string s;
  for (Index k = 0; k < v.size(); ++k) {
    any = any || std::isfinite(double(v[k]));
    s += (k ? "," : "") + limit(double(v[k]));
  }
  return any ? s : "none";
}

/// The force laws of joint i's DoFs: one name if they agree, otherwise comma-separated; "-" without DoF.
std::string forceLaws(const Model<double>& model, Index i) {
  const int nv = model.joint(i).nv;
  if (nv == 0) return "-";
  std::string all;
  bool same = true;
  for (int k = 0; k < nv; ++k) {
    const ForceLaw law = model.forceLaw(model.vIndex(i) + k);
    same = same && law == model.forceLaw(model.vIndex(i));
    all += (k ? "," : "") + std::string(toString(law));
  }
  return same ? toString(model.forceLaw(model.vIndex(i))) : all;
}

template <typename Derived>
std::string vector3(const Eigen::DenseBase<Derived>& v) {
  std::string s;
  for (Index k = 0; k < v.size(); ++k) s += (k ? " " : "") + formatNumber(std::abs(v[k]) < 1e-12 ? 0.0 : v[k]);
  return s;
}

void printTables(const Loaded& m, const std::string& path, std::ostream& os) {
  const Model<double>& model = m.model;
  const Index active = activeDofs(model);

  Table summary({"file", path});
  summary.addRow({"bodies", std::to_string(model.bodies()) + " (base '" + model.bodyName(0) + "' and " +
                                std::to_string(model.bodies() - 1) + " moving)"});
  summary.addRow({"nq, nv", std::to_string(model.nq()) + ", " + std::to_string(model.nv())});
  summary.addRow({"base", std::string(toString(model.baseMode())) + " (joint '" + model.jointName(0) + "': " +
                              toString(model.joint(0).type) + ", " + std::to_string(model.baseDofs()) + " DoF)"});
  summary.addRow({"DoFs", std::to_string(active) + " active, " + std::to_string(model.nv() - active) + " passive"});
  summary.addRow({"mass", formatNumber(model.totalMass()) + " kg"});
  summary.addRow({"gravity", vector3(model.gravity()) + " m/s^2"});
  summary.print(os, "");

  os << "\njoints (" << model.bodies() << "; q, v: index of the first coordinate; nq, nv: how many)\n";
  Table joints({"#", "joint", "type", "body", "parent", "q", "nq", "v", "nv", "force law", "lower", "upper",
                "velocity", "effort"});
  for (Index i = 0; i < model.bodies(); ++i) {
    const Joint<double>& j = model.joint(i);
    joints.addRow({std::to_string(i), model.jointName(i), toString(j.type), model.bodyName(i),
                   i == 0 ? "-" : model.bodyName(model.parent(i)),  //
                   std::to_string(model.qIndex(i)), std::to_string(j.nq), std::to_string(model.vIndex(i)),
                   std::to_string(j.nv), forceLaws(model, i),
                   limits(model.lowerLimits().segment(model.qIndex(i), j.nq)),
                   limits(model.upperLimits().segment(model.qIndex(i), j.nq)),
                   limits(model.velocityLimits().segment(model.vIndex(i), j.nv)),
                   limits(model.effortLimits().segment(model.vIndex(i), j.nv))});
  }
  joints.print(os);

  os << "\nframes (" << model.frames() << "; placement in the body frame: position, roll pitch yaw)\n";
  Table frames({"frame", "body", "kind", "position", "rpy"});
  for (Index f = 0; f < model.frames(); ++f) {
    const Frame<double>& fr = model.frame(f);
    frames.addRow({fr.name, model.bodyName(fr.body), kindName(frameKind(m, f), /*json=*/false),
                   vector3(fr.placement.position()),
                   vector3(rollPitchYaw(fr.placement.rotationMatrix()))});
  }
  frames.print(os);

  os << "\nmimic joints (" << m.report.mimics.size()
     << (m.report.mimics.empty() ? ")\n" : "; loaded as independent joints)\n");
  for (const auto& mm : m.report.mimics)
    os << "  " << mm.joint << " = " << formatNumber(mm.multiplier) << " * " << mm.mimicked << " + "
       << formatNumber(mm.offset) << "\n";

  os << "\nwarnings (" << m.report.warnings.size() << ")\n";
  for (const std::string& w : m.report.warnings) os << "  " << w << "\n";
}

int runInfo(const std::vector<std::string>& argv) {
  const InfoArgs args = parseInfoArgs(argv);
  const Loaded m = load(args);
  for (const urdf::InertiaIssue& issue : m.report.inertia)  // what the inertia policy kept or changed: on stderr too
    std::cerr << "unidyn info: warning: " << args.path << ": " << issue.message << "\n";
  if (args.json) {
    // invalid UTF-8 in names is replaced rather than thrown on
    std::cout << describeJson(m, args.path).dump(2, ' ', false, Json::error_handler_t::replace) << "\n";
  } else {
    printTables(m, args.path, std::cout);
  }
  std::cout.flush();
  return std::cout ? kExitOk : kExitFailure;
}

}  // namespace

const Subcommand info_command{"info", "describe the model a URDF file becomes", kUsage, &runInfo};

}  // namespace unidyn::cli
