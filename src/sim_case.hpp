#pragma once
// One simulation of a scenario (scenario.hpp), as `unidyn sim` runs it and `unidyn bench --sim` times it: the
// robot, the held object's cooperative system or the captured object, the checked initial state, the controller,
// the integrator's options; the run itself; and the figures the run is judged by (momentum, energy, quaternion and
// constraint drift). sim.cpp prints, writes and plots; bench_sim.cpp times. The heavy parts (controllers, the
// drivers' instantiations) live in sim_case.cpp behind this header, so its users compile quickly.
//
// A capture (the scenario's `capture`): the object is a free body until the hand closes on it. Until then the
// system is the robot with the object on a floating joint from its base (a free body: the joint carries no force),
// integrated as an open chain with root finding on the hand–handle distance; at the root the hand welds to the
// object where it is, by a perfectly plastic impact (algorithm/impact.hpp, which conserves total momentum), and
// the run goes on as the robot holding the object (the closed-chain right-hand side).

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scenario.hpp"
#include "unidyn/sim/simulation.hpp"

namespace unidyn::cli {

/// The command line's overrides of the scenario (unset: the scenario's value, else the default).
struct SimSettings {
  std::optional<std::string> state_file;  // --state: the initial q, v
  std::optional<std::string> method;      // adams | bdf | rk4
  std::optional<double> rtol, atol, duration, output_step, step, max_step;
  bool project = false;
};

/// The figures of one output row (the named CSV columns).
struct Figures {
  Vector6<double> momentum = Vector6<double>::Zero();  // world, about the origin, angular first (object included)
  double angular_parts = 0, linear_parts = 0;          // Σ over the bodies of |their own momentum| (the scale)
  double kinetic = 0, potential = 0;                   // J (potential: gravity and springs)
  double quaternion_error = 0;
  double constraint_error = 0;                         // the largest grasp pose mismatch (m and rad); NaN before a capture
  double capture_distance = 0;                         // a capture: the hand's origin from the handle's (m)
  Transform<double> X_object;                          // world → object (an object scenario)
};

/// The weld of a capture run.
struct CaptureRecord {
  double t = 0;               // when the hand closed
  double distance = 0;        // its origin's distance from the handle's then (m)
  double energy_lost = 0;     // kinetic energy lost in the impact (J)
  double momentum_jump = 0;   // |Δh| across the impact, relative to the bodies' momenta (rounding only)
  double twist_mismatch = 0;  // the object's twist after the impact, as a free body against through the grasp
};

/// A run: the rows (t, the robot's x = [q; v] and their figures), the integrator's statistics (summed over the
/// phases of a capture), the failure if it failed (the rows then end at the last good state) and the capture.
struct SimRun {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> x;
  std::vector<Figures> figures;  // empty when run without judging
  sim::SimulationStatistics stats;
  std::optional<sim::SimulationError> failure;
  std::optional<CaptureRecord> capture;
  double reached() const { return t.empty() ? 0.0 : t.back(); }
};

/// The drift figures of a judged run (relative, as the summary prints them).
struct Drifts {
  double momentum = 0, energy = 0, quaternion = 0, constraint = 0;
  bool momentum_conserved = false, energy_conserved = false;
};

/// How far the controller is from its reference at the end (what applies to its type).
struct Tracking {
  std::optional<double> object_position, object_rotation, joint;
};

class SimulationCase {
 public:
  /// Builds everything and checks the initial state; warnings (a projected initial state) go to `warn`.
  SimulationCase(const Scenario& scenario, const SimSettings& settings, const std::function<void(const std::string&)>& warn);
  ~SimulationCase();
  SimulationCase(const SimulationCase&) = delete;
  SimulationCase& operator=(const SimulationCase&) = delete;

  const Model<double>& model() const;            // the robot
  const CooperativeSystem<double>* system() const;  // the held object's system (nullptr otherwise)
  bool hasObject() const;                          // held or captured: the CSV's object columns
  bool capturing() const;
  const sim::SimulationOptions& options() const;
  const std::string& method() const;               // adams | bdf | rk4
  double duration() const;
  const std::vector<double>& outputs() const;      // the output grid after t = 0
  const std::string& controllerType() const;
  const std::vector<std::string>& loadWarnings() const;  // the URDF loader's

  /// Runs the scenario from t = 0. progress(t) is called at every right-hand-side evaluation; judge: compute
  /// every row's figures (off for timing).
  SimRun run(const std::function<void(double)>& progress = {}, bool judge = true);
  Drifts drifts(const SimRun& run) const;
  Tracking tracking(const SimRun& run);

  // ---- for the benchmarks: the first phase's right-hand side and its controller, alone
  Eigen::VectorXd initialState() const;  // the first phase's x0
  /// ẋ = f(t, x) of the first phase, the controller called as the run calls it.
  void evaluate(double t, const Eigen::VectorXd& x, Eigen::VectorXd& xdot);
  /// The controller's command at (t, x) of the first phase (zero for none), into tau (resized to nv).
  void command(double t, const Eigen::VectorXd& x, Eigen::VectorXd& tau);
  /// The first phase's right-hand side without the controller (τ = 0): the dynamics' share.
  void evaluateUncontrolled(double t, const Eigen::VectorXd& x, Eigen::VectorXd& xdot);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace unidyn::cli
