// `unidyn eval ROBOT.urdf --state STATE.json [--base MODE] [--gravity GX GY GZ] [--frames A,B]`: the dynamics
// quantities of one state — M, nle, forward and inverse dynamics, momentum, centre of mass, kinetic energy, the
// reduced operators of the default partition (algorithm/reduced.hpp) and frame placements, Jacobians and
// generalized Jacobians — as one JSON object.
// `unidyn eval SCENARIO.json --state STATE.json [--frames A,B]`: the same for the scenario's robot (scenario.hpp: its
// URDF, base mode, gravity, passive joints), and `closed_chain`: the closed-chain forward dynamics of the robot
// holding the scenario's object (cooperative/forward_dynamics.hpp) in world axes.
//
// The state and scenario files are judged strictly (state.hpp, scenario.hpp); the output is written by json_out.hpp.

#include <iostream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "json_out.hpp"
#include "scenario.hpp"
#include "state.hpp"
#include "unidyn/algorithm/aba.hpp"
#include "unidyn/algorithm/crba.hpp"
#include "unidyn/algorithm/energy.hpp"
#include "unidyn/algorithm/jacobian.hpp"
#include "unidyn/algorithm/kinematics.hpp"
#include "unidyn/algorithm/reduced.hpp"
#include "unidyn/algorithm/rnea.hpp"
#include "unidyn/cooperative/forward_dynamics.hpp"
#include "unidyn/model/partition.hpp"

