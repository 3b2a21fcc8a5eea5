// `unidyn sim [SCENARIO.json | ROBOT.urdf] [options]`: simulate a system of the scenario file (scenario.hpp) with
// the library's simulator (include/unidyn/sim/: CVODE Adams or BDF, or RK4), then print a summary with the drift
// figures that say whether the run can be trusted; optionally the trajectory as CSV, the summary as JSON and a plot.
//
// What is simulated, the controllers (none, pd, computed_torque, capture) and the figures are sim_case.cpp's; here
// the command line, the progress bar and the outputs.
//
// Exit status: 0 the run reached its duration, 1 it failed (the CSV is still written up to the last good state),
// 2 wrong command line.

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "json_out.hpp"
#include "scenario.hpp"
#include "sim_builtin.hpp"
#include "sim_case.hpp"
#include "unidyn/io/urdf_writer.hpp"

namespace unidyn::cli {

namespace {

using Eigen::VectorXd;

const char* const kUsage =
    "usage: unidyn sim [SCENARIO.json | ROBOT.urdf] [options]\n"
    "\n"
    "Simulate a robot system and print a summary: integrator work, wall time, real-time factor and the drift of\n"
    "total momentum, energy (where conserved), quaternion norms and grasp constraints. Without a file it runs the\n"
    "built-in scenario `default`: the 2-arm space robot on a free-floating base carrying a 20 kg object along a\n"
    "smooth path with a computed-torque controller for 10 s.\n"
    "\n"
    "options:\n"
    "  --scenario NAME     a built-in scenario (--list shows them)\n"
    "  --list              list the built-in scenarios and exit\n"
    "  --print-scenario    print the scenario's JSON (a built-in's, to start a file from) and exit\n"
    "  --base MODE         with a URDF: fixed (default), free-floating, free-flying, flexible, mobile\n"
    "  --gravity X Y Z     with a URDF: gravity in world coordinates (default 0 0 0)\n"
    "  --state FILE        the initial state (a state file: q, v), instead of the scenario's initial\n"
    "  --method M          adams (CVODE Adams, default), bdf (CVODE BDF, for stiff systems) or rk4 (fixed step)\n"
    "  --rtol X, --atol X  CVODE's tolerances (default 1e-8, 1e-10)\n"
    "  --duration T        simulated time in s (default 10)\n"
    "  --output-step DT    spacing of the output rows in s (default 0.01)\n"
    "  --step H            RK4's largest step in s (default 1e-3; each output interval is split into equal\n"
    "                      steps no longer than H)\n"
    "  --max-step H        CVODE's largest step in s (default unbounded)\n"
    "  --project           BDF: project every step onto the unit quaternions and the grasp constraints\n"
    "                      (CVODE's projection; Adams refuses it: CV_ILL_INPUT)\n"
    "  --csv FILE          the trajectory: t, q0..q{nq-1}, v0..v{nv-1} (as `unidyn info` orders them), then\n"
    "                      named columns (base attitude, object pose, momentum, energy, errors); %.17g\n"
    "  --json              print the summary as one JSON object on stdout (progress and warnings on stderr)\n"
    "  --plot FILE.png     joint angles, base attitude, momentum and constraint drift over time (matplotlib:\n"
    "                      the Python in UNIDYN_PLOT_PYTHON, else python3)\n"
    "  --quiet             no progress on stderr\n"
    "  -h, --help          print this help\n"
    "\n"
    "A scenario file is the one `unidyn eval` reads (robot, and optionally object and grasps) with the keys\n"
    "initial {q, v}, controller {type: none | pd | computed_torque, kp, kd, base_kp, base_kd, null_kd, target,\n"
    "path {translation, rpy}, time, period}, duration, output_step, integrator {method, rtol, atol, max_step,\n"
    "step, max_steps, project} and baumgarte {kp, kd}; the command line overrides them. An initial q that does not\n"
    "close the grasps is projected onto them, with a warning giving the error.\n"
    "\n"
    "A capture (--scenario capture): object and capture {frame, handle {position, rpy}, distance} instead of\n"
    "grasps, initial.object {position, rpy, twist}, controller {type: capture, kp, kd, rotation_kp, rotation_kd,\n"
    "null_kd}. The object is free until the hand's origin comes within `distance` of the handle's (CVODE's root\n"
    "finding: adams or bdf); then the hand welds to it by a plastic impact (total momentum kept) and holds it.\n"
    "\n"
    "Exit status: 0 the run reached its duration, 1 it failed (the flag and the time are printed, the CSV is\n"
    "written up to the last good state), 2 wrong command line.\n";

// ---- the command line ---------------------------------------------------------------------------------------

struct SimArgs {
  std::optional<std::string> file;      // SCENARIO.json or ROBOT.urdf
  std::optional<std::string> builtin;   // --scenario
  bool list = false, print = false, json = false, quiet = false, project = false;
  std::optional<BaseMode> base;
  std::optional<Vector3<double>> gravity;
  std::optional<std::string> state, csv, plot, method;
  std::optional<double> rtol, atol, duration, output_step, step, max_step;
};

SimArgs parseSimArgs(const std::vector<std::string>& args) {
  const ParsedArgs p = parseArgs(args, {{"--scenario", true}, {"--list", false}, {"--print-scenario", false},
                                        {"--base", true}, {"--gravity", true, 3}, {"--state", true}, {"--method", true},
                                        {"--rtol", true}, {"--atol", true}, {"--duration", true},
                                        {"--output-step", true}, {"--step", true}, {"--max-step", true},
                                        {"--csv", true}, {"--json", false}, {"--plot", true}, {"--quiet", false},
                                        {"--project", false}});
  for (const char* o : {"--scenario", "--state", "--csv", "--plot", "--method", "--base", "--gravity"}) requireAtMostOnce(p, o);
  SimArgs a;
  if (p.positional.size() > 1) throw UsageError("unexpected argument '" + p.positional[1] + "'");
  if (!p.positional.empty()) a.file = p.positional[0];
  a.builtin = p.value("--scenario");
  if (a.file && a.builtin) throw UsageError("give a scenario file or --scenario, not both");
  a.list = p.has("--list");
  a.print = p.has("--print-scenario");
  a.json = p.has("--json");
  a.quiet = p.has("--quiet");
  a.project = p.has("--project");
  const bool urdf = a.file && !isScenarioPath(*a.file);
  if (const auto b = p.value("--base")) {
    if (!urdf) throw UsageError("--base is for a URDF (a scenario sets robot.base)");
    a.base = parseBaseMode(*b);
  }
  if (const auto g = p.valueList("--gravity")) {
    if (!urdf) throw UsageError("--gravity is for a URDF (a scenario sets robot.gravity)");
    a.gravity = Vector3<double>(parseNumber((*g)[0], "--gravity value"), parseNumber((*g)[1], "--gravity value"),
                                parseNumber((*g)[2], "--gravity value"));
  }
  a.state = p.value("--state");
  a.csv = p.value("--csv");
  a.plot = p.value("--plot");
  if (const auto m = p.value("--method")) {
    if (*m != "adams" && *m != "bdf" && *m != "rk4")
      throw UsageError("bad --method value '" + *m + "' (expected one of: adams, bdf, rk4)");
    a.method = *m;
  }
  const auto positive = [&](const char* option, std::optional<double>& out, bool zero_ok = false) {
    const auto v = p.value(option);
    if (!v) return;
    const double x = parseNumber(*v, std::string(option) + " value");
    if (zero_ok ? !(x >= 0) : !(x > 0))
      throw UsageError(std::string("bad ") + option + " value '" + *v + "' (expected a number " + (zero_ok ? ">= 0" : "> 0") + ")");
    out = x;
  };
  positive("--rtol", a.rtol);
  positive("--atol", a.atol);
  positive("--duration", a.duration);
  positive("--output-step", a.output_step);
  positive("--step", a.step);
  positive("--max-step", a.max_step, true);
  return a;
}

// ---- what is simulated ---------------------------------------------------------------------------------------

/// The scenario: a file, a URDF (an open chain at rest at its neutral configuration, no controller) or a built-in.
Scenario loadScenario(const SimArgs& a, std::string& label) {
  if (a.file && isScenarioPath(*a.file)) {
    label = *a.file;
    return readScenario(*a.file);
  }
  if (a.file) {
    Scenario s;
    s.path = *a.file;
    s.urdf = *a.file;
    s.base = a.base.value_or(BaseMode::Fixed);
    s.gravity = a.gravity.value_or(Vector3<double>::Zero());
    label = *a.file + " (" + toString(s.base) + " base)";
    return s;
  }
  const BuiltinScenario& b = findBuiltinScenario(a.builtin.value_or("default"));
  label = std::string(b.name) + " — " + b.summary;
  return readScenarioText(b.json, std::string("built-in scenario '") + b.name + "'", ".");
}

// ---- progress -------------------------------------------------------------------------------------------------

/// A progress bar on a terminal (redrawn at most 10 times a second), plain lines at every 10 % otherwise.
class Progress {
 public:
  Progress(double duration, bool on) : duration_(duration), on_(on), tty_(on && isatty(STDERR_FILENO) != 0) {}
  void update(double t) {
    if (!on_) return;
    const double f = std::min(1.0, std::max(0.0, t / duration_));
    if (tty_) {
      const auto now = std::chrono::steady_clock::now();
      if (drawn_ && now - last_ < std::chrono::milliseconds(100)) return;
      last_ = now;
      drawn_ = true;
      const int width = 40, filled = static_cast<int>(f * width);
      std::fprintf(stderr, "\r[%s%s] %3d%%  t = %.3f s of %g s", std::string(static_cast<size_t>(filled), '#').c_str(),
                   std::string(static_cast<size_t>(width - filled), '.').c_str(), static_cast<int>(f * 100), t, duration_);
      std::fflush(stderr);
    } else {
      while (next_ <= 10 && f >= next_ / 10.0) {
        std::fprintf(stderr, "unidyn sim: %3d%%  t = %.6g s\n", next_ * 10, t);
        ++next_;
      }
    }
  }
  void finish() {
    if (on_ && tty_ && drawn_) std::fprintf(stderr, "\n");
  }

