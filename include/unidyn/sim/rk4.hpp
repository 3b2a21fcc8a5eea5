#pragma once
/// The classical fixed-step Runge–Kutta method (RK4) in plain Eigen on the state x = [q; v] (sim/state.hpp), so
/// the simulator core runs and is tested without SUNDIALS:
///   k1 = f(t, x),  k2 = f(t + h/2, x + h/2 k1),  k3 = f(t + h/2, x + h/2 k2),  k4 = f(t + h, x + h k3)
///   x ← x + h/6 (k1 + 2 k2 + 2 k3 + k4), then every quaternion normalised.
/// The stages combine in the ambient coordinates (a vector space), so the method keeps its order 4; the
/// normalisation is a projection onto the unit sphere, where the exact solution lies, which changes x by no more
/// than the local error (tests/test_sim.cpp measures the order). simulateRk4 drives it over the output grid and
/// the controller's sample instants: each interval between consecutive ones is split into equal steps no longer
/// than options.rk4_step, so both are hit exactly. No heap allocation per step.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <string>

#include "unidyn/sim/simulation.hpp"
#include "unidyn/sim/state.hpp"

namespace unidyn::sim {

/// RK4's stage buffers for a state of size n.
template <typename S>
class Rk4 {
 public:
  explicit Rk4(Index n)
      : k1_(VectorX<S>::Zero(n)), k2_(VectorX<S>::Zero(n)), k3_(VectorX<S>::Zero(n)), k4_(VectorX<S>::Zero(n)),
        xs_(VectorX<S>::Zero(n)) {}

  /// One step of size h from (t, x), x in place; quaternions normalised after it. Rhs: sim/rhs.hpp's interface.
  template <typename Rhs>
  void step(Rhs& rhs, S t, VectorX<S>& x, S h) {
    const S h2 = h / S(2);
    rhs(t, x, k1_);
    xs_ = x + h2 * k1_;
    rhs(t + h2, xs_, k2_);
    xs_ = x + h2 * k2_;
    rhs(t + h2, xs_, k3_);
    xs_ = x + h * k3_;
    rhs(t + h, xs_, k4_);
    x += (h / S(6)) * (k1_ + S(2) * (k2_ + k3_) + k4_);
    normalizeQuaternions(rhs.model(), x.head(rhs.model().nq()));
  }

 private:
  VectorX<S> k1_, k2_, k3_, k4_, xs_;
};

/// Integrates ẋ = rhs(t, x) from (t0, x0) with RK4 through the output times (increasing, after t0; the last is the
/// final time), sampling the controller every options.controller_period if it is positive. Returns the states at
/// t0 and at each output time (x0's quaternions normalised). Throws BasicSimulationError<S> (SimulationError for double; flag names
/// RK4_NONFINITE_STATE, RK4_RHS_EXCEPTION with the callback's exception nested) with the last good state.
template <typename Rhs>
SimulationResult<typename Rhs::Scalar> simulateRk4(Rhs& rhs, const VectorX<typename Rhs::Scalar>& x0, double t0,
                                                   const std::vector<double>& output_times,
                                                   const SimulationOptions& options) {
  using S = typename Rhs::Scalar;
  const auto wall0 = std::chrono::steady_clock::now();
  detail::checkRun(rhs.size(), x0.size(), t0, output_times, "simulateRk4");
  if (!(options.rk4_step > 0) || !std::isfinite(options.rk4_step))
    throw std::invalid_argument("unidyn: simulateRk4: options.rk4_step must be finite and > 0");
  const Model<S>& model = rhs.model();
  const double t_final = output_times.back();
  const double Ts = options.controller_period;
  const bool sampled = Ts > 0;

  SimulationResult<S> res;
  VectorX<S> x = x0, x_good;
  normalizeQuaternions(model, x.head(model.nq()));
  res.t.push_back(t0);
  res.x.push_back(x);
  Rk4<S> rk(rhs.size());
  rhs.setSampled(sampled);
  const long calls0 = rhs.controllerCalls();
  long k = 0;  // the next sample's index
  double t = t0;
  const auto fail = [&](const char* name, const std::string& what) {
    res.stats.controller_calls = rhs.controllerCalls() - calls0;
    res.stats.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    return BasicSimulationError<S>(-1, name, t, x_good, res, what);
  };
  try {
    if (sampled) {
      rhs.sample(S(t0), x);
      ++k;
    }
    for (const double tout : output_times) {
      while (t < tout) {
        double target = tout;
        const bool at_sample = sampled && detail::sampleBefore(t0, Ts, k, t_final) &&
                               detail::sampleTime(t0, Ts, k) <= tout;
        if (at_sample) target = detail::sampleTime(t0, Ts, k);
        const double n = std::max(1.0, std::ceil((target - t) / options.rk4_step - 1e-9));
        const double h = (target - t) / n;
        const double t_start = t;
        for (long i = 0; i < static_cast<long>(n); ++i) {
          x_good = x;
          rk.step(rhs, S(t), x, S(h));
          ++res.stats.steps;
          res.stats.rhs_evals += 4;
          res.stats.last_step = h;
          t = t_start + static_cast<double>(i + 1) * h;
          if (!x.allFinite()) {
            t = t_start + static_cast<double>(i) * h;
            throw fail("RK4_NONFINITE_STATE", "the state became NaN or infinite in the next step");
          }
        }
        t = target;
        if (at_sample) {
          rhs.sample(S(t), x);
          ++k;
        }
      }
      res.t.push_back(tout);
      res.x.push_back(x);
    }
  } catch (const BasicSimulationError<S>&) {
    throw;
  } catch (...) {
    if (x_good.size() == 0) x_good = x;
    std::string what = "an exception in a callback";
    try {
      throw;
    } catch (const std::exception& e) {
      what += std::string(": ") + e.what();
    } catch (...) {
    }
    std::throw_with_nested(fail("RK4_RHS_EXCEPTION", what));
  }
  res.stats.last_order = 4;
  res.stats.controller_calls = rhs.controllerCalls() - calls0;
  res.stats.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace unidyn::sim
