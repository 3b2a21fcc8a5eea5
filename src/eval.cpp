// `unidyn eval ROBOT.urdf --state STATE.json [--base MODE] [--gravity GX GY GZ] [--frames A,B]`: the dynamics
// quantities of one state — M, nle, forward and inverse dynamics, momentum, centre of mass, kinetic energy, the
// reduced operators of the default partition (algorithm/reduced.hpp) and frame placements, Jacobians and
// generalized Jacobians — as one JSON object.
//
// The state file is judged strictly (state.hpp); the output is written by json_out.hpp.

#include <iostream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "json_out.hpp"
#include "state.hpp"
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

using Eigen::MatrixXd;
using Eigen::VectorXd;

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
  std::optional<Partition<double>> default_partition;
  try {
    default_partition.emplace(model);
  } catch (const ModelError&) {
    // the default partition has no active DoF (nv = 0, or a free base carrying no joints), which Partition
    // refuses: every DoF is passive, and the reduction is onto nothing: 0 x 0, np x 0 and 6 x 0
    for (Index k = 0; k < model.nv(); ++k) r.passive.push_back(k);
    r.M = MatrixXd(0, 0);
    r.JD = MatrixXd(model.nv(), 0);
    r.J.assign(frames.size(), MatrixXd(6, 0));
    return r;
  }
  const Partition<double>& partition = *default_partition;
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
    frameJacobian(model, data, frames[k], ReferenceFrame::WorldAligned, J);
    Json f;
    addPlacement(f, framePlacement(model, data, frames[k]), key);
    f["jacobian"] = rows(J, key + "jacobian");
    f["generalized_jacobian"] = reduced.J.empty() ? Json(nullptr) : rows(reduced.J[k], key + "generalized_jacobian");
    frames_out[name] = std::move(f);
  }
  out["frames"] = std::move(frames_out);

  writeJson(std::cout, out, 0);
  std::cout << "\n";
  std::cout.flush();
  return std::cout ? kExitOk : kExitFailure;
}

}  // namespace

const Subcommand eval_command{"eval", "evaluate the dynamics at one state (JSON)", kUsage, &runEval};

}  // namespace unidyn::cli