 private:
  double duration_;
  bool on_, tty_;
  bool drawn_ = false;
  int next_ = 1;
  std::chrono::steady_clock::time_point last_;
};

// ---- output ---------------------------------------------------------------------------------------------------

std::string g17(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x == 0.0 ? 0.0 : x);
  return buf;
}

void writeCsv(const std::string& path, const Model<double>& model, bool object, bool capture, const SimRun& run) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot open for writing (" + std::strerror(errno) + ")");
  const bool six_dof_base = model.joint(0).type == JointType::Free;
  const std::vector<Figures>& f = run.figures;
  out << "t";
  for (Index k = 0; k < model.nq(); ++k) out << ",q" << k;
  for (Index k = 0; k < model.nv(); ++k) out << ",v" << k;
  if (six_dof_base) out << ",base_roll,base_pitch,base_yaw";
  if (object) out << ",object_x,object_y,object_z,object_roll,object_pitch,object_yaw";
  out << ",momentum_ang_x,momentum_ang_y,momentum_ang_z,momentum_lin_x,momentum_lin_y,momentum_lin_z"
         ",kinetic_energy,potential_energy,energy,quaternion_norm_error";
  if (object) out << ",constraint_error";
  if (capture) out << ",capture_distance";
  out << "\n";
  for (size_t r = 0; r < run.t.size(); ++r) {
    const VectorXd& x = run.x[r];
    out << g17(run.t[r]);
    for (Index k = 0; k < x.size(); ++k) out << "," << g17(x[k]);
    if (six_dof_base) {
      const Index at = model.qIndex(0) + model.joint(0).quaternionOffset();
      const Eigen::Quaterniond qb(x[at + 3], x[at], x[at + 1], x[at + 2]);
      for (int k = 0; k < 3; ++k) out << "," << g17(urdf::rotationToRpy(qb.normalized().toRotationMatrix())[k]);
    }
    if (object) {
      for (int k = 0; k < 3; ++k) out << "," << g17(f[r].X_object.r[k]);
      for (int k = 0; k < 3; ++k) out << "," << g17(urdf::rotationToRpy(f[r].X_object.E.transpose())[k]);
    }
    for (int k = 0; k < 6; ++k) out << "," << g17(f[r].momentum[k]);
    out << "," << g17(f[r].kinetic) << "," << g17(f[r].potential) << "," << g17(f[r].kinetic + f[r].potential) << ","
        << g17(f[r].quaternion_error);
    if (object) out << "," << (std::isnan(f[r].constraint_error) ? std::string("nan") : g17(f[r].constraint_error));
    if (capture) out << "," << g17(f[r].capture_distance);
    out << "\n";
  }
  if (!out) throw std::runtime_error(path + ": write failed");
}

