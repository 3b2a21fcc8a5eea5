// `unidyn sim [SCENARIO.json | ROBOT.urdf] [options]`: simulate a system of the scenario file (scenario.hpp) with
// the library's simulator (include/unidyn/sim/: CVODE Adams or BDF, or RK4), then print a summary with the drift
// figures that say whether the run can be trusted; optionally the trajectory as CSV, the summary as JSON and a plot.
//
// Controllers (the scenario's "controller"; sim.cpp's Controllers below):
//   none             zero commands; the passive force laws still act
//   pd               τ = −kp (q ⊖ target) − kd v at the active DoFs (N m/rad, N m s/rad); a free-flying base's
//                    thrusters fb = −base_kp (q_b ⊖ target_b) − base_kd V_b hold it
//   computed_torque  open chain: the active joints follow a min-jerk path from the initial q to `target` in `time`,
//                    q̈_a = q̈_ref + kd (v_ref − v) + kp (q_ref ⊖ q), τ from the library's inverse dynamics (RNEA
//                    with every DoF active, else the reduced form, Eq. 28, which leaves the base free);
//                    with an object: the object follows a min-jerk path (path.translation in world axes,
//                    path.rpy about its own axes) in `time`, V̇o = V̇ref + kd (Vref − Vo) + kp e, τ from the
//                    cooperative inverse dynamics (the arms' null space damped by null_kd)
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
#include "state.hpp"
#include "unidyn/algorithm/cooperative.hpp"
#include "unidyn/algorithm/dynamics.hpp"
#include "unidyn/algorithm/energy.hpp"
#include "unidyn/algorithm/reduced.hpp"
#include "unidyn/io/urdf_writer.hpp"
#include "unidyn/model/configuration.hpp"
#include "unidyn/sim/cvode.hpp"
#include "unidyn/sim/rhs.hpp"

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
    "step, max_steps, project} and baumgarte {kp, kd}; the command line overrides them. An initial q that does not close\n"
    "the grasps is projected onto them, with a warning giving the error.\n"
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

/// Checks a vector read from the scenario against the robot, naming the key as the scenario's errors do.
void checkSize(const Scenario& s, const VectorXd& x, Index n, const std::string& key, const char* size_name) {
  if (x.size() != n)
    throw std::runtime_error(s.path + ": " + key + ": expected " + std::to_string(n) + " numbers (" + size_name +
                             "), got " + std::to_string(x.size()));
}

/// Unit quaternions in q (within kQuaternionTolerance, then normalised), naming the key and the joint otherwise.
void checkQuaternions(const Model<double>& model, VectorXd& q, const std::string& where) {
  for (Index i = 0; i < model.bodies(); ++i) {
    const int offset = model.joint(i).quaternionOffset();
    if (offset < 0) continue;
    const Index at = model.qIndex(i) + offset;
    const double norm = q.segment<4>(at).norm();
    if (!(std::abs(norm - 1.0) <= kQuaternionTolerance))
      throw std::runtime_error(where + "[" + std::to_string(at) + ".." + std::to_string(at + 3) + "] (joint '" +
                               model.jointName(i) + "', quaternion x y z w): not unit length (norm " +
                               formatNumber(norm, 17) + ")");
    q.segment<4>(at) /= norm;
  }
}

// The min-jerk profile s(t) = 10 τ³ − 15 τ⁴ + 6 τ⁵ (τ = t / T) and its two derivatives; a step for T = 0.
struct Profile {
  double s, ds, dds;
};
Profile minJerk(double t, double T) {
  if (!(T > 0) || t >= T) return {1, 0, 0};
  if (t <= 0) return {0, 0, 0};
  const double u = t / T;
  return {u * u * u * (10 - 15 * u + 6 * u * u), 30 * u * u * (1 - u) * (1 - u) / T, 60 * u * (1 - u) * (1 - 2 * u) / (T * T)};
}

