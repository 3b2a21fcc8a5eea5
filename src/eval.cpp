// `unidyn eval ROBOT.urdf --state STATE.json [--base MODE] [--gravity GX GY GZ] [--frames A,B]`: the dynamics
// quantities of one state — M, nle, forward and inverse dynamics, momentum, centre of mass, kinetic energy, the
// reduced operators of the default partition (algorithm/reduced.hpp) and frame placements, Jacobians and
// generalized Jacobians — as one JSON object.
//
// The state file is judged strictly: a typo in a key, a vector one entry short or a quaternion that is not one
// would otherwise produce plausible numbers for a different question.

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "unidyn/algorithm/aba.hpp"
#include "unidyn/algorithm/crba.hpp"
#include "unidyn/algorithm/energy.hpp"
#include "unidyn/algorithm/jacobian.hpp"
#include "unidyn/algorithm/kinematics.hpp"
#include "unidyn/algorithm/reduced.hpp"
#include "unidyn/algorithm/rnea.hpp"
#include "unidyn/model/partition.hpp"

namespace unidyn::cli {
namespace {

using Json = nlohmann::ordered_json;  // output keys in the order written
using Eigen::MatrixXd;
using Eigen::VectorXd;

/// How far from 1 a quaternion's norm may be; within it, the quaternion is normalised before use. Wider than
/// rounding (a quaternion printed with 6–7 digits passes), far narrower than any real rotation error.
constexpr double kQuaternionTolerance = 1e-6;

constexpr const char* kUsage =
    "usage: unidyn eval ROBOT.urdf --state STATE.json [--base MODE] [--gravity GX GY GZ] [--frames A,B,...]\n"
    "                   [--inertia keep|repair|reject]\n"
    "\n"
    "Load a URDF file, evaluate the dynamics at one state and print one JSON object:\n"
    "  nq, nv, base, gravity   the model evaluated (gravity in m/s^2, world coordinates)\n"
    "  M                       the generalized inertia, nv x nv, a list of rows\n"
    "  nle                     nonlinear effects C(q, v) v + g(q), nv\n"
    "  qdd                     forward dynamics M^-1 (tau - nle), nv         (when the state has tau)\n"
    "  tau                     inverse dynamics M qdd + nle, nv               (when the state has qdd)\n"
    "  momentum                total spatial momentum, world coordinates, about the world origin, angular first\n"
    "  com                     centre of mass in the world, 3 (null if the model has no mass)\n"
    "  kinetic_energy          1/2 v^T M v\n"
    "  active_dofs             the velocity indices of the active DoFs, increasing: the column order of the\n"
    "                          reduced keys (d of them). The passive DoFs are the base's and those of joints whose\n"
    "                          force law is not active (the default partition)\n"
    "  passive_dofs            the velocity indices of the passive DoFs, increasing (the base's DoFs first)\n"
    "  M_reduced               the reduced inertia over the active DoFs, d x d: the Schur complement\n"
    "                          Ma - Map^T Mp^-1 Map of M (= M itself with --base fixed and no passive joints)\n"
    "  disturbance_jacobian    Mp^-1 Map, one row per passive DoF in v order (the base's DoFs, then any passive\n"
    "                          joints' DoFs) x d; an empty list of rows when nothing is passive (--base fixed)\n"
    "  frames                  for each --frames name, in the order given: position (3, world), rotation (3 x 3,\n"
    "                          world from frame), jacobian (6 x nv, world-aligned axes at the frame origin,\n"
    "                          angular rows first) and generalized_jacobian (6 x d, the same axes and rows:\n"
    "                          jacobian's active columns - its passive columns x disturbance_jacobian)\n"
    "M_reduced, disturbance_jacobian and each generalized_jacobian are null, with a warning, where the passive DoFs\n"
    "cannot be eliminated (Mp or the reduced inertia not positive definite at q).\n"
    "\n"
    "STATE.json is one object with the keys q (nq numbers) and v (nv numbers), and optionally tau and qdd (nv\n"
    "each), in the order `unidyn info ROBOT.urdf --json` reports. With a 6-DoF base (free-floating, free-flying,\n"
    "flexible) q starts with the base position in world coordinates and its orientation as a unit quaternion\n"
    "x y z w; v starts with the base twist in base coordinates, angular first; tau with the base wrench in base\n"
    "coordinates, moment first; qdd with the derivative of v. tau is the whole generalized force: force laws of\n"
    "passive DoFs (springs, dampers) are not added. Quaternions (of the base and of any floating joint) must have\n"
    "unit norm within 1e-6, and are normalised before use. Any other key is an error.\n"
    "\n"
    "options:\n"
    "  --state FILE        the state (required)\n"
    "  --base MODE         how the root link is joined to the world: fixed (default), free-floating,\n"
    "                      free-flying, flexible, or mobile (planar base joint)\n"
    "  --gravity GX GY GZ  gravity in world coordinates, m/s^2 (default 0 0 0, as the URDF loader: space\n"
    "                      systems); e.g. --gravity 0 0 -9.81\n"
    "  --frames A,B,...    frames to report, by name (links, including those merged by fixed joints; see\n"
    "                      `unidyn info ROBOT.urdf`)\n"
    "  --inertia POLICY    inconsistent link inertias: keep (default), repair or reject (see `unidyn info --help`)\n"
    "  -h, --help          print this help\n"
    "\n"
    "Numbers are printed with enough digits to read back the same doubles. Exit status: 1 when the model or the\n"
    "state is invalid (a missing, malformed, mis-sized or non-finite entry, an unknown frame) or a result is not\n"
    "finite, each named in the message; 2 for a wrong command line.\n";

struct EvalArgs {
  std::string urdf, state;
  BaseMode base = BaseMode::Fixed;
  Vector3<double> gravity = urdf::LoadOptions().gravity;
  std::vector<std::string> frames;
  InertiaPolicy inertia = InertiaPolicy::Keep;
};

EvalArgs parseEvalArgs(const std::vector<std::string>& args) {
  const ParsedArgs p =
      parseArgs(args, {{"--state", true}, {"--base", true}, {"--gravity", true, 3}, {"--frames", true}, {"--inertia", true}});
  for (const char* option : {"--state", "--base", "--gravity", "--frames", "--inertia"}) requireAtMostOnce(p, option);
  EvalArgs a;
  a.urdf = onePositional(p, "the URDF file");
  const auto state = p.value("--state");
  if (!state) throw UsageError("missing --state STATE.json");
  if (state->empty()) throw UsageError("empty --state file name");
  a.state = *state;
  if (const auto base = p.value("--base")) a.base = parseBaseMode(*base);
  if (const auto inertia = p.value("--inertia")) a.inertia = parseInertiaPolicy(*inertia);
  if (const auto g = p.valueList("--gravity"))
    for (int k = 0; k < 3; ++k) a.gravity[k] = parseNumber((*g)[static_cast<size_t>(k)], "--gravity value");
  if (const auto frames = p.value("--frames")) {
    std::set<std::string> seen;
    std::stringstream list(*frames);
    for (std::string name; std::getline(list, name, ',');) {
      if (name.empty()) throw UsageError("empty frame name in --frames '" + *frames + "'");
      if (!seen.insert(name).second) throw UsageError("frame '" + name + "' given twice in --frames");
      a.frames.push_back(name);
    }
    if (a.frames.empty() || frames->back() == ',') throw UsageError("empty frame name in --frames '" + *frames + "'");
  }
  return a;
}

// ---- the state ---------------------------------------------------------------------------------------------

/// An error in the state file: the message starts with the file, main adds "unidyn eval: error: ", status 1.
[[noreturn]] void stateError(const std::string& path, const std::string& message) {
  throw std::runtime_error(path + ": " + message);
}

const char* typeName(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::boolean: return "a boolean";
    case nlohmann::json::value_t::string: return "a string";
    case nlohmann::json::value_t::array: return "an array";
    case nlohmann::json::value_t::object: return "an object";
    default: return "a number";
  }
}

/// nlohmann's message without its "[json.exception.parse_error.101] " tag.
std::string jsonMessage(const nlohmann::json::exception& e) {
  std::string m = e.what();
  if (!m.empty() && m[0] == '[') {
    const size_t close = m.find("] ");
    if (close != std::string::npos) m.erase(0, close + 2);
  }
  return m;
}

/// Line and column (from 1) of the first occurrence of `token` in `text`, for errors nlohmann reports without.
std::string locate(const std::string& text, const std::string& token) {
  const size_t at = text.find(token);
  if (token.empty() || at == std::string::npos) return "";
  const size_t line = 1 + static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  const size_t line_start = text.rfind('\n', at == 0 ? 0 : at - 1);
  const size_t column = line_start == std::string::npos || at == 0 ? at + 1 : at - line_start;
  return " at line " + std::to_string(line) + ", column " + std::to_string(column);
}

nlohmann::json parseStateFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) stateError(path, "is a directory, not a state file");
  std::ifstream in(path, std::ios::binary);
  if (!in) stateError(path, std::string("cannot open file (") + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) stateError(path, "cannot read file");
  const std::string text = ss.str();

  // nlohmann keeps the last of repeated keys: find them, a repeated key is as likely a mistake as a typo
  std::vector<std::set<std::string>> open_objects;
  std::string repeated;
  const nlohmann::json::parser_callback_t watch = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (event == E::object_start) open_objects.emplace_back();
    if (event == E::object_end && !open_objects.empty()) open_objects.pop_back();
    if (event == E::key && !open_objects.empty() && parsed.is_string() && repeated.empty() &&
        !open_objects.back().insert(parsed.get<std::string>()).second)
      repeated = parsed.get<std::string>();
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, watch);
  } catch (const nlohmann::json::parse_error& e) {
    stateError(path, "invalid JSON: " + jsonMessage(e));
  } catch (const nlohmann::json::out_of_range& e) {  // number overflow: a number is not finite
    std::string m = jsonMessage(e);
    const size_t q1 = m.find('\''), q2 = q1 == std::string::npos ? q1 : m.find('\'', q1 + 1);
    if (q2 != std::string::npos) m += locate(text, m.substr(q1 + 1, q2 - q1 - 1));
    stateError(path, "invalid JSON: " + m + " (numbers must be finite doubles)");
  } catch (const nlohmann::json::exception& e) {
    stateError(path, "invalid JSON: " + jsonMessage(e));
  }
  if (!repeated.empty()) stateError(path, "key '" + repeated + "' given more than once");
  if (!j.is_object())
    stateError(path, std::string("expected a JSON object with keys q, v (and optionally tau, qdd), got ") + typeName(j));
  return j;
}