/// The plotting script: UNIDYN_PLOT_SCRIPT, else beside the sources (build tree) or in share/unidyn (installed).
std::string plotScript() {
  if (const char* env = std::getenv("UNIDYN_PLOT_SCRIPT")) return env;
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed = self.parent_path() / UNIDYN_PLOT_SCRIPT_FROM_BIN / "plot-sim.py";
    if (std::filesystem::exists(installed, ec)) return installed.string();
  }
  return UNIDYN_PLOT_SCRIPT_SOURCE;
}

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// ---- the command ----------------------------------------------------------------------------------------------

int runSim(const std::vector<std::string>& argv) {
  const SimArgs a = parseSimArgs(argv);
  if (a.list) {
    Table t({"scenario", "what"});
    for (const BuiltinScenario& b : builtinScenarios()) t.addRow({b.name, b.summary});
    t.print(std::cout, "");
    return kExitOk;
  }
  if (a.print) {
    if (a.file && isScenarioPath(*a.file)) {
      std::ifstream in(*a.file);
      std::cout << in.rdbuf();
    } else if (!a.file) {
      std::cout << findBuiltinScenario(a.builtin.value_or("default")).json;
    } else {
      throw UsageError("--print-scenario needs a scenario file or a built-in scenario, not a URDF");
    }
    return kExitOk;
  }

  std::string label;
  const Scenario s = loadScenario(a, label);
  SimSettings settings;
  settings.state_file = a.state;
  settings.method = a.method;
  settings.rtol = a.rtol;
  settings.atol = a.atol;
  settings.duration = a.duration;
  settings.output_step = a.output_step;
  settings.step = a.step;
  settings.max_step = a.max_step;
  settings.project = a.project;
  SimulationCase sc(s, settings, [](const std::string& w) { std::cerr << "unidyn sim: warning: " << w << "\n"; });
  for (const std::string& w : sc.loadWarnings()) std::cerr << "unidyn sim: warning: " << w << "\n";
  const Model<double>& model = sc.model();
  const sim::SimulationOptions& opt = sc.options();
  const std::string& method = sc.method();
  const double duration = sc.duration();

  Progress progress(duration, !a.quiet);
  const SimRun run = sc.run([&progress](double t) { progress.update(t); });
  progress.finish();
  const std::optional<sim::SimulationError>& failure = run.failure;
  const Drifts drift = sc.drifts(run);
  const sim::SimulationStatistics& st = run.stats;
  const double reached = run.reached();
  const double rtf = st.wall_time_s > 0 ? reached / st.wall_time_s : 0.0;
  const Tracking tracking = sc.tracking(run);
  const bool with_object = sc.hasObject();
  const bool held = sc.system() != nullptr || sc.capturing();

  // ---- outputs
  if (a.csv) writeCsv(*a.csv, model, with_object, sc.capturing(), run);
  const std::string status = failure ? "failed: " + failure->flagName() : "ok";
  const std::optional<CaptureRecord>& cap = run.capture;
  if (a.json) {
    Json j;
    j["scenario"] = label;
    j["status"] = status;
    j["method"] = method;
    j["rtol"] = opt.rtol;
    j["atol"] = opt.atol;
    if (opt.method == sim::Method::Rk4) j["step"] = st.last_step;
    j["duration"] = duration;
    j["final_time"] = reached;
    j["steps"] = st.steps;
    j["rhs_evals"] = st.rhs_evals;
    j["rhs_evals_jacobian"] = st.rhs_evals_jacobian;
    j["error_test_failures"] = st.error_test_failures;
    j["convergence_failures"] = st.nonlinear_convergence_failures;
    j["controller_calls"] = st.controller_calls;
    j["projections"] = st.projections;
    j["wall_time_s"] = st.wall_time_s;
    j["realtime_factor"] = rtf;
    j["momentum_drift"] = drift.momentum_conserved ? Json(drift.momentum) : Json(nullptr);
    j["energy_drift"] = drift.energy_conserved ? Json(drift.energy) : Json(nullptr);
    j["quaternion_norm_error"] = drift.quaternion;
    j["constraint_error"] = held ? Json(drift.constraint) : Json(nullptr);
    j["tracking_error"] = tracking.object_position
                              ? Json{{"object_position", *tracking.object_position}, {"object_rotation", *tracking.object_rotation}}
                          : tracking.joint ? Json{{"joint", *tracking.joint}} : Json(nullptr);
    if (sc.capturing())
      j["capture"] = cap ? Json{{"time", cap->t}, {"distance", cap->distance}, {"energy_lost", cap->energy_lost},
                                {"momentum_jump", cap->momentum_jump}, {"twist_mismatch", cap->twist_mismatch}}
                         : Json(nullptr);
    if (failure) j["error"] = failure->what();
    writeJson(std::cout, j, 2);
    std::cout << "\n";
  } else {
    std::ostream& os = std::cout;
    const CooperativeSystem<double>* sys = sc.system();
    os << "unidyn sim: " << label << "\n";
    os << "  model        " << model.bodies() << " bodies, nq = " << model.nq() << ", nv = " << model.nv() << ", "
       << toString(model.baseMode()) << " base"
       << (sys && !sc.capturing() ? ", " + std::to_string(sys->grasps()) + " grasps on the object" : "")
       << (sc.capturing() ? ", a free object to capture" : "") << "\n";
    os << "  controller   " << sc.controllerType()
       << (opt.controller_period > 0 ? " (sampled every " + formatNumber(opt.controller_period) + " s)" : "") << "\n";
    os << "  integrator   " << method;
    if (opt.method == sim::Method::Rk4) os << ", step " << formatNumber(st.last_step) << " (at most " << formatNumber(opt.rk4_step) << ")";
    else os << ", rtol " << formatNumber(opt.rtol) << ", atol " << formatNumber(opt.atol);
    if (opt.project) os << ", projected onto the constraints (" << st.projections << " projections)";
    os << "\n";
    os << "  status       " << status << ", t = " << formatNumber(reached, 9) << " s of " << formatNumber(duration) << " s\n";
    os << "  work         " << st.steps << " steps, " << st.rhs_evals << " RHS evaluations";
    if (st.rhs_evals_jacobian) os << " (+" << st.rhs_evals_jacobian << " for Jacobians)";
    os << ", " << st.error_test_failures << " error-test failures, " << st.nonlinear_convergence_failures
       << " convergence failures, " << st.controller_calls << " controller calls\n";
    os << "  wall time    " << formatNumber(st.wall_time_s, 4) << " s, real-time factor " << formatNumber(rtf, 4) << "x, "
       << formatNumber(st.rhs_evals > 0 ? 1e6 * st.wall_time_s / static_cast<double>(st.rhs_evals + st.rhs_evals_jacobian) : 0.0, 3)
       << " us per RHS evaluation (controller and integrator included; `unidyn bench --sim` splits it)\n";
    if (sc.capturing()) {
      if (cap)
        os << "  capture      closed at t = " << formatNumber(cap->t, 9) << " s, " << formatNumber(cap->distance, 3)
           << " m from the handle; the impact took " << formatNumber(cap->energy_lost, 4)
           << " J of kinetic energy, changed total momentum by " << formatNumber(cap->momentum_jump, 3)
           << " (relative); the object's twist through the grasp " << formatNumber(cap->twist_mismatch, 3)
           << " from its own\n";
      else
        os << "  capture      the hand did not close on the object by t = " << formatNumber(reached, 9) << " s\n";
    }
    os << "  momentum     drift " << formatNumber(drift.momentum, 3) << " of the bodies' momenta"
       << (drift.momentum_conserved ? "" : " (not conserved here: not a figure of merit)") << "\n";
    if (drift.energy_conserved) os << "  energy       drift " << formatNumber(drift.energy, 3) << " of its largest term\n";
    else if (sc.capturing()) os << "  energy       not conserved here (the controller and the impact take it)\n";
    else os << "  energy       not conserved here (the controller, thrusters or dampers work on the system)\n";
    os << "  quaternions  largest norm error " << formatNumber(drift.quaternion, 3) << "\n";
    if (held)
      os << "  constraints  largest grasp pose mismatch " << formatNumber(drift.constraint, 3) << " m or rad"
         << (sc.capturing() ? " (after the capture)" : "") << "\n";
    if (tracking.object_position)
      os << "  tracking     object " << formatNumber(*tracking.object_position, 3) << " m, "
         << formatNumber(*tracking.object_rotation, 3) << " rad from its reference at the end\n";
    if (tracking.joint) os << "  tracking     largest joint error " << formatNumber(*tracking.joint, 3) << " at the end\n";
    if (a.csv) os << "  csv          " << *a.csv << " (" << run.t.size() << " rows)\n";
  }

  if (a.plot) {
    std::string csv = a.csv.value_or("");
    std::optional<std::filesystem::path> tmp;
    if (csv.empty()) {
      tmp = std::filesystem::temp_directory_path() / ("unidyn-sim-" + std::to_string(::getpid()) + ".csv");
      csv = tmp->string();
      writeCsv(csv, model, with_object, sc.capturing(), run);
    }
    const char* py = std::getenv("UNIDYN_PLOT_PYTHON");
    const std::string python = py && *py ? py : std::string(UNIDYN_PLOT_PYTHON_DEFAULT);
    const std::string cmd = shellQuote(python) + " " + shellQuote(plotScript()) + " " + shellQuote(csv) + " " +
                            shellQuote(*a.plot) + " --first-joint-q " + std::to_string(model.joint(0).nq) +
                            " --title " + shellQuote(label);
    const int rc = std::system(cmd.c_str());
    if (tmp) std::filesystem::remove(*tmp);
    if (rc != 0) throw std::runtime_error("the plot was not drawn (" + python + " " + plotScript() + " failed; it needs matplotlib)");
    if (!a.json) std::cout << "  plot         " << *a.plot << "\n";
  }

  if (failure) {
    std::cerr << "unidyn sim: error: " << errorMessage(*failure) << "\n";
    if (a.csv) std::cerr << "unidyn sim: the CSV holds the run up to the last good state, t = " << g17(reached) << " s\n";
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

const Subcommand sim_command{"sim", "simulate a robot system (CVODE or RK4) and judge the run", kUsage, runSim};

}  // namespace unidyn::cli