/// The controller of the scenario, with every buffer it needs (built once; the callback allocates nothing).
class Controllers {
 public:
  Controllers(const Scenario& s, const Model<double>& model, const CooperativeSystem<double>* sys, const VectorXd& q0)
      : c_(s.sim.controller), model_(model), sys_(sys), data_(model), q0_(q0), target_(q0),
        delta_(VectorXd::Zero(model.nv())), e_(VectorXd::Zero(model.nv())), qdd_(VectorXd::Zero(model.nv())),
        qref_(VectorXd::Zero(model.nq())) {
    if (c_.target) {
      checkSize(s, *c_.target, model.nq(), "controller.target", "nq");
      target_ = *c_.target;
      checkQuaternions(model, target_, s.path + ": controller.target");
    }
    if ((c_.base_kp > 0 || c_.base_kd > 0) && model.baseMode() != BaseMode::FreeFlying)
      throw std::runtime_error(s.path + ": controller.base_kp: thrusters need a free-flying base (robot.base is '" +
                               toString(model.baseMode()) + "')");
    if (c_.type == "computed_torque" && sys) {
      inverse_.emplace(*sys);
      f_int_ = VectorXd::Zero(6 * sys->grasps());
      tau_p_ = VectorXd::Zero(inverse_->np);
      qdd_des_ = VectorXd::Zero(inverse_->na);
      active_ = inverse_->reduced.partition.active();
      forwardKinematics(model, data_, q0, VectorXd::Zero(model.nv()));
      X0_ = sys->objectPlacement(data_, 0);
      phi_ = logSO3<double>(urdf::rpyToRotation(c_.rpy));
    } else if (c_.type == "computed_torque") {
      const Partition<double> partition(model);
      if (partition.np() > 0) {
        reduced_.emplace(model, partition, std::vector<Index>{});
        tau_p_ = VectorXd::Zero(reduced_->np);
        qdd_des_ = VectorXd::Zero(reduced_->na);
      }
      difference(model, q0_, target_, delta_);  // the path: q0 ⊕ s Δ
    }
  }

  /// The callback for the right-hand side (empty for type none).
  sim::Controller<double> callback() {
    if (c_.type == "none") return {};
    return [this](double t, const VectorXd& q, const VectorXd& v, VectorXd& tau) {
      if (c_.type == "pd") pd(q, v, tau);
      else if (sys_) objectComputedTorque(t, q, v, tau);
      else jointComputedTorque(t, q, v, tau);
    };
  }

  /// The object's reference pose at t (computed_torque with an object): world → object.
  Transform<double> objectReference(double t) const {
    const Profile p = minJerk(t, c_.time);
    const Matrix3<double> R = X0_.E.transpose() * expSO3<double>(p.s * phi_);
    return Transform<double>::fromPose(R, X0_.r + p.s * c_.translation);
  }
  /// The joints' reference at t (open-chain computed_torque, pd: the target).
  VectorXd jointReference(double t) {
    VectorXd q(model_.nq());
    if (c_.type == "pd") return target_;
    integrate(model_, q0_, VectorXd(minJerk(t, c_.time).s * delta_), q);
    return q;
  }
  bool tracksObject() const { return c_.type == "computed_torque" && sys_; }
  bool tracksJoints() const { return c_.type != "none" && !tracksObject(); }

 private:
  void pd(const VectorXd& q, const VectorXd& v, VectorXd& tau) {
    difference(model_, target_, q, e_);  // q ⊖ target
    const bool thrusters = model_.baseMode() == BaseMode::FreeFlying;
    for (Index k = 0; k < model_.nv(); ++k) {
      if (model_.forceLaw(k) == ForceLaw::Active) tau[k] = -c_.kp * e_[k] - c_.kd * v[k];
      else if (thrusters && k < 6) tau[k] = -c_.base_kp * e_[k] - c_.base_kd * v[k];
    }
  }

