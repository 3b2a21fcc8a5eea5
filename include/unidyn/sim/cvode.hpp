#pragma once
/// SUNDIALS CVODE (6.x: SUNContext, serial N_Vector, sunrealtype) driving a right-hand side of sim/rhs.hpp on the
/// state x = [q; v] (sim/state.hpp). Component `cvode` of the CMake package (target unidyn::cvode).
///
///   Adams   CV_ADAMS with SUNNonlinSol_FixedPoint: non-stiff systems (CVODE's projection hook is BDF only, so the
///           quaternions are ambient coordinates normalised before each use, and ‖q‖'s drift is measured)
///   BDF     CV_BDF with Newton, SUNDenseMatrix + SUNLinSol_Dense, difference-quotient Jacobian: stiff systems;
///           with options.project, each step is projected onto the manifold (CVodeSetProjFn: unit quaternions,
///           a closed chain's grasp constraints), its error estimate left unprojected
///
/// Every SUNDIALS object (context, vector, matrix, linear and nonlinear solvers, CVODE memory) is owned by one RAII
/// holder and freed on every path, exceptions included. Outputs: CVode(CV_NORMAL) toward each output time.
/// A sampled controller (options.controller_period > 0) is a zero-order hold: the right-hand side jumps at each
/// sample, so the integrator stops there exactly (CVodeSetStopTime), the command is sampled, the quaternions are
/// renormalised and CVODE restarts (CVodeReInit, at order 1: a multistep history across a jump would be wrong);
/// a run of length T makes exactly T / Ts controller calls. Events: root finding (CVodeRootInit) on a user
/// function g(t, x); each root is reported once (a guard drops a repeat of the same component at the same time).
///
/// Failures: every negative CVODE flag becomes a SimulationError naming it (CVodeGetReturnFlagName) with the time
/// and the last good state (CVODE's last successful step) and the trajectory up to it. A non-finite state or ẋ is
/// returned to CVODE as recoverable (1), so that it retries with a smaller step; if options.max_recoverable_failures
/// (20) such returns in a row never get
/// past the earliest time they happened at, the run fails (the message says so). An exception in a callback is
/// caught there (none crosses CVODE's C frames), stored, the callback and every later one return −1, and after CVode
/// returns it is thrown nested inside the SimulationError (an exception at a controller sample, which runs
/// outside CVODE, likewise, flag name CONTROLLER_EXCEPTION). The flag is CVODE's: CV_RHSFUNC_FAIL with BDF; with
/// Adams CV_CONV_FAILURE (its fixed-point iteration counts a failed evaluation as a convergence failure). CVODE's own messages are captured, not printed, and
/// end up in the error's what().

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include <cvode/cvode.h>
#include <cvode/cvode_proj.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "unidyn/sim/rk4.hpp"
#include "unidyn/sim/simulation.hpp"
#include "unidyn/sim/state.hpp"

namespace unidyn::sim {

/// Event functions for root finding: g(t, x, g_out) fills `count` values; a root is where one changes sign. x is
/// the integrator's state (its quaternions not normalised). g must stay finite (a NaN makes CVODE's root finder
/// loop, llnl/sundials#258, so a non-finite value fails the run with CV_RTFUNC_FAIL).
struct EventFunctions {
  int count = 0;
  std::function<void(double t, const Eigen::Ref<const VectorX<double>>& x, Eigen::Ref<VectorX<double>> g)> g;
  std::vector<int> direction;  // empty: both; else per component +1 (rising only), −1 (falling only), 0 (both)
  bool terminal = false;       // stop the run at the first root
};

/// The name CVODE gives a return flag ("CV_TOO_MUCH_WORK", …).
inline std::string cvodeFlagName(int flag) {
  char* p = CVodeGetReturnFlagName(flag);  // malloc'ed by CVODE: ours to free
  std::string s = p ? p : "CV_UNKNOWN";
  std::free(p);
  return s;
}

namespace detail {

// The SUNDIALS objects of one run, freed in reverse order of creation (members are destroyed in reverse order of
// declaration): CVODE memory first, the context last.
struct CvodeHandles {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver ls = nullptr;
  SUNNonlinearSolver nls = nullptr;
  void* mem = nullptr;

