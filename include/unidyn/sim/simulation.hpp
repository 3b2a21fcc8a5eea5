#pragma once
/// What every simulation driver (sim/rk4.hpp, sim/cvode.hpp) takes and gives back: the options, the output grid,
/// the controller's sample instants, the trajectory with the integrator's statistics and the events found, and
/// SimulationError, the one exception a failed run throws (naming the failure and the time, carrying the last good
/// state and the trajectory up to it).

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "unidyn/spatial/types.hpp"

namespace unidyn::sim {

enum class Method {
  Adams,  // CVODE, Adams–Moulton with fixed-point iteration: non-stiff systems
  Bdf,    // CVODE, BDF with Newton and a dense direct linear solver (difference-quotient Jacobian): stiff systems
  Rk4,    // fixed-step classical Runge–Kutta in plain Eigen (sim/rk4.hpp): no SUNDIALS needed
};

inline const char* toString(Method m) {
  switch (m) {
    case Method::Adams: return "adams";
    case Method::Bdf: return "bdf";
    case Method::Rk4: return "rk4";
  }
  return "unknown";
}

struct SimulationOptions {
  Method method = Method::Adams;
  double rtol = 1e-8;         // CVODE relative tolerance
  double atol = 1e-10;        // CVODE absolute tolerance (every component)
  long max_steps = 100000;    // CVODE steps at most per call toward one output time (CVodeSetMaxNumSteps; CVODE's
                              // own default of 500 ends long outputs in CV_TOO_MUCH_WORK)
  double max_step = 0;        // CVODE's largest step; 0: unbounded
  double rk4_step = 1e-3;     // RK4's step (the largest: each interval between output and sample times is split
                              // into equal steps no longer than this)
  double controller_period = 0;  // > 0: the controller is sampled every controller_period and held (ZOH); 0: it
                                 // is called at every right-hand-side evaluation
  long max_recoverable_failures = 20;  // CVODE: non-finite evaluations returned as recoverable in a row, none of
                                       // them getting past the earliest one's time, before the run fails
  bool project = false;  // CVODE BDF: after each step, project the state onto its manifold (CVodeSetProjFn): unit
                         // quaternions, and a closed chain's grasp constraints on q and v (the right-hand side's
                         // project()). CVODE projects with BDF only: with Adams the run fails with CV_ILL_INPUT
};

/// The integrator's work, summed over restarts (CVODE restarts at each controller sample).
struct SimulationStatistics {
  long steps = 0;                          // internal steps
  long rhs_evals = 0;                      // right-hand-side evaluations by the integrator
  long rhs_evals_jacobian = 0;             // ... of those for difference-quotient Jacobians (BDF)
  long jacobian_evals = 0;                 // Jacobian evaluations (BDF)
  long linear_solver_setups = 0;           // BDF
  long error_test_failures = 0;
  long nonlinear_iterations = 0;
  long nonlinear_convergence_failures = 0;
  long recoverable_rhs_failures = 0;       // evaluations returned to CVODE as recoverable (non-finite state or ẋ)
  long root_evals = 0;                     // event-function evaluations
  long restarts = 0;                       // CVodeReInit calls (controller samples)
  long projections = 0;                    // CVODE projection evaluations (options.project)
  long controller_calls = 0;
  double last_step = 0;                    // the last step taken
  int last_order = 0;                      // its order (RK4: 4)
  double wall_time_s = 0;                  // the driver's wall-clock time
};

/// One root of an event function.
struct EventRecord {
  double t = 0;
  int index = 0;      // which component of g
  int direction = 0;  // +1: g rose through zero, −1: fell
};

/// The state at t0 and at each output time reached, the statistics and the events (in time order).
template <typename S>
struct SimulationResult {
  std::vector<double> t;
  std::vector<VectorX<S>> x;
  SimulationStatistics stats;
  std::vector<EventRecord> events;
  bool stopped_by_event = false;  // a terminal event ended the run (its time is t.back())
};

/// A failed run: the integrator's flag (its CVODE name, e.g. CV_TOO_MUCH_WORK, or the driver's own for RK4), the
/// time reached, the last good state (the integrator's last successful step) and the result up to there. An
/// exception thrown inside a callback is nested (std::rethrow_if_nested gives it back).
template <typename S>
class BasicSimulationError : public std::runtime_error {
 public:
  BasicSimulationError(int flag, std::string flag_name, double time, VectorX<S> state, SimulationResult<S> partial,
                       const std::string& detail)
      : std::runtime_error("unidyn: simulation failed at t = " + formatTime(time) + ": " + flag_name +
                           (detail.empty() ? std::string() : ": " + detail)),
        flag_(flag),
        flag_name_(std::move(flag_name)),
        time_(time),
        state_(std::move(state)),
        partial_(std::move(partial)) {}

  int flag() const { return flag_; }
  const std::string& flagName() const { return flag_name_; }
  double time() const { return time_; }
  const VectorX<S>& lastGoodState() const { return state_; }
  const SimulationResult<S>& partialResult() const { return partial_; }

 private:
  static std::string formatTime(double t) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", t);
    return buf;
  }
  int flag_;
  std::string flag_name_;
  double time_;
  VectorX<S> state_;
  SimulationResult<S> partial_;
};
using SimulationError = BasicSimulationError<double>;

/// The output grid t0 + k · step, k = 1, 2, …, ending exactly at t_final (the last interval may be shorter): the
/// output times after t0. Times within 1e-9 step of t_final merge into it.
inline std::vector<double> outputGrid(double t0, double t_final, double step) {
  if (!(step > 0) || !(t_final > t0) || !std::isfinite(step) || !std::isfinite(t_final) || !std::isfinite(t0))
    throw std::invalid_argument("unidyn: sim::outputGrid: needs t_final > t0 and step > 0 (finite)");
  std::vector<double> out;
  for (long k = 1;; ++k) {
    const double t = t0 + static_cast<double>(k) * step;  // no accumulated sum: each time from k
    if (t >= t_final - 1e-9 * step) break;
    out.push_back(t);
  }
  out.push_back(t_final);
  return out;
}

namespace detail {

// The controller's k-th sample instant (k from 0 at t0), computed from k, never by summing periods.
inline double sampleTime(double t0, double period, long k) { return t0 + static_cast<double>(k) * period; }

// Whether sample k lies before t_final (samples within 1e-9 period of t_final belong to the next run): a run of
// length T with period Ts makes exactly T / Ts controller calls when T / Ts is an integer.
inline bool sampleBefore(double t0, double period, long k, double t_final) {
  return sampleTime(t0, period, k) < t_final - 1e-9 * period;
}

inline void checkRun(Index n, Index x0_size, double t0, const std::vector<double>& outputs, const char* who) {
  if (x0_size != n)
    throw std::invalid_argument(std::string("unidyn: ") + who + ": x0 has " + std::to_string(x0_size) +
                                " entries, the right-hand side's state has " + std::to_string(n));
  if (outputs.empty()) throw std::invalid_argument(std::string("unidyn: ") + who + ": no output time");
  double prev = t0;
  for (size_t k = 0; k < outputs.size(); ++k) {
    if (!(outputs[k] > prev) || !std::isfinite(outputs[k]))
      throw std::invalid_argument(std::string("unidyn: ") + who + ": output_times[" + std::to_string(k) +
                                  "] must be finite and increasing after t0");
    prev = outputs[k];
  }
}

}  // namespace detail

}  // namespace unidyn::sim