/// The numbers of `key`: an array of exactly `n` finite numbers (`size_name` says what n is: "nq").
VectorXd readVector(const std::string& path, const nlohmann::json& state, const std::string& key, Index n,
                    const char* size_name) {
  const std::string expected = std::to_string(n) + " numbers (" + size_name + ")";
  const nlohmann::json& a = state.at(key);
  if (!a.is_array()) stateError(path, key + ": expected an array of " + expected + ", got " + typeName(a));
  if (static_cast<Index>(a.size()) != n)
    stateError(path, key + ": expected " + expected + ", got " + std::to_string(a.size()));
  VectorXd x(n);
  for (Index k = 0; k < n; ++k) {
    const nlohmann::json& e = a[static_cast<size_t>(k)];
    const std::string where = key + "[" + std::to_string(k) + "]";
    if (!e.is_number()) stateError(path, where + ": expected a number, got " + typeName(e));
    x[k] = e.get<double>();
    if (!std::isfinite(x[k])) stateError(path, where + ": not a finite number");
  }
  return x;
}

struct State {
  VectorXd q, v;
  std::optional<VectorXd> tau, qdd;
};

State readState(const std::string& path, const Model<double>& model) {
  const nlohmann::json j = parseStateFile(path);
  const std::vector<std::string> keys{"q", "v", "tau", "qdd"};
  for (const auto& item : j.items()) {
    if (std::find(keys.begin(), keys.end(), item.key()) != keys.end()) continue;
    const std::string guess = closestName(item.key(), keys);
    stateError(path, "unknown key '" + item.key() + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                         "; expected q, v and optionally tau, qdd");
  }
  for (const char* key : {"q", "v"})
    if (!j.contains(key))
      stateError(path, std::string("missing key '") + key + "' (" +
                           std::to_string(key[0] == 'q' ? model.nq() : model.nv()) + " numbers, " +
                           (key[0] == 'q' ? "nq" : "nv") + ")");
  State s;
  s.q = readVector(path, j, "q", model.nq(), "nq");
  s.v = readVector(path, j, "v", model.nv(), "nv");
  if (j.contains("tau")) s.tau = readVector(path, j, "tau", model.nv(), "nv");
  if (j.contains("qdd")) s.qdd = readVector(path, j, "qdd", model.nv(), "nv");

  for (Index i = 0; i < model.bodies(); ++i) {
    const JointType type = model.joint(i).type;
    if (type != JointType::Free && type != JointType::Spherical) continue;
    const Index at = model.qIndex(i) + (type == JointType::Free ? 3 : 0);
    const double norm = s.q.segment<4>(at).norm();
    if (!(std::abs(norm - 1.0) <= kQuaternionTolerance)) {
      std::ostringstream m;
      m.precision(17);
      m << "q[" << at << ".." << at + 3 << "] (joint '" << model.jointName(i) << "', quaternion x y z w): not unit "
        << "length (norm " << norm << "; accepted within " << formatNumber(kQuaternionTolerance) << " of 1)";
      stateError(path, m.str());
    }
    s.q.segment<4>(at) /= norm;
  }
  return s;
}