  void jointComputedTorque(double t, const VectorXd& q, const VectorXd& v, VectorXd& tau) {
    const Profile p = minJerk(t, c_.time);
    integrate(model_, q0_, VectorXd(p.s * delta_), qref_);
    difference(model_, q, qref_, e_);  // q_ref ⊖ q
    qdd_ = p.dds * delta_ + c_.kd * (p.ds * delta_ - v) + c_.kp * e_;
    if (!reduced_) {  // every DoF active: RNEA gives τ
      tau = inverseDynamics(model_, data_, q, v, qdd_);
      return;
    }
    ReducedWorkspace<double>& rw = *reduced_;
    reducedOperators(model_, data_, rw, q, v);
    detail::springDamperForces(model_, data_, q, v);
    for (Index k = 0; k < rw.np; ++k) tau_p_[k] = data_.tau_passive[rw.partition.passive()[static_cast<size_t>(k)]];
    for (Index k = 0; k < rw.na; ++k) qdd_des_[k] = qdd_[rw.partition.active()[static_cast<size_t>(k)]];
    reducedInverseDynamics(rw, qdd_des_, tau_p_);
    for (Index k = 0; k < rw.na; ++k) tau[rw.partition.active()[static_cast<size_t>(k)]] = rw.tau_a[k];
  }

  void objectComputedTorque(double t, const VectorXd& q, const VectorXd& v, VectorXd& tau) {
    forwardKinematics(model_, data_, q, v);
    const Transform<double> X = sys_->objectPlacement(data_, 0);
    const Motion<double> Vo = sys_->objectTwist(data_, 0);
    const Matrix3<double> R = X.E.transpose();
    const Profile p = minJerk(t, c_.time);
    const Matrix3<double> Rref = X0_.E.transpose() * expSO3<double>(p.s * phi_);
    const Matrix3<double> Rrel = R.transpose() * Rref;  // reference in object axes
    const Vector3<double> w = Vo.data.head<3>(), vb = Vo.data.tail<3>();
    const Vector3<double> pdot = R * vb;
    // body angular acceleration toward the reference rotation R0 Exp(s φ) (its body rate is ṡ φ)
    const Vector3<double> wdot = Rrel * (p.dds * phi_) + c_.kd * (Rrel * (p.ds * phi_) - w) + c_.kp * logSO3<double>(Rrel);
    const Vector3<double> pdd = p.dds * c_.translation + c_.kd * (p.ds * c_.translation - pdot) +
                                c_.kp * (X0_.r + p.s * c_.translation - X.r);
    Vector6<double> Vdot;
    Vdot << wdot, R.transpose() * pdd - w.cross(vb);  // d/dt of the body twist [ω; Rᵀ ṗ]
    for (Index k = 0; k < inverse_->na; ++k) qdd_des_[k] = -c_.null_kd * v[active_[static_cast<size_t>(k)]];
    cooperativeInverseDynamics(*sys_, data_, *inverse_, q, v, Motion<double>(Vdot), f_int_, tau_p_, qdd_des_);
    tau = inverse_->tau_cmd;
  }

  ScenarioController c_;
  const Model<double>& model_;
  const CooperativeSystem<double>* sys_;
  Data<double> data_;
  VectorXd q0_, target_, delta_, e_, qdd_, qref_, f_int_, tau_p_, qdd_des_;
  std::optional<CooperativeInverseWorkspace<double>> inverse_;
  std::optional<ReducedWorkspace<double>> reduced_;
  std::vector<Index> active_;
  Transform<double> X0_;
  Vector3<double> phi_ = Vector3<double>::Zero();
};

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

/// A right-hand side that also reports the integrator's progress (the drivers see the same interface).
template <typename Base>
class Observed : public Base {
 public:
  template <typename... A>
  explicit Observed(Progress& progress, A&&... args) : Base(std::forward<A>(args)...), progress_(&progress) {}
  template <typename X, typename Xd>
  void operator()(double t, const Eigen::MatrixBase<X>& x, const Eigen::MatrixBase<Xd>& xdot) {
    Base::operator()(t, x, xdot);
    progress_->update(t);
  }

 private:
  Progress* progress_;
};

// ---- what the run is judged by ---------------------------------------------------------------------------------

/// The figures of one output row (the named CSV columns) and of the whole run.
struct Figures {
  Vector6<double> momentum = Vector6<double>::Zero();  // world, about the origin, angular first (object included)
  double angular_parts = 0, linear_parts = 0;          // Σ over the bodies of |their own momentum| (the scale)
  double kinetic = 0, potential = 0;                   // J (potential: gravity and springs)
  double quaternion_error = 0;
  double constraint_error = 0;                         // the largest grasp pose mismatch (m and rad)
  Transform<double> X_object;
};

