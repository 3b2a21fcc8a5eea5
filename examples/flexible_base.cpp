// Flexible base (the paper's Appendix C, fb = −Db Vb − Kb Δxb): the one-arm space robot docked to a structure by
// a stiff, damped mount. The arm makes a point-to-point move; its reaction pushes the base off its rest pose, and the
// controller, built on the reduced dynamics, moves the arm exactly as planned all the same.
//
// What you learn: a flexible base comes from SpaceRobotOptions (base_stiffness Kb, base_damping Db; or
// ModelBuilder::setBaseSpring); its DoFs are passive (the default Partition), the spring–damper force is added by
// the dynamics themselves; the reduced inverse dynamics (Eq. 28) T = M q̈ + C + Map^T Mp⁻¹ τp gives the joint
// torques for a desired q̈ given the passive force τp = fb, whatever the base does. And why BDF for a stiff mount.
//   build/examples/flexible_base   exit status 0 when the arm tracks to 1e-6 rad and the base settles back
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
  // A stiff, heavily damped mount: 1e8 N/m, 2e7 N m/rad, damping Db = 0.05 s · Kb. Overdamped: each of the base's
  // modes splits into a fast one (rate Db / m, ~1e4 / s) and a slow one (Kb / Db = 20 / s).
  models::SpaceRobotOptions opt;
  opt.arms = 1;
  opt.base = BaseMode::Flexible;
  opt.base_stiffness.diagonal() << 2e7, 2e7, 2e7, 1e8, 1e8, 1e8;  // angular rows first
  opt.base_damping = 0.05 * opt.base_stiffness;
  const Model<double> model = models::spaceRobot<double>(opt);
  const Index nq = model.nq(), nv = model.nv();

  // The arm moves from q_home to q_home + dq in 1.5 s (a cosine ramp: zero rate and bounded q̈ at both ends), then
  // holds; the reference is on the joints only, the base has none.
  const VectorX<double> q_home = VectorX<double>::LinSpaced(7, 0.3, -0.3), dq = VectorX<double>::Constant(7, 0.5);
  const double Tm = 1.5;
  const auto reference = [&](double t, VectorX<double>& qr, VectorX<double>& vr, VectorX<double>& ar) {
    const double s = std::min(t / Tm, 1.0), w = M_PI / Tm, on = t < Tm ? 1.0 : 0.0;
    qr = q_home + dq * (0.5 * (1 - std::cos(M_PI * s)));
    vr = dq * (0.5 * w * std::sin(M_PI * s) * on);
    ar = dq * (0.5 * w * w * std::cos(M_PI * s) * on);
  };

  // The default Partition: the base's six DoFs passive, the seven joints active. The controller owns its Data and
  // the reduced workspace (made once; the calls below do not allocate).
  const Partition<double> part(model);
  ReducedWorkspace<double> rws(model, part);
  Data<double> ctrl(model);
  const VectorX<double> no_prescribed = VectorX<double>::Zero(nv), zero_p = VectorX<double>::Zero(part.np());
  VectorX<double> qr(7), vr(7), ar(7), qdd_a(7), v_a(7), v_p(part.np()), tau_p(part.np()), unused(7);
  const double Kp = 400.0, Kd = 40.0;
  const sim::Controller<double> reducedComputedTorque = [&](double t, const VectorX<double>& q,
                                                            const VectorX<double>& v, VectorX<double>& tau) {
    passiveForces(model, ctrl, q, v, no_prescribed);  // the mount's fb at this state, into ctrl.tau_passive
    part.split(ctrl.tau_passive, tau_p, unused);      // τp = fb (the active entries are zero)
    part.split(v, v_p, v_a);
    reducedOperators(model, ctrl, rws, q, v);  // M, C, JD, ... at (q, v)
    reference(t, qr, vr, ar);
    qdd_a = ar + Kd * (vr - v_a) + Kp * (qr - q.tail(7));
    reducedInverseDynamics(rws, qdd_a, tau_p);
    part.merge(zero_p, rws.tau_a, tau);  // torques at the joints; nothing at the base: the mount acts by itself
  };

  const VectorX<double> q0 = [&] { VectorX<double> q = neutral(model); q.tail(7) = q_home; return q; }();
  const VectorX<double> v0 = VectorX<double>::Zero(nv);
  sim::OpenChainRhs<double> rhs(model, reducedComputedTorque);
  sim::SimulationOptions so;
  so.rtol = 1e-9;
  so.atol = 1e-12;
  const std::vector<double> grid = sim::outputGrid(0.0, 3.0, 0.05);
  sim::SimulationResult<double> res, bdf_half, adams_half;
  try {
    // The fast modes decay 1e4 times faster than the move takes: a stiff system. BDF (implicit, Newton) steps on
    // the arm's time scale; Adams (explicit in effect) must keep its steps inside its stability region, ~1e-4 s.
    // For comparison, both over the first 0.5 s only (Adams over the whole run costs 50 times BDF's time).
    so.method = sim::Method::Bdf;
    res = sim::simulate(rhs, sim::makeState(model, q0, v0), 0.0, grid, so);
    bdf_half = sim::simulate(rhs, sim::makeState(model, q0, v0), 0.0, {0.5}, so);
    so.method = sim::Method::Adams;
    adams_half = sim::simulate(rhs, sim::makeState(model, q0, v0), 0.0, {0.5}, so);
  } catch (const sim::SimulationError& e) {  // the CVODE flag's name, the time, what went wrong
    std::printf("flexible_base: simulation failed: %s at t = %g s\n%s\n",
                e.flagName().c_str(), e.time(), e.what());
    try {
      std::rethrow_if_nested(e);  // an exception thrown by the controller comes back nested
    } catch (const std::exception& inner) {
      std::printf("  caused by: %s\n", inner.what());
    }
    return 1;
  }

  // The base's deflection Δxb = log(X_rest⁻¹ X_b) is its part of q ⊖ q_neutral (the rest pose is the identity).
  const VectorX<double> q_rest = neutral(model);
  double arm_err = 0, peak = 0, last = 0;
  std::printf("one-arm space robot on a stiff, damped mount (Kb 2e7 N m/rad, 1e8 N/m; Db = 0.05 s Kb)\n");
  std::printf("   t [s]   base deflection [m, rad]   arm error [rad]\n");
  for (size_t k = 0; k < res.t.size(); ++k) {
    VectorX<double> q = res.x[k].head(nq);
    sim::normalizeQuaternions(model, q);
    reference(res.t[k], qr, vr, ar);
    last = difference(model, q_rest, q).head(6).cwiseAbs().maxCoeff();
    peak = std::max(peak, last);
    arm_err = std::max(arm_err, (qr - q.tail(7)).cwiseAbs().maxCoeff());
    if (k % 10 == 0) std::printf("  %5.2f   %.3e                  %.3e\n", res.t[k], last, arm_err);
  }
  std::printf("BDF, 3 s: %ld steps, %ld RHS evaluations (%ld for Jacobians), %.3f s wall\n", res.stats.steps,
              res.stats.rhs_evals, res.stats.rhs_evals_jacobian, res.stats.wall_time_s);
  std::printf("first 0.5 s: BDF %ld steps, %ld RHS evaluations, %.3f s; Adams %ld steps, %ld RHS evaluations, "
              "%.3f s\n", bdf_half.stats.steps, bdf_half.stats.rhs_evals, bdf_half.stats.wall_time_s,
              adams_half.stats.steps, adams_half.stats.rhs_evals, adams_half.stats.wall_time_s);
  const bool ok = arm_err < 1e-6 && peak > 1e-7 && last < 1e-3 * peak;
  std::printf("%s: arm tracking error %.3e rad (bound 1e-6) while the base deflected up to %.3e; %.3e at rest\n",
              ok ? "PASS" : "FAIL", arm_err, peak, last);
  return ok ? 0 : 1;
}