namespace unidyn::cli {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr const char* kUsage =
    "usage: unidyn eval ROBOT.urdf --state STATE.json [--base MODE] [--gravity GX GY GZ] [--frames A,B,...]\n"
    "                   [--inertia keep|repair|reject]\n"
    "       unidyn eval SCENARIO.json --state STATE.json [--frames A,B,...] [--inertia keep|repair|reject]\n"
    "\n"
    "Load a URDF file (or a scenario: a .json file, see below), evaluate the dynamics at one state and print one\n"
    "JSON object:\n"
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
    "SCENARIO.json describes a robot holding a rigid object (keys robot: urdf, base, gravity, passive; object:\n"
    "mass, com, inertia; grasps: frame, placement: position, rpy; see the README). The keys above are then those of\n"
    "the scenario's robot alone (base, gravity and passive joints from the scenario; --base and --gravity are\n"
    "errors), and one more:\n"
    "  closed_chain            the closed-chain forward dynamics with the object held (the object's pose and twist\n"
    "                          through grasp 0; tau, zero if the state has none, plus the scenario's spring-damper\n"
    "                          laws; gravity on robot and object):\n"
    "    qdd                     the robot's qdd, nv, v's order\n"
    "    object_acceleration     [angular acceleration; classical acceleration of the object frame's origin],\n"
    "                            world axes, 6\n"
    "    grasp_wrenches          per grasp (scenario order) the wrench that robot frame exerts on the object,\n"
    "                            world axes at the frame's origin, moment first: m lists of 6 (where the state\n"
    "                            is not closed: at the grasp frame as the object through grasp 0 carries it)\n"
    "    internal_wrench_basis   6(m-1) vectors of 6m numbers (grasp_wrenches' layout, concatenated) spanning\n"
    "                            the wrenches whose resultant on the object is zero\n"
    "    constraint_error        the largest grasp pose mismatch (m and rad): over the grasps, the distance and\n"
    "                            angle between the object pose that grasp puts and the one grasp 0 puts\n"
    "    condition               the condition estimate of the matrix solved for the grasp wrenches (null, with\n"
    "                            a warning, if infinite); a singular grasp system is a warning\n"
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
  bool scenario = false;  // urdf is a scenario file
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
  a.scenario = isScenarioPath(a.urdf);
  if (a.scenario)
    for (const char* option : {"--base", "--gravity"})
      if (p.occurrences.count(option))
        throw UsageError(std::string("option '") + option + "' with a scenario: the scenario sets it (robot." +
                         (option[2] == 'b' ? "base" : "gravity") + ")");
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

// ---- the closed chain ------------------------------------------------------------------------------------

/// A wrench in frame coordinates at the frame's origin, rotated to world axes (R: world from frame).
Vector6<double> toWorldAxes(const Matrix3<double>& R, const Eigen::Ref<const Vector6<double>>& f) {
  Vector6<double> w;
  w << R * f.head<3>(), R * f.tail<3>();
  return w.array() + 0.0;  // no -0 (the basis has many exact zeros)
}

/// A stacked 6m vector of grasp-frame wrenches as m lists of 6, world axes at each frame's origin.
Json graspWrenchLists(const std::vector<Matrix3<double>>& R, const Eigen::Ref<const VectorXd>& fe,
                      const std::string& key) {
  Json a = Json::array();
  for (size_t e = 0; e < R.size(); ++e)
    a.push_back(numbers(toWorldAxes(R[e], fe.segment<6>(6 * static_cast<Index>(e))), key + "[" + std::to_string(e) + "]"));
  return a;
}

/// The `closed_chain` key: closedChainForwardDynamics at the state, in world axes.
Json evalClosedChain(const Scenario& scenario, const Model<double>& model, const State& s) {
  std::optional<CooperativeSystem<double>> sys;
  try {
    sys.emplace(model, scenario.object, scenarioGrasps(scenario, model));
  } catch (const ModelError& e) {  // names object.mass, grasps[e], ... as the scenario does
    std::string msg = errorMessage(e);
    const std::string prefix = "cooperative system: ";
    if (msg.compare(0, prefix.size(), prefix) == 0) msg.erase(0, prefix.size());
    throw std::runtime_error(scenario.path + ": " + msg);
  }
  const Index m = sys->grasps();
  ClosedChainWorkspace<double> ws(*sys);
  Data<double> data(model);
  const VectorXd tau = s.tau ? *s.tau : VectorXd::Zero(model.nv());
  closedChainForwardDynamics(*sys, data, ws, s.q, s.v, tau);
  forwardKinematics(model, data, s.q, s.v);

  // the object through grasp 0: its rotation R (world from object) and body twist
  const Transform<double> X_o = sys->objectPlacement(data, 0);
  const Matrix3<double> R = X_o.rotationMatrix();
  const Motion<double> Vo = sys->objectTwist(data, 0);
  Vector6<double> acc;
  acc << R * ws.Vdot_o.angular(), R * (ws.Vdot_o.linear() + Vo.angular().cross(Vo.linear()));
  // the grasp frames' rotations (world from frame) as the object carries them (object pose · placement⁻¹: the robot
  // frames' own in a closed state; in an open one the wrenches act there, where the object equation has them), and
  // the largest disagreement about the object's pose
  std::vector<Matrix3<double>> R_frame;
  double error = 0.0;
  for (Index e = 0; e < m; ++e) {
    R_frame.push_back(Transform<double>(sys->objectToGrasp(e) * X_o).rotationMatrix());
    const Transform<double> X_e = sys->objectPlacement(data, e);
    const double distance = (X_e.position() - X_o.position()).norm();
    const double angle = Eigen::AngleAxisd(Matrix3<double>(X_e.rotationMatrix() * R.transpose())).angle();
    error = std::max({error, distance, angle});
  }
  if (ws.singular)
    std::cerr << "unidyn eval: warning: closed_chain: the grasp system is singular (rank " << ws.rank << " of "
              << 6 * m << ", condition estimate " << formatNumber(ws.condition) << "): qdd and object_acceleration "
              << "are unique, grasp_wrenches is the minimum-norm solution\n";
  if (error > 1e-6)
    std::cerr << "unidyn eval: warning: closed_chain: the state does not close the grasps (constraint_error "
              << formatNumber(error) << "): the object is where grasp 0 puts it\n";
  const bool finite_condition = std::isfinite(ws.condition);
  if (!finite_condition) std::cerr << "unidyn eval: warning: closed_chain: condition is null (infinite)\n";

  const MatrixXd& E = sys->internalWrenchBasis();
  Json basis = Json::array();
  for (Index k = 0; k < E.cols(); ++k) {
    const std::string key = "closed_chain.internal_wrench_basis[" + std::to_string(k) + "]";
    Json column = Json::array();
    for (const Json& wrench : graspWrenchLists(R_frame, E.col(k), key))
      for (const Json& x : wrench) column.push_back(x);
    basis.push_back(std::move(column));
  }
  Json out;
  out["qdd"] = numbers(ws.qdd, "closed_chain.qdd");
  out["object_acceleration"] = numbers(acc, "closed_chain.object_acceleration");
  out["grasp_wrenches"] = graspWrenchLists(R_frame, ws.fe, "closed_chain.grasp_wrenches");
  out["internal_wrench_basis"] = std::move(basis);
  out["constraint_error"] = number(error, "closed_chain.constraint_error");
  out["condition"] = finite_condition ? number(ws.condition, "closed_chain.condition") : Json(nullptr);
  return out;
}

int runEval(const std::vector<std::string>& argv) {
  const EvalArgs args = parseEvalArgs(argv);
  std::optional<Scenario> scenario;
  if (args.scenario) scenario = readScenario(args.urdf);
  const LoadedModel loaded =
      scenario ? loadScenarioRobot(*scenario, args.inertia) : loadUrdf(args.urdf, args.base, args.gravity, args.inertia);
  const std::string urdf_path = scenario ? (scenario->urdf.empty() ? scenario->model : scenario->urdf) : args.urdf;
  const Model<double>& model = loaded.model;
  if (scenario && scenario->closed()) scenarioGrasps(*scenario, model);  // a missing grasp frame before the state is read
  const std::vector<Index> frames = frameIds(model, args.frames);
  const State s = readState(args.state, model);
  for (const std::string& w : loaded.report.warnings) std::cerr << "unidyn eval: warning: " << urdf_path << ": " << w << "\n";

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
  if (scenario && scenario->closed()) out["closed_chain"] = evalClosedChain(*scenario, model, s);

  writeJson(std::cout, out, 0);
  std::cout << "\n";
  std::cout.flush();
  return std::cout ? kExitOk : kExitFailure;
}

}  // namespace

const Subcommand eval_command{"eval", "evaluate the dynamics at one state (JSON)", kUsage, &runEval};

}  // namespace unidyn::cli