class Judge {
 public:
  Judge(const Model<double>& model, const CooperativeSystem<double>* sys)
      : model_(model), sys_(sys), data_(model) {
    if (sys) constraints_.emplace(*sys);
  }

  Figures at(const VectorXd& x) {
    const Index nq = model_.nq(), nv = model_.nv();
    Figures f;
    VectorXd q = x.head(nq);
    const VectorXd v = x.tail(nv);
    f.quaternion_error = sim::quaternionNormError(model_, q);
    sim::normalizeQuaternions(model_, q);
    forwardKinematics(model_, data_, q, v);
    f.kinetic = kineticEnergy(model_, data_);
    f.potential = potentialEnergy(model_, data_) + springPotentialEnergy(model_, q);
    f.momentum = spatialMomentum(model_, data_).data;
    for (Index i = 0; i < model_.bodies(); ++i) {
      const Vector6<double> hi = data_.X_world[i].applyTranspose(model_.inertia(i) * data_.V[i]).data;
      f.angular_parts += hi.head<3>().norm();
      f.linear_parts += hi.tail<3>().norm();
    }
    if (sys_) {
      f.X_object = sys_->objectPlacement(data_, 0);
      const Motion<double> Vo = sys_->objectTwist(data_, 0);
      const Vector6<double> ho = sys_->objectInertia() * Vo.data;
      f.kinetic += 0.5 * Vo.data.dot(ho);
      const Vector6<double> ho_world = f.X_object.applyTranspose(Force<double>(ho)).data;  // world, about the origin
      f.momentum += ho_world;
      f.angular_parts += ho_world.head<3>().norm();
      f.linear_parts += ho_world.tail<3>().norm();
      f.potential -= sys_->object().mass * model_.gravity().dot(f.X_object.E.transpose() * sys_->object().com + f.X_object.r);
      graspErrors(*sys_, data_, *constraints_, q, v);
      f.constraint_error = largestGraspPoseMismatch(*constraints_);
    }
    return f;
  }

 private:
  const Model<double>& model_;
  const CooperativeSystem<double>* sys_;
  Data<double> data_;
  std::optional<GraspConstraintWorkspace<double>> constraints_;
};

/// Whether energy is conserved: no command, no damper, nothing prescribed (then its drift is a figure of merit).
bool energyConserved(const Model<double>& model, const ScenarioController& c) {
  if (c.type != "none") return false;
  if (model.baseMode() == BaseMode::Flexible && !model.baseDamping().isZero(0.0)) return false;
  for (Index k = 0; k < model.nv(); ++k) {
    if (model.forceLaw(k) == ForceLaw::Prescribed) return false;
    if (model.forceLaw(k) == ForceLaw::SpringDamper && model.damping()[k] != 0.0 &&
        !(k < 6 && model.baseMode() == BaseMode::Flexible))
      return false;
  }
  return true;
}

/// Whether total momentum is conserved: a free-floating base in zero gravity (joint forces are internal).
bool momentumConserved(const Model<double>& model) {
  return model.baseMode() == BaseMode::FreeFloating && model.gravity().isZero(0.0);
}

// ---- output ---------------------------------------------------------------------------------------------------

std::string g17(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x == 0.0 ? 0.0 : x);
  return buf;
}

/// Roll, pitch, yaw (URDF's convention) of a rotation (body axes → world).
Vector3<double> rpyOf(const Matrix3<double>& R) { return urdf::rotationToRpy(R); }