std::vector<Index> frameIds(const Model<double>& model, const std::vector<std::string>& names) {
  std::vector<Index> ids;
  for (const std::string& name : names) {
    if (model.hasFrame(name)) {
      ids.push_back(model.frameId(name));
      continue;
    }
    std::vector<std::string> all;
    for (Index f = 0; f < model.frames(); ++f) all.push_back(model.frame(f).name);
    std::string msg = "unknown frame '" + name + "'";
    const std::string guess = closestName(name, all);
    if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
    constexpr size_t kListAtMost = 30;
    if (all.size() <= kListAtMost) {
      msg += "; the model's frames:";
      for (size_t k = 0; k < all.size(); ++k) msg += (k ? ", " : " ") + all[k];
    } else {
      msg += "; `unidyn info` lists the model's " + std::to_string(all.size()) + " frames";
    }
    throw std::runtime_error(msg);
  }
  return ids;
}

// ---- the output --------------------------------------------------------------------------------------------

/// A finite number; a NaN or infinity (JSON has neither) is an error naming where it is, never written.
Json number(double x, const std::string& where) {
  if (!std::isfinite(x))
    throw std::runtime_error("the result " + where + " is not finite (" + std::to_string(x) +
                             "): the state is beyond what double precision evaluates, or the model is singular there");
  return Json(x);
}

