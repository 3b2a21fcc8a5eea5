// Flexible arm (the paper's Appendix C, elastic joints): a two-link arm in a vertical plane whose links are
// flexible, each modelled by two rigid segments joined by a passive spring–damper joint (the lumped model of a
// flexible link). The motors drive shoulder and elbow; the links bend under gravity and the motion, then settle.
//
// What you learn: how to build a model with ModelBuilder and make joints elastic with
// setForceLaw(joint, ForceLaw::SpringDamper, K, D); that the dynamics add the spring–damper forces themselves; how
// the reduced dynamics give the motor torques for desired motor accelerations whatever the elastic DoFs do; and
// how inverseDynamics at rest measures how far a state is from static equilibrium.
//   build/examples/flexible_arm   exit status 0 when the motors track to 1e-6 rad and the arm settles statically
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include "unidyn/sim/cvode.hpp"
#include "unidyn/sim/rhs.hpp"
#include "unidyn/unidyn.hpp"

using namespace unidyn;

namespace {

// A rigid segment of length l and mass m along its body's x axis (a thin rod, COM at l / 2).
RigidInertia<double> rod(double m, double l) {
  const Vector3<double> I(m * 1e-4, m * l * l / 12, m * l * l / 12);
  return RigidInertia<double>::fromMassComInertia(m, Vector3<double>(l / 2, 0, 0), I.asDiagonal());
}

}  // namespace