void writeCsv(const std::string& path, const Model<double>& model, bool closed, const std::vector<double>& t,
              const std::vector<VectorXd>& x, const std::vector<Figures>& f) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot open for writing (" + std::strerror(errno) + ")");
  const bool six_dof_base = model.joint(0).type == JointType::Free;
  out << "t";
  for (Index k = 0; k < model.nq(); ++k) out << ",q" << k;
  for (Index k = 0; k < model.nv(); ++k) out << ",v" << k;
  if (six_dof_base) out << ",base_roll,base_pitch,base_yaw";
  if (closed) out << ",object_x,object_y,object_z,object_roll,object_pitch,object_yaw";
  out << ",momentum_ang_x,momentum_ang_y,momentum_ang_z,momentum_lin_x,momentum_lin_y,momentum_lin_z"
         ",kinetic_energy,potential_energy,energy,quaternion_norm_error";
  if (closed) out << ",constraint_error";
  out << "\n";
  for (size_t r = 0; r < t.size(); ++r) {
    out << g17(t[r]);
    for (Index k = 0; k < x[r].size(); ++k) out << "," << g17(x[r][k]);
    if (six_dof_base) {
      const Index at = model.qIndex(0) + model.joint(0).quaternionOffset();
      const Eigen::Quaterniond qb(x[r][at + 3], x[r][at], x[r][at + 1], x[r][at + 2]);
      for (int k = 0; k < 3; ++k) out << "," << g17(rpyOf(qb.normalized().toRotationMatrix())[k]);
    }
    if (closed) {
      for (int k = 0; k < 3; ++k) out << "," << g17(f[r].X_object.r[k]);
      for (int k = 0; k < 3; ++k) out << "," << g17(rpyOf(f[r].X_object.E.transpose())[k]);
    }
    for (int k = 0; k < 6; ++k) out << "," << g17(f[r].momentum[k]);
    out << "," << g17(f[r].kinetic) << "," << g17(f[r].potential) << "," << g17(f[r].kinetic + f[r].potential) << ","
        << g17(f[r].quaternion_error);
    if (closed) out << "," << g17(f[r].constraint_error);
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
  const LoadedModel loaded = loadScenarioRobot(s);
  const Model<double>& model = loaded.model;
  for (const std::string& w : loaded.report.warnings) std::cerr << "unidyn sim: warning: " << w << "\n";
  std::optional<CooperativeSystem<double>> sys;
  if (s.closed()) {
    try {
      sys.emplace(model, s.object, scenarioGrasps(s, model));
    } catch (const ModelError& e) {
      std::string msg = errorMessage(e);
      const std::string prefix = "cooperative system: ";
      if (msg.compare(0, prefix.size(), prefix) == 0) msg.erase(0, prefix.size());
      throw std::runtime_error(s.path + ": " + msg);
    }
  }

  // ---- the initial state
  VectorXd q = neutral(model), v = VectorXd::Zero(model.nv());
  if (a.state) {
    const State st = readState(*a.state, model);
    q = st.q;
    v = st.v;
  } else {
    if (s.sim.q) {
      checkSize(s, *s.sim.q, model.nq(), "initial.q", "nq");
      q = *s.sim.q;
      checkQuaternions(model, q, s.path + ": initial.q");
    }
    if (s.sim.v) {
      checkSize(s, *s.sim.v, model.nv(), "initial.v", "nv");
      v = *s.sim.v;
    }
  }
  if (sys) {
    Data<double> data(model);
    GraspConstraintWorkspace<double> cw(*sys);
    graspErrors(*sys, data, cw, q, v);
    const double before = largestGraspPoseMismatch(cw);
    if (before > 1e-9) {
      const GraspProjectionResult<double> r = projectConfiguration(*sys, data, cw, q);
      std::cerr << "unidyn sim: warning: the initial q does not close the grasps (largest pose mismatch "
                << formatNumber(before, 3) << " m or rad); projected onto them: " << formatNumber(r.error, 3)
                << " after " << r.iterations << " Gauss-Newton steps\n";
      if (!r.converged)
        throw std::runtime_error(s.path + ": initial.q: the projection onto the grasp constraints did not converge (error " +
                                 formatNumber(r.error, 3) + ")");
    }
    const VectorXd v_given = v;
    projectVelocity(*sys, data, cw, q, v);
    if ((v - v_given).lpNorm<Eigen::Infinity>() > 1e-9)
      std::cerr << "unidyn sim: warning: the initial v breaks the grasp constraints; projected onto them (changed by "
                << formatNumber((v - v_given).lpNorm<Eigen::Infinity>(), 3) << ")\n";
  }

  // ---- the integrator
  sim::SimulationOptions opt;
  const std::string method = a.method ? *a.method : s.sim.integrator.method.value_or("adams");
  opt.method = method == "bdf" ? sim::Method::Bdf : method == "rk4" ? sim::Method::Rk4 : sim::Method::Adams;
  opt.rtol = a.rtol ? *a.rtol : s.sim.integrator.rtol.value_or(1e-8);
  opt.atol = a.atol ? *a.atol : s.sim.integrator.atol.value_or(1e-10);
  opt.max_step = a.max_step ? *a.max_step : s.sim.integrator.max_step.value_or(0.0);
  opt.rk4_step = a.step ? *a.step : s.sim.integrator.step.value_or(1e-3);
  if (s.sim.integrator.max_steps) opt.max_steps = *s.sim.integrator.max_steps;
  opt.project = a.project || s.sim.integrator.project.value_or(false);
  opt.controller_period = s.sim.controller.period;
  const double duration = a.duration ? *a.duration : s.sim.duration.value_or(10.0);
  const double output_step = std::min(duration, a.output_step ? *a.output_step : s.sim.output_step.value_or(0.01));
  const std::vector<double> outputs = sim::outputGrid(0.0, duration, output_step);

  Controllers controllers(s, model, sys ? &*sys : nullptr, q);
  Progress progress(duration, !a.quiet);
  const VectorXd x0 = sim::makeState(model, q, v);
  sim::SimulationResult<double> result;
  std::optional<sim::SimulationError> failure;
  try {
    if (sys) {
      Observed<sim::ClosedChainRhs<double>> rhs(progress, *sys, controllers.callback(), s.sim.baumgarte_kp,
                                                s.sim.baumgarte_kd);
      rhs.workspace().settings.on_singular = SingularGrasp::Throw;  // a singular chain ends the run, named
      rhs.setSampled(opt.controller_period > 0);
      result = sim::simulate(rhs, x0, 0.0, outputs, opt);
    } else {
      Observed<sim::OpenChainRhs<double>> rhs(progress, model, controllers.callback());
      rhs.setSampled(opt.controller_period > 0);
      result = sim::simulate(rhs, x0, 0.0, outputs, opt);
    }
  } catch (const sim::SimulationError& e) {
    failure.emplace(e);
    result = e.partialResult();
    if (result.t.empty() || e.time() > result.t.back()) {  // the last good state, after the last output reached
      result.t.push_back(e.time());
      result.x.push_back(e.lastGoodState());
    }
  }
  progress.finish();

  // ---- the figures
  Judge judge(model, sys ? &*sys : nullptr);
  std::vector<Figures> figures;
  for (const VectorXd& x : result.x) figures.push_back(judge.at(x));
  double momentum_drift = 0, energy_drift = 0, quaternion_error = 0, constraint_error = 0;
  // drifts relative to the size of what drifts: total momentum against the largest sum of the bodies' own
  // momenta (angular and linear apart, their units differ), energy against its largest term, over the run (a run
  // that starts at rest, total momentum zero, still has a scale)
  double ang_scale = 0, lin_scale = 0, e_scale = 0;
  for (const Figures& f : figures) {
    quaternion_error = std::max(quaternion_error, f.quaternion_error);
    constraint_error = std::max(constraint_error, f.constraint_error);
    e_scale = std::max({e_scale, std::abs(f.kinetic), std::abs(f.potential)});
    ang_scale = std::max(ang_scale, f.angular_parts);
    lin_scale = std::max(lin_scale, f.linear_parts);
  }
  const Figures& f0 = figures.front();
  for (const Figures& f : figures) {
    const Vector6<double> dh = f.momentum - f0.momentum;
    if (ang_scale > 0) momentum_drift = std::max(momentum_drift, dh.head<3>().norm() / ang_scale);
    if (lin_scale > 0) momentum_drift = std::max(momentum_drift, dh.tail<3>().norm() / lin_scale);
    if (e_scale > 0)
      energy_drift = std::max(energy_drift, std::abs((f.kinetic + f.potential) - (f0.kinetic + f0.potential)) / e_scale);
  }
  const bool h_conserved = momentumConserved(model), e_conserved = energyConserved(model, s.sim.controller);
  const sim::SimulationStatistics& st = result.stats;
  const double reached = result.t.back();
  const double rtf = st.wall_time_s > 0 ? reached / st.wall_time_s : 0.0;

  // tracking at the end
  std::optional<double> track_pos, track_rot, track_joint;
  if (controllers.tracksObject() && !figures.empty()) {
    const Transform<double> Xr = controllers.objectReference(reached);
    const Transform<double>& X = figures.back().X_object;
    track_pos = (X.r - Xr.r).norm();
    track_rot = logSO3<double>(X.E * Xr.E.transpose()).norm();
  } else if (controllers.tracksJoints()) {
    VectorXd e(model.nv()), qf = result.x.back().head(model.nq());
    sim::normalizeQuaternions(model, qf);
    difference(model, controllers.jointReference(reached), qf, e);
    double m = 0;
    for (Index k = 0; k < model.nv(); ++k)
      if (model.forceLaw(k) == ForceLaw::Active) m = std::max(m, std::abs(e[k]));
    track_joint = m;
  }

  // ---- outputs
  if (a.csv) writeCsv(*a.csv, model, sys.has_value(), result.t, result.x, figures);
  const std::string status = failure ? "failed: " + failure->flagName() : "ok";
  if (a.json) {
    Json j;
    j["scenario"] = label;
    j["status"] = status;
    j["method"] = method;
    j["rtol"] = opt.rtol;
    j["atol"] = opt.atol;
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
    j["momentum_drift"] = h_conserved ? Json(momentum_drift) : Json(nullptr);
    j["energy_drift"] = e_conserved ? Json(energy_drift) : Json(nullptr);
    j["quaternion_norm_error"] = quaternion_error;
    j["constraint_error"] = sys ? Json(constraint_error) : Json(nullptr);
    j["tracking_error"] = track_pos ? Json{{"object_position", *track_pos}, {"object_rotation", *track_rot}}
                          : track_joint ? Json{{"joint", *track_joint}} : Json(nullptr);
    if (failure) j["error"] = failure->what();
    writeJson(std::cout, j, 2);
    std::cout << "\n";
  } else {
    std::ostream& os = std::cout;
    os << "unidyn sim: " << label << "\n";
    os << "  model        " << model.bodies() << " bodies, nq = " << model.nq() << ", nv = " << model.nv() << ", "
       << toString(model.baseMode()) << " base" << (sys ? ", " + std::to_string(sys->grasps()) + " grasps on the object" : "") << "\n";
    os << "  controller   " << s.sim.controller.type
       << (opt.controller_period > 0 ? " (sampled every " + formatNumber(opt.controller_period) + " s)" : "") << "\n";
    os << "  integrator   " << method;
    if (opt.method == sim::Method::Rk4) os << ", step " << formatNumber(opt.rk4_step);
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
       << " us per RHS evaluation (controller and integrator included)\n";
    os << "  momentum     drift " << formatNumber(momentum_drift, 3) << " of the bodies' momenta"
       << (h_conserved ? "" : " (not conserved here: not a figure of merit)") << "\n";
    if (e_conserved) os << "  energy       drift " << formatNumber(energy_drift, 3) << " of its largest term\n";
    else os << "  energy       not conserved here (the controller, thrusters or dampers work on the system)\n";
    os << "  quaternions  largest norm error " << formatNumber(quaternion_error, 3) << "\n";
    if (sys) os << "  constraints  largest grasp pose mismatch " << formatNumber(constraint_error, 3) << " m or rad\n";
    if (track_pos)
      os << "  tracking     object " << formatNumber(*track_pos, 3) << " m, " << formatNumber(*track_rot, 3)
         << " rad from its reference at the end\n";
    if (track_joint) os << "  tracking     largest joint error " << formatNumber(*track_joint, 3) << " at the end\n";
    if (a.csv) os << "  csv          " << *a.csv << " (" << result.t.size() << " rows)\n";
  }

  if (a.plot) {
    std::string csv = a.csv.value_or("");
    std::optional<std::filesystem::path> tmp;
    if (csv.empty()) {
      tmp = std::filesystem::temp_directory_path() / ("unidyn-sim-" + std::to_string(::getpid()) + ".csv");
      csv = tmp->string();
      writeCsv(csv, model, sys.has_value(), result.t, result.x, figures);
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