template <typename Derived>
Json numbers(const Eigen::DenseBase<Derived>& v, const std::string& key) {
  Json a = Json::array();
  for (Index k = 0; k < v.size(); ++k) a.push_back(number(double(v[k]), key + "[" + std::to_string(k) + "]"));
  return a;
}

template <typename Derived>
Json rows(const Eigen::DenseBase<Derived>& m, const std::string& key) {
  Json a = Json::array();
  for (Index r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (Index c = 0; c < m.cols(); ++c)
      row.push_back(number(double(m(r, c)), key + "[" + std::to_string(r) + "][" + std::to_string(c) + "]"));
    a.push_back(std::move(row));
  }
  return a;
}

/// JSON for people as well: objects and arrays of arrays indented, arrays of numbers on one line (a matrix
/// reads as rows). Numbers as nlohmann writes them: the shortest text that reads back as the same double.
void write(std::ostream& os, const Json& j, int indent) {
  const auto dump = [](const Json& x) { return x.dump(-1, ' ', false, Json::error_handler_t::replace); };
  const std::string pad(static_cast<size_t>(indent + 2), ' ');
  if (j.is_object() && !j.empty()) {
    os << "{\n";
    size_t k = 0;
    for (const auto& item : j.items()) {
      os << pad << dump(Json(item.key())) << ": ";
      write(os, item.value(), indent + 2);
      os << (++k < j.size() ? ",\n" : "\n");
    }
    os << std::string(static_cast<size_t>(indent), ' ') << "}";
  } else if (j.is_array() && !j.empty() && j[0].is_structured()) {
    os << "[\n";
    for (size_t k = 0; k < j.size(); ++k) {
      os << pad;
      write(os, j[k], indent + 2);
      os << (k + 1 < j.size() ? ",\n" : "\n");
    }
    os << std::string(static_cast<size_t>(indent), ' ') << "]";
  } else if (j.is_array()) {
    os << "[";
    for (size_t k = 0; k < j.size(); ++k) os << (k ? ", " : "") << dump(j[k]);
    os << "]";
  } else {
    os << dump(j);
  }
}

// ---- the reduced operators -------------------------------------------------------------------------------

/// The default partition's reduced operators at q: the index sets always; M, JD and the frames' generalized
/// Jacobians unless the passive DoFs cannot be eliminated there (then `failure` says why).
struct ReducedOutput {
  std::vector<Index> passive, active;
  std::optional<MatrixXd> M, JD;  // d x d, np x d
  std::vector<MatrixXd> J;        // per frame, 6 x d, world-aligned; empty on failure
  std::string failure;
};