  CvodeHandles() = default;
  CvodeHandles(const CvodeHandles&) = delete;
  CvodeHandles& operator=(const CvodeHandles&) = delete;
  ~CvodeHandles() {
    if (mem) CVodeFree(&mem);
    if (nls) SUNNonlinSolFree(nls);
    if (ls) SUNLinSolFree(ls);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

// What the C callbacks reach through user_data.
// Whether Rhs has bool project(VectorX<double>& x) (sim/rhs.hpp).
template <typename Rhs, typename = void>
struct HasProject : std::false_type {};
template <typename Rhs>
struct HasProject<Rhs, std::void_t<decltype(std::declval<Rhs&>().project(std::declval<VectorX<double>&>()))>>
    : std::true_type {};

template <typename Rhs>
struct CvodeCallbacks {
  Rhs* rhs = nullptr;
  Index n = 0;
  const EventFunctions* events = nullptr;
  std::exception_ptr pending;  // an exception caught in a callback, thrown after CVode returns
  std::string message;         // CVODE's last error or warning message
  long recoverable = 0;        // evaluations returned as recoverable
  // CVODE 6.4 retries a step after a negative return from the right-hand side inside its fixed-point iteration
  // (measured with Adams: an exception at t > 0.2, returned as −1, made it creep toward 0.2 for 10⁵ steps, ending in
  // CV_TOO_MUCH_WORK); and recoverable returns from some t on make it creep the same way. So once a callback has
  // failed for good, every later call fails too, and a run of recoverable returns that never gets past its earliest
  // time (e.g. a NaN command from some t on) turns fatal after max_streak of them.
  bool fatal = false;
  std::string nonfinite;  // why the recoverable returns turned fatal
  long streak = 0, max_streak = 20;
  double t_fail = 0;

  static int rhsFn(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* cb = static_cast<CvodeCallbacks*>(user);
    if (cb->fatal) return -1;  // after a callback's exception: fail every attempt (see `fatal`)
    try {
      const Eigen::Map<const VectorX<double>> x(N_VGetArrayPointer(y), cb->n);
      Eigen::Map<VectorX<double>> xd(N_VGetArrayPointer(ydot), cb->n);
      bool finite = x.allFinite();
      if (finite) {
        (*cb->rhs)(t, x, xd);
        finite = xd.allFinite();
      }
      if (!finite) {
        ++cb->recoverable;
        if (cb->streak == 0 || t < cb->t_fail) cb->t_fail = t;
        if (++cb->streak > cb->max_streak) {
          cb->fatal = true;
          char when[40];
          std::snprintf(when, sizeof when, "%.17g", cb->t_fail);
          cb->nonfinite = std::string("the state or right-hand side is not finite from t = ") + when + " on (" + std::to_string(cb->streak) +
                          " evaluations returned to CVODE as recoverable did not get past it)";
          return -1;
        }
        return 1;  // recoverable: CVODE retries with a smaller step
      }
      if (cb->streak > 0 && t > cb->t_fail) cb->streak = 0;  // got past the trouble: it was transient
      return 0;
    } catch (...) {
      cb->pending = std::current_exception();
      cb->fatal = true;
      return -1;
    }
  }

  // The projection (options.project): corr = P(y) − y, with P the right-hand side's project(). A projection that
  // does not converge is recoverable (CVODE retries with a smaller step); an exception is stored, as in rhsFn.
  static int projFn(sunrealtype, N_Vector y, N_Vector corr, sunrealtype, N_Vector, void* user) {
    auto* cb = static_cast<CvodeCallbacks*>(user);
    if (cb->fatal) return -1;
    try {
      const Eigen::Map<const VectorX<double>> x(N_VGetArrayPointer(y), cb->n);
      Eigen::Map<VectorX<double>> c(N_VGetArrayPointer(corr), cb->n);
      if (!x.allFinite()) return 1;
      cb->projected = x;
      if (!cb->rhs->project(cb->projected)) return 1;
      c = cb->projected - x;
      return 0;
    } catch (...) {
      cb->pending = std::current_exception();
      cb->fatal = true;
      return -1;
    }
  }
  VectorX<double> projected;  // projFn's buffer (sized once)

  static int rootFn(sunrealtype t, N_Vector y, sunrealtype* gout, void* user) {
    auto* cb = static_cast<CvodeCallbacks*>(user);
    if (cb->fatal) return -1;
    try {
      const Eigen::Map<const VectorX<double>> x(N_VGetArrayPointer(y), cb->n);
      Eigen::Map<VectorX<double>> g(gout, cb->events->count);
      cb->events->g(t, x, g);
      if (!g.allFinite())
        throw std::runtime_error("the event function returned a non-finite value at t = " + std::to_string(t));
      return 0;
    } catch (...) {
      cb->pending = std::current_exception();
      cb->fatal = true;
      return -1;
    }
  }

  static void errFn(int, const char* module, const char* function, char* msg, void* user) {
    auto* cb = static_cast<CvodeCallbacks*>(user);
    try {
      cb->message = std::string(module ? module : "") + "::" + (function ? function : "") + ": " + (msg ? msg : "");
    } catch (...) {  // nothing may leave a C callback
    }
  }
};

// Adds the counters of the CVODE memory (reset by CVodeReInit) to s.
inline void accumulateCvodeStats(void* mem, bool bdf, SimulationStatistics& s, bool projecting = false) {
  if (projecting) {
    long nproj = 0;
    if (CVodeGetNumProjEvals(mem, &nproj) == CV_SUCCESS) s.projections += nproj;
  }
  long nst = 0, nfe = 0, nsetups = 0, netf = 0, nni = 0, ncfn = 0, nge = 0;
  int qlast = 0, qcur = 0;
  sunrealtype h0 = 0, hlast = 0, hcur = 0, tcur = 0;
  CVodeGetIntegratorStats(mem, &nst, &nfe, &nsetups, &netf, &qlast, &qcur, &h0, &hlast, &hcur, &tcur);
  CVodeGetNonlinSolvStats(mem, &nni, &ncfn);
  s.steps += nst;
  s.rhs_evals += nfe;
  s.linear_solver_setups += nsetups;
  s.error_test_failures += netf;
  s.nonlinear_iterations += nni;
  s.nonlinear_convergence_failures += ncfn;
  if (CVodeGetNumGEvals(mem, &nge) == CV_SUCCESS) s.root_evals += nge;
  if (nst > 0) {
    s.last_step = hlast;
    s.last_order = qlast;
  }
  if (bdf) {
    long nje = 0, nfeLS = 0;
    CVodeGetNumJacEvals(mem, &nje);
    CVodeGetNumLinRhsEvals(mem, &nfeLS);
    s.jacobian_evals += nje;
    s.rhs_evals_jacobian += nfeLS;
  }
}

}  // namespace detail

/// Integrates ẋ = rhs(t, x) with CVODE (options.method Adams or Bdf) from (t0, x0) through the output times
/// (increasing, after t0; the last is the final time). Returns the states at t0 and each output time (x0's
/// quaternions normalised), the statistics, and the roots of `events` (if given). Throws SimulationError.
template <typename Rhs>
SimulationResult<double> simulateCvode(Rhs& rhs, const VectorX<double>& x0, double t0,
                                       const std::vector<double>& output_times, const SimulationOptions& options,
                                       const EventFunctions* events = nullptr) {
  static_assert(std::is_same<typename Rhs::Scalar, sunrealtype>::value,
                "simulateCvode: the right-hand side's scalar must be sunrealtype (double)");
  const auto wall0 = std::chrono::steady_clock::now();
  detail::checkRun(rhs.size(), x0.size(), t0, output_times, "simulateCvode");
  if (options.method != Method::Adams && options.method != Method::Bdf)
    throw std::invalid_argument("unidyn: simulateCvode: options.method must be adams or bdf (rk4: simulateRk4)");
  if (!(options.rtol > 0) || !(options.atol > 0) || options.max_steps <= 0 || !(options.max_step >= 0))
    throw std::invalid_argument("unidyn: simulateCvode: rtol, atol, max_steps must be > 0 and max_step >= 0");
  if (events && events->count > 0 &&
      (!events->g || (!events->direction.empty() && static_cast<int>(events->direction.size()) != events->count)))
    throw std::invalid_argument("unidyn: simulateCvode: events need g, and direction empty or of size count");

  const Model<double>& model = rhs.model();
  const Index n = rhs.size();
  const bool bdf = options.method == Method::Bdf;
  const double t_final = output_times.back();
  const double Ts = options.controller_period;
  const bool sampled = Ts > 0;
  const bool with_events = events && events->count > 0;

  detail::CvodeHandles h;
  detail::CvodeCallbacks<Rhs> cb;
  cb.rhs = &rhs;
  cb.n = n;
  cb.events = with_events ? events : nullptr;
  cb.max_streak = options.max_recoverable_failures;
  SimulationResult<double> res;
  double t = t0;
  VectorX<double> x_last = x0;  // the last state CVODE returned
  const long calls0 = rhs.controllerCalls();
  bool projecting = false;  // CVODE accepted the projection function

  const auto finishStats = [&] {
    if (h.mem) detail::accumulateCvodeStats(h.mem, bdf, res.stats, projecting);
    res.stats.recoverable_rhs_failures = cb.recoverable;
    res.stats.controller_calls = rhs.controllerCalls() - calls0;
    res.stats.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  };
  // A failure: the flag by name, the time, the last good state, the result so far; a stored callback exception
  // nested inside.
  const auto fail = [&](int flag, const std::string& name, double when, const VectorX<double>& state) {
    finishStats();
    const std::exception_ptr cause = cb.pending;
    std::string what = cb.nonfinite.empty() ? cb.message : cb.nonfinite + "; CVODE: " + cb.message;
    if (cause) {
      try {
        std::rethrow_exception(cause);
      } catch (const std::exception& e) {
        what = std::string("exception in a callback: ") + e.what();
      } catch (...) {
        what = "exception in a callback";
      }
    }
    SimulationError err(flag, name, when, state, res, what);
    if (!cause) throw err;
    try {
      std::rethrow_exception(cause);
    } catch (...) {
      std::throw_with_nested(err);
    }
  };
  const auto check = [&](int flag, const char* call) {
    if (flag < 0) {
      cb.message = std::string(call) + (cb.message.empty() ? "" : " (" + cb.message + ")");
      fail(flag, cvodeFlagName(flag), t, x_last);  // at set-up: t0, x0
    }
  };
  const auto need = [&](const void* p, const char* call) {
    if (!p) {
      cb.message = std::string(call) + " returned null";
      fail(CV_MEM_FAIL, "CV_MEM_FAIL", t, x_last);
    }
  };

  check(SUNContext_Create(nullptr, &h.ctx), "SUNContext_Create");
  h.y = N_VNew_Serial(static_cast<sunindextype>(n), h.ctx);
  need(h.y, "N_VNew_Serial");
  Eigen::Map<VectorX<double>> y(N_VGetArrayPointer(h.y), n);
  y = x0;
  normalizeQuaternions(model, y.head(model.nq()));
  x_last = y;
  res.t.push_back(t0);
  res.x.push_back(y);

  rhs.setSampled(sampled);
  long k = 0;  // the next controller sample's index
  // the controller's samples run in our frames, not CVODE's: an exception there fails the run the same way
  const auto sampleAt = [&](double when) {
    try {
      rhs.sample(when, y);
    } catch (...) {
      cb.pending = std::current_exception();
      cb.fatal = true;
      fail(0, "CONTROLLER_EXCEPTION", when, VectorX<double>(y));
    }
  };
  if (sampled) {
    sampleAt(t0);
    ++k;
  }
  const auto segmentEnd = [&] {
    return sampled && detail::sampleBefore(t0, Ts, k, t_final) ? detail::sampleTime(t0, Ts, k) : t_final;
  };

  h.mem = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, h.ctx);
  need(h.mem, "CVodeCreate");
  check(CVodeSetErrHandlerFn(h.mem, &detail::CvodeCallbacks<Rhs>::errFn, &cb), "CVodeSetErrHandlerFn");
  check(CVodeInit(h.mem, &detail::CvodeCallbacks<Rhs>::rhsFn, t0, h.y), "CVodeInit");
  check(CVodeSetUserData(h.mem, &cb), "CVodeSetUserData");
  check(CVodeSStolerances(h.mem, options.rtol, options.atol), "CVodeSStolerances");
  check(CVodeSetMaxNumSteps(h.mem, options.max_steps), "CVodeSetMaxNumSteps");
  if (options.max_step > 0) check(CVodeSetMaxStep(h.mem, options.max_step), "CVodeSetMaxStep");
  if (bdf) {
    h.A = SUNDenseMatrix(static_cast<sunindextype>(n), static_cast<sunindextype>(n), h.ctx);
    need(h.A, "SUNDenseMatrix");
    h.ls = SUNLinSol_Dense(h.y, h.A, h.ctx);
    need(h.ls, "SUNLinSol_Dense");
    check(CVodeSetLinearSolver(h.mem, h.ls, h.A), "CVodeSetLinearSolver");  // no Jacobian function: difference quotients
  } else {
    h.nls = SUNNonlinSol_FixedPoint(h.y, 0, h.ctx);
    need(h.nls, "SUNNonlinSol_FixedPoint");
    check(CVodeSetNonlinearSolver(h.mem, h.nls), "CVodeSetNonlinearSolver");
  }
  if (options.project) {
    if constexpr (detail::HasProject<Rhs>::value) {
      cb.projected = VectorX<double>::Zero(n);
      check(CVodeSetProjFn(h.mem, &detail::CvodeCallbacks<Rhs>::projFn), "CVodeSetProjFn");  // Adams: CV_ILL_INPUT
      projecting = true;
      check(CVodeSetProjErrEst(h.mem, SUNFALSE), "CVodeSetProjErrEst");
    } else {
      throw std::invalid_argument("unidyn: simulateCvode: options.project needs a right-hand side with project()");
    }
  }
  std::vector<int> roots;
  std::vector<double> last_root;
  if (with_events) {
    check(CVodeRootInit(h.mem, events->count, &detail::CvodeCallbacks<Rhs>::rootFn), "CVodeRootInit");
    if (!events->direction.empty()) {
      std::vector<int> dir = events->direction;
      check(CVodeSetRootDirection(h.mem, dir.data()), "CVodeSetRootDirection");
    }
    roots.assign(static_cast<size_t>(events->count), 0);
    last_root.assign(static_cast<size_t>(events->count), -INFINITY);
  }
  double seg_end = segmentEnd();
  check(CVodeSetStopTime(h.mem, seg_end), "CVodeSetStopTime");
  cb.message.clear();

