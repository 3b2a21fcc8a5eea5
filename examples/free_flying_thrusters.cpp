// Free-flying base with thrusters (the paper's Appendix C, fb commanded): the base of the one-arm space robot keeps
// station by thrusters while the arm swings; without them the arm's reaction would push and turn the base.
//
// What you learn: a free-flying base's six DoFs have ForceLaw::Prescribed, so the base wrench fb is part of the
// command vector (τ_cmd = [fb; τ_joints], fb in base coordinates); computed torque on the whole system with
// inverseDynamics then gives the thrust and the joint torques in one call. Configuration errors go through
// difference() (q ⊖ q_ref), which is right for the base's quaternion as for the joint angles.
//   build/examples/free_flying_thrusters   exit status 0 when the base holds its pose to 1e-7 and the arm tracks
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include "unidyn/models/space_robot.hpp"
#include "unidyn/sim/cvode.hpp"
#include "unidyn/sim/rhs.hpp"
#include "unidyn/unidyn.hpp"

using namespace unidyn;

int main() {
  models::SpaceRobotOptions opt;
  opt.arms = 1;
  opt.base = BaseMode::FreeFlying;
  const Model<double> model = models::spaceRobot<double>(opt);
  const Index nq = model.nq(), nv = model.nv();
  std::printf("free-flying space robot, one arm: nq = %ld, nv = %ld; base DoFs' law: %s\n", static_cast<long>(nq),
              static_cast<long>(nv), toString(model.forceLaw(0)));

  // The reference: the base stays at its initial pose (q[0..6] = position, quaternion x y z w), the arm's joints
  // swing by 0.4 rad at 1.5 rad/s.
  const VectorX<double> q_start = neutral(model);
  const double w = 1.5, amp = 0.4;
  const auto reference = [&](double t, VectorX<double>& qr, VectorX<double>& vr, VectorX<double>& ar) {
    qr = q_start;
    vr.setZero();
    ar.setZero();
    for (Index k = 0; k < 7; ++k) {
      qr[7 + k] = amp * std::sin(w * t + 0.5 * double(k));
      vr[6 + k] = amp * w * std::cos(w * t + 0.5 * double(k));
      ar[6 + k] = -amp * w * w * std::sin(w * t + 0.5 * double(k));
    }
  };

  // Computed torque on all 13 DoFs: the base is actuated too (by thrust), so the system is fully actuated and
  // inverseDynamics' base rows are the wrench the thrusters must produce. The controller owns its Data.
  const double Kp = 100.0, Kd = 20.0;
  Data<double> ctrl(model);
  VectorX<double> qr(nq), vr(nv), ar(nv), e(nv), qdd_des(nv);
  const sim::Controller<double> stationKeeping = [&](double t, const VectorX<double>& q, const VectorX<double>& v,
                                                     VectorX<double>& tau) {
    reference(t, qr, vr, ar);
    difference(model, q, qr, e);  // qr ⊖ q: the base's pose error in base coordinates, then the joint errors
    qdd_des = ar + Kd * (vr - v) + Kp * e;
    tau = inverseDynamics(model, ctrl, q, v, qdd_des);  // tau.head(6) = fb, tau.tail(7) = joint torques
  };

  VectorX<double> q0(nq), v0(nv), a0(nv);
  reference(0.0, q0, v0, a0);
  sim::OpenChainRhs<double> rhs(model, stationKeeping);
  sim::SimulationOptions so;  // Adams: not stiff. The controller runs at every evaluation (continuous time)
  so.rtol = 1e-10;
  so.atol = 1e-12;
  sim::SimulationResult<double> res;
  try {
    res = sim::simulate(rhs, sim::makeState(model, q0, v0), 0.0, sim::outputGrid(0.0, 3.0, 0.1), so);
  } catch (const sim::SimulationError& err) {  // the CVODE flag's name, the time, what went wrong
    std::printf("free_flying_thrusters: simulation failed: %s at t = %g s\n%s\n",
                err.flagName().c_str(), err.time(), err.what());
    try {
      std::rethrow_if_nested(err);  // an exception thrown by the controller comes back nested
    } catch (const std::exception& inner) {
      std::printf("  caused by: %s\n", inner.what());
    }
    return 1;
  }

  // A controller is a plain function: call it on the recorded states to log the thrust it commanded.
  double base_err = 0, arm_err = 0, f_max = 0, m_max = 0;
  VectorX<double> tau(nv);
  std::printf("   t [s]   |fb force| [N]   |fb moment| [N m]   base pose error   arm error [rad]\n");
  for (size_t k = 0; k < res.t.size(); ++k) {
    VectorX<double> q = res.x[k].head(nq);
    sim::normalizeQuaternions(model, q);
    const VectorX<double> v = res.x[k].tail(nv);
    stationKeeping(res.t[k], q, v, tau);
    reference(res.t[k], qr, vr, ar);
    difference(model, q, qr, e);
    base_err = std::max(base_err, e.head(6).cwiseAbs().maxCoeff());
    arm_err = std::max(arm_err, e.tail(7).cwiseAbs().maxCoeff());
    m_max = std::max(m_max, tau.head(3).norm());
    f_max = std::max(f_max, tau.segment(3, 3).norm());
    if (k % 5 == 0)
      std::printf("  %5.2f   %12.3f   %15.3f   %15.3e   %.3e\n", res.t[k], tau.segment(3, 3).norm(),
                  tau.head(3).norm(), e.head(6).cwiseAbs().maxCoeff(), e.tail(7).cwiseAbs().maxCoeff());
  }
  std::printf("peak thrust %.2f N, peak moment %.2f N m; %ld CVODE steps, %.2f s wall\n", f_max, m_max,
              res.stats.steps, res.stats.wall_time_s);
  // Starting on the reference, the exact model keeps every error at the integrator's level.
  const bool ok = base_err < 1e-7 && arm_err < 1e-7 && f_max > 1.0;
  std::printf("%s: base pose error %.3e (m, rad; bound 1e-7), arm tracking error %.3e rad (bound 1e-7)\n",
              ok ? "PASS" : "FAIL", base_err, arm_err);
  return ok ? 0 : 1;
}