ReducedOutput evalReduced(const Model<double>& model, const VectorXd& q, const std::vector<Index>& frames) {
  ReducedOutput r;
  // Partition's default rule, applied here too: Partition refuses an empty active set (nv = 0, or a free base
  // carrying no joints), where the reduction is onto nothing: 0 x 0, np x 0 and 6 x 0
  for (Index k = 0; k < model.nv(); ++k)
    (k < model.baseDofs() || !model.isActive(k) ? r.passive : r.active).push_back(k);
  const Index np = static_cast<Index>(r.passive.size()), na = static_cast<Index>(r.active.size());
  if (na == 0) {
    r.M = MatrixXd(0, 0);
    r.JD = MatrixXd(np, 0);
    r.J.assign(frames.size(), MatrixXd(6, 0));
    return r;
  }
  const Partition<double> partition(model);
  r.passive = partition.passive();
  r.active = partition.active();
  // the Jacobians world-aligned at the frame origin, angular rows first: as eval's `jacobian`, so that
  // generalized_jacobian = jacobian[:, active] - jacobian[:, passive] disturbance_jacobian
  ReducedWorkspace<double> ws(model, partition, frames);  // no frames: the workspace takes the end-effectors
  Data<double> data(model);
  try {
    reducedInertia(model, data, ws, q, ReferenceFrame::WorldAligned);
  } catch (const ModelError& e) {
    r.failure = e.what();
    return r;
  }
  r.M = ws.M;
  r.JD = ws.JD;  // np x na, also for np = 0
  for (size_t k = 0; k < frames.size(); ++k) r.J.push_back(ws.J.middleRows(6 * static_cast<Index>(k), 6));
  return r;
}

int runEval(const std::vector<std::string>& argv) {
  const EvalArgs args = parseEvalArgs(argv);
  const LoadedModel loaded = loadUrdf(args.urdf, args.base, args.gravity, args.inertia);
  const Model<double>& model = loaded.model;
  const std::vector<Index> frames = frameIds(model, args.frames);
  const State s = readState(args.state, model);
  for (const std::string& w : loaded.report.warnings) std::cerr << "unidyn eval: warning: " << args.urdf << ": " << w << "\n";

  Data<double> data(model);
  const MatrixXd M = crba(model, data, s.q);
  const VectorXd nle = nonLinearEffects(model, data, s.q, s.v);
  std::optional<VectorXd> qdd, tau;
  if (s.tau) qdd = aba(model, data, s.q, s.v, *s.tau);
  if (s.qdd) tau = rnea(model, data, s.q, s.v, *s.qdd);
  const ReducedOutput reduced = evalReduced(model, s.q, frames);
  if (!reduced.failure.empty())
    std::cerr << "unidyn eval: warning: M_reduced, disturbance_jacobian and generalized_jacobian are null: "
              << reduced.failure << "\n";
  forwardKinematics(model, data, s.q, s.v);
  const Force<double> momentum = spatialMomentum(model, data);
  const double kinetic = kineticEnergy(model, data);

  Json out;
  out["nq"] = model.nq();
  out["nv"] = model.nv();
  out["base"] = toString(model.baseMode());
  out["gravity"] = numbers(model.gravity(), "gravity");
  out["M"] = rows(M, "M");
  out["nle"] = numbers(nle, "nle");
  if (qdd) out["qdd"] = numbers(*qdd, "qdd");
  if (tau) out["tau"] = numbers(*tau, "tau");
  out["momentum"] = numbers(momentum.data, "momentum");
  // with no mass there is no centre of mass (0 / 0): say so rather than print a made-up point
  out["com"] = model.totalMass() > 0.0 ? numbers(centerOfMass(model, data), "com") : Json(nullptr);
  out["kinetic_energy"] = number(kinetic, "kinetic_energy");
  out["active_dofs"] = reduced.active;
  out["passive_dofs"] = reduced.passive;
  out["M_reduced"] = reduced.M ? rows(*reduced.M, "M_reduced") : Json(nullptr);
  out["disturbance_jacobian"] = reduced.JD ? rows(*reduced.JD, "disturbance_jacobian") : Json(nullptr);
  Json frames_out = Json::object();
  MatrixXd J(6, model.nv());
  for (size_t k = 0; k < frames.size(); ++k) {
    const std::string& name = args.frames[k];
    const std::string key = "frames." + name + ".";
    const Transform<double> X = framePlacement(model, data, frames[k]);
    frameJacobian(model, data, frames[k], ReferenceFrame::WorldAligned, J);
    Json f;
    f["position"] = numbers(X.position(), key + "position");
    f["rotation"] = rows(X.rotationMatrix(), key + "rotation");
    f["jacobian"] = rows(J, key + "jacobian");
    f["generalized_jacobian"] = reduced.J.empty() ? Json(nullptr) : rows(reduced.J[k], key + "generalized_jacobian");
    frames_out[name] = std::move(f);
  }
  out["frames"] = std::move(frames_out);

  write(std::cout, out, 0);
  std::cout << "\n";
  std::cout.flush();
  return std::cout ? kExitOk : kExitFailure;
}

}  // namespace

const Subcommand eval_command{"eval", "evaluate the dynamics at one state (JSON)", kUsage, &runEval};

}  // namespace unidyn::cli