  for (const double tout : output_times) {
    while (t < tout) {  // t ≤ the previous output time here: each pass ends at a root, a sample or tout
      const double target = tout < seg_end ? tout : seg_end;
      sunrealtype tret = t;
      const int flag = CVode(h.mem, target, h.y, &tret, CV_NORMAL);
      if (flag < 0 || cb.fatal) {
        // CVODE leaves its last successful step in yout (or yout untouched: then the last state it returned)
        const int f = flag < 0 ? flag : CV_UNREC_RHSFUNC_ERR;
        const bool written = y.allFinite() && tret >= t;
        fail(f, cvodeFlagName(f), written ? double(tret) : t, written ? VectorX<double>(y) : x_last);
      }
      t = tret;
      x_last = y;
      if (flag == CV_ROOT_RETURN) {
        check(CVodeGetRootInfo(h.mem, roots.data()), "CVodeGetRootInfo");
        bool any = false;
        for (int i = 0; i < events->count; ++i) {
          if (roots[static_cast<size_t>(i)] == 0) continue;
          const double guard = 1e-12 * std::max(1.0, std::abs(t));
          if (std::abs(t - last_root[static_cast<size_t>(i)]) <= guard) continue;  // the same root again
          last_root[static_cast<size_t>(i)] = t;
          res.events.push_back({t, i, roots[static_cast<size_t>(i)] > 0 ? 1 : -1});
          any = true;
        }
        if (any && events->terminal) {
          res.t.push_back(t);
          res.x.push_back(y);
          res.stopped_by_event = true;
          finishStats();
          return res;
        }
      }
      if (t >= tout) {
        res.t.push_back(tout);
        res.x.push_back(y);
        // CVODE projects its steps, not the interpolant it returns at tout: the reported state is projected too
        if constexpr (detail::HasProject<Rhs>::value)
          if (projecting && !rhs.project(res.x.back())) res.x.back() = y;
      }
      if (t >= seg_end && seg_end < t_final) {
        // a controller sample: stopped exactly here; sample, restart (the right-hand side jumps)
        detail::accumulateCvodeStats(h.mem, bdf, res.stats, projecting);
        normalizeQuaternions(model, y.head(model.nq()));
        sampleAt(t);
        ++k;
        check(CVodeReInit(h.mem, t, h.y), "CVodeReInit");
        ++res.stats.restarts;
        seg_end = segmentEnd();
        check(CVodeSetStopTime(h.mem, seg_end), "CVodeSetStopTime");
      }
    }
  }
  finishStats();
  return res;
}

/// Either driver by options.method: simulateRk4 (no events) or simulateCvode.
template <typename Rhs>
SimulationResult<double> simulate(Rhs& rhs, const VectorX<double>& x0, double t0,
                                  const std::vector<double>& output_times, const SimulationOptions& options,
                                  const EventFunctions* events = nullptr) {
  if (options.method == Method::Rk4) {
    if (events && events->count > 0)
      throw std::invalid_argument("unidyn: sim::simulate: events need CVODE (method adams or bdf), not rk4");
    return simulateRk4(rhs, x0, t0, output_times, options);
  }
  return simulateCvode(rhs, x0, t0, output_times, options, events);
}

}  // namespace unidyn::sim
