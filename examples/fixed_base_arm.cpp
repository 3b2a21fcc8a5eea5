// Fixed-base arm (the paper's section 8.1): one 7-DoF arm of the space robot bolted to the ground, under gravity,
// tracking a joint trajectory by computed torque sampled at 1 kHz.
//
// What you learn: how a controller plugs into the simulator (a sim::Controller writes τ_cmd from (t, q, v)), how
// to build computed torque on inverseDynamics with a Data of the controller's own, how to sample it with a
// zero-order hold (SimulationOptions::controller_period), and how a failed run reports itself.
//   build/examples/fixed_base_arm      exit status 0 when the arm tracks (1e-8 rad continuous, 2e-2 at 1 kHz)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include "unidyn/models/space_robot.hpp"
#include "unidyn/unidyn.hpp"
#include "unidyn/sim/cvode.hpp"
#include "unidyn/sim/rhs.hpp"

using namespace unidyn;

int main() {
  // BaseMode::Fixed removes the base's six DoFs: q and v are the seven joint angles and rates (M = Ma, J = Jq).
  models::SpaceRobotOptions opt;
  opt.arms = 1;
  opt.base = BaseMode::Fixed;
  opt.gravity = Vector3<double>(0, 0, -9.81);
  const Model<double> model = models::spaceRobot<double>(opt);
  const Index n = model.nv();

  // The reference: every joint swings by 0.3 rad about a bent posture, smooth in t (q̈_ref is known exactly).
  const VectorX<double> q_home = VectorX<double>::LinSpaced(n, 0.2, -0.4), amp = VectorX<double>::Constant(n, 0.3);
  const double w = 2.0;  // rad/s
  const auto reference = [&](double t, VectorX<double>& qr, VectorX<double>& vr, VectorX<double>& ar) {
    qr = q_home + amp * std::sin(w * t);
    vr = amp * (w * std::cos(w * t));
    ar = amp * (-w * w * std::sin(w * t));
  };

  // Computed torque: τ = ID(q, v, q̈_ref + Kd ė + Kp e). With the exact model the error obeys ë + Kd ė + Kp e = 0;
  // Kp = ω², Kd = 2ω makes it critically damped. The controller owns its Data: the right-hand side owns another,
  // and the two must not share buffers (the simulator calls the controller in the middle of its own evaluation).
  const double wn = 20.0, Kp = wn * wn, Kd = 2 * wn;
  Data<double> ctrl(model);
  VectorX<double> qr(n), vr(n), ar(n), qdd_des(n);
  const sim::Controller<double> computedTorque = [&](double t, const VectorX<double>& q, const VectorX<double>& v,
                                                     VectorX<double>& tau) {
    reference(t, qr, vr, ar);
    qdd_des = ar + Kd * (vr - v) + Kp * (qr - q);
    tau = inverseDynamics(model, ctrl, q, v, qdd_des);  // the gravity and Coriolis terms are in there
  };

  // The robot starts 0.05 rad off the reference on every joint, at rest.
  reference(0.0, qr, vr, ar);
  const VectorX<double> q0 = qr.array() + 0.05, v0 = VectorX<double>::Zero(n);
  const VectorX<double> x0 = sim::makeState(model, q0, v0);

  // Twice: the controller called at every evaluation (an ideal continuous-time controller), then sampled at 1 kHz
  // and held between samples (SimulationOptions::controller_period), as on hardware. Adams both times: a rigid arm
  // is not stiff, and Adams' fixed-point iteration needs no Jacobian.
  const double T = 3.0, periods[2] = {0.0, 1e-3}, bounds[2] = {1e-8, 2e-2};
  bool ok = true;
  std::printf("fixed-base 7-DoF arm under gravity, computed torque, Kp = %g, Kd = %g, starting 0.05 rad off\n", Kp, Kd);
  for (int run = 0; run < 2; ++run) {
    sim::OpenChainRhs<double> rhs(model, computedTorque);
    sim::SimulationOptions so;
    so.method = sim::Method::Adams;
    so.controller_period = periods[run];
    sim::SimulationResult<double> res;
    try {
      res = sim::simulate(rhs, x0, 0.0, sim::outputGrid(0.0, T, 0.01), so);
    } catch (const sim::SimulationError& e) {  // the CVODE flag's name, the time, what went wrong
      std::printf("fixed_base_arm: simulation failed: %s at t = %g s\n%s\n", e.flagName().c_str(), e.time(), e.what());
      try {
        std::rethrow_if_nested(e);  // an exception thrown by the controller comes back nested
      } catch (const std::exception& inner) {
        std::printf("  caused by: %s\n", inner.what());
      }
      return 1;
    }
    // The initial error decays as (1 + ωt) e^{-ωt}: after 2 s only what the integrator or the hold leave remains.
    double err = 0;
    Index worst = 0;
    for (size_t k = 0; k < res.t.size(); ++k) {
      reference(res.t[k], qr, vr, ar);
      Index j = 0;
      const double e = (qr - res.x[k].head(n)).cwiseAbs().maxCoeff(&j);
      if (res.t[k] >= 2.0 && e > err) {
        err = e;
        worst = j;
      }
    }
    const bool pass = err < bounds[run];
    ok = ok && pass;
    std::printf("%s: %s: tracking error over t in [2, 3] s %.3e rad (joint %ld; bound %.0e); %ld controller "
                "calls, %ld CVODE steps, %.2f s wall\n", pass ? "PASS" : "FAIL", run == 0 ? "continuous" : "1 kHz ZOH ",
                err, static_cast<long>(worst + 1), bounds[run], rhs.controllerCalls(), res.stats.steps,
                res.stats.wall_time_s);
  }
  // The held command misses how the gravity, Coriolis and coupling torques change within a sample; a joint with
  // little inertia about its axis feels it most (here joint 3, a roll joint: a few mrad). A faster controller
  // shrinks it.
  return ok ? 0 : 1;
}