int main() {
  // Joints about y, links along x, gravity along −z: every joint carries gravity torque.
  ModelBuilder<double> b;
  b.setBase("ground", rod(1.0, 0.1), BaseMode::Fixed);
  const auto y = Joint<double>::revolute(Vector3<double>::UnitY());
  const auto at = [](double l) { return Transform<double>::translation(Vector3<double>(l, 0, 0)); };
  b.addBody("link1", "ground", "shoulder", y, at(0.0), rod(2.0, 0.4));
  b.addBody("link1_tip", "link1", "flex1", y, at(0.4), rod(1.5, 0.4));
  b.addBody("link2", "link1_tip", "elbow", y, at(0.4), rod(1.0, 0.3));
  b.addBody("link2_tip", "link2", "flex2", y, at(0.3), rod(0.8, 0.3));
  b.addFrame("tool", "link2_tip", at(0.3), /*end_effector=*/true);
  // Stiffness and damping: modes near 20 and 65 rad/s, about 30 % of critical damping.
  b.setForceLaw("flex1", ForceLaw::SpringDamper, /*K=*/400.0, /*D=*/12.0);
  b.setForceLaw("flex2", ForceLaw::SpringDamper, /*K=*/100.0, /*D=*/0.9);
  b.setGravity(Vector3<double>(0, 0, -9.81));
  const Model<double> model = b.build();
  const Index n = model.nv();  // all joints revolute: nq = nv, so the Partition's split works on q too

  // The default Partition makes the non-active DoFs (flex1, flex2) passive, shoulder and elbow active.
  const Partition<double> part(model);
  std::printf("flexible two-link arm: %ld DoFs, %ld active (motors), %ld passive (elastic)\n", static_cast<long>(n),
              static_cast<long>(part.na()), static_cast<long>(part.np()));

  // The motors swing the arm up by 0.8 and 1.0 rad in 1.5 s (a cosine ramp), then hold.
  const Eigen::Vector2d dq(-0.8, -1.0);
  const double Tm = 1.5;
  const auto reference = [&](double t, Eigen::Vector2d& qr, Eigen::Vector2d& vr, Eigen::Vector2d& ar) {
    const double s = std::min(t / Tm, 1.0), w = M_PI / Tm, on = t < Tm ? 1.0 : 0.0;
    qr = dq * (0.5 * (1 - std::cos(M_PI * s)));
    vr = dq * (0.5 * w * std::sin(M_PI * s) * on);
    ar = dq * (0.5 * w * w * std::cos(M_PI * s) * on);
  };

  // Reduced computed torque: T = M q̈ + C + Map^T Mp⁻¹ τp with τp the springs' forces now; the elastic DoFs then
  // follow from Eq. 26. Collocated: the motors track exactly, the links vibrate as they must.
  ReducedWorkspace<double> rws(model, part);
  Data<double> ctrl(model);
  const VectorX<double> none = VectorX<double>::Zero(n), zero_p = VectorX<double>::Zero(part.np());
  VectorX<double> q_p(part.np()), q_a(part.na()), v_p(part.np()), v_a(part.na()), tau_p(part.np()), qdd_a(part.na());
  const double Kp = 400.0, Kd = 40.0;
  const sim::Controller<double> motors = [&](double t, const VectorX<double>& q, const VectorX<double>& v,
                                             VectorX<double>& tau) {
    passiveForces(model, ctrl, q, v, none);
    part.split(ctrl.tau_passive, tau_p, qdd_a);  // τp: the springs (qdd_a is overwritten below)
    part.split(q, q_p, q_a);
    part.split(v, v_p, v_a);
    reducedOperators(model, ctrl, rws, q, v);
    Eigen::Vector2d qr, vr, ar;
    reference(t, qr, vr, ar);
    qdd_a = ar + Kd * (vr - v_a) + Kp * (qr - q_a);
    reducedInverseDynamics(rws, qdd_a, tau_p);
    part.merge(zero_p, rws.tau_a, tau);
  };

  // Start at rest in the static deflection of the horizontal arm; the springs' rest angles are zero.
  VectorX<double> q0 = VectorX<double>::Zero(n);
  const VectorX<double> v0 = VectorX<double>::Zero(n);
  for (int it = 0; it < 50; ++it) {  // K δ + g_p(q) = 0 by fixed-point iteration (g_p depends on δ a little)
    gravityVector(model, ctrl, q0);
    q0[1] = -ctrl.tau[1] / 400.0;
    q0[3] = -ctrl.tau[3] / 100.0;
  }

  sim::OpenChainRhs<double> rhs(model, motors);
  sim::SimulationOptions so;  // Adams: the elastic modes are oscillatory and only moderately fast
  so.rtol = 1e-10;
  so.atol = 1e-12;
  sim::SimulationResult<double> res;
  try {
    res = sim::simulate(rhs, sim::makeState(model, q0, v0), 0.0, sim::outputGrid(0.0, 4.0, 0.02), so);
  } catch (const sim::SimulationError& e) {  // the CVODE flag's name, the time, what went wrong
    std::printf("flexible_arm: simulation failed: %s at t = %g s\n%s\n",
                e.flagName().c_str(), e.time(), e.what());
    try {
      std::rethrow_if_nested(e);  // an exception thrown by the controller comes back nested
    } catch (const std::exception& inner) {
      std::printf("  caused by: %s\n", inner.what());
    }
    return 1;
  }

  double motor_err = 0, peak = 0;
  std::printf("   t [s]   flex1 [rad]   flex2 [rad]   motor error [rad]\n");
  for (size_t k = 0; k < res.t.size(); ++k) {
    Eigen::Vector2d qr, vr, ar;
    reference(res.t[k], qr, vr, ar);
    part.split(res.x[k].head(n), q_p, q_a);
    motor_err = std::max(motor_err, (qr - q_a).cwiseAbs().maxCoeff());
    peak = std::max(peak, q_p.cwiseAbs().maxCoeff());
    if (k % 25 == 0) std::printf("  %5.2f   %10.6f    %10.6f    %.3e\n", res.t[k], q_p[0], q_p[1], motor_err);
  }
  // At static equilibrium the passive DoFs need no extra force: inverseDynamics(q, 0, 0) is zero there.
  const VectorX<double> q_end = res.x.back().head(n);
  const VectorX<double> residual = inverseDynamics(model, ctrl, q_end, v0, v0);
  part.split(residual, tau_p, qdd_a);
  const double eq_err = tau_p.cwiseAbs().maxCoeff();
  std::printf("%ld CVODE steps, %.2f s wall\n", res.stats.steps, res.stats.wall_time_s);
  const bool ok = motor_err < 1e-6 && eq_err < 1e-6 && peak > 1e-2;
  std::printf("%s: motor tracking error %.3e rad (bound 1e-6); peak deflection %.4f rad; static residual at "
              "t = 4 s %.3e N m (bound 1e-6)\n", ok ? "PASS" : "FAIL", motor_err, peak, eq_err);
  return ok ? 0 : 1;
}
