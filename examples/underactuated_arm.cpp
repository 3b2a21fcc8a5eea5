// Underactuated arm (the paper's Appendix C, a passive joint with no force): a horizontal three-link arm on
// vertical axes whose first joint, a turntable, has no motor (ForceLaw::Free). The two motors cycle the arm through
// a closed loop of shapes; with nothing able to torque the turntable about its axis, the angular momentum about
// that axis stays zero, and yet after each loop the arm has turned (a geometric phase, as a falling cat turns).
//
// What you learn: how to make a joint passive with ForceLaw::Free; that the default Partition then puts it on the
// passive side, and the reduced inverse dynamics (τp = 0) give the motor torques that realise the desired motor
// accelerations while the passive joint does what the dynamics say (Eq. 26); how to check a conservation law.
//   build/examples/underactuated_arm   exit status 0 when the motors track, L_z stays zero (1e-8) and the arm turns
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include "unidyn/sim/cvode.hpp"
#include "unidyn/sim/rhs.hpp"
#include "unidyn/unidyn.hpp"

using namespace unidyn;

namespace {

// A rigid link: a tube of length l, radius 3 cm and mass m along its body's x axis (COM at l / 2).
RigidInertia<double> link(double m, double l) {
  const double r2 = 0.03 * 0.03;
  const Vector3<double> I(m * r2 / 2, m * (3 * r2 + l * l) / 12, m * (3 * r2 + l * l) / 12);
  return RigidInertia<double>::fromMassComInertia(m, Vector3<double>(l / 2, 0, 0), I.asDiagonal());
}

}  // namespace

int main() {
  ModelBuilder<double> b;
  b.setBase("ground", link(1.0, 0.1), BaseMode::Fixed);
  const auto z = Joint<double>::revolute(Vector3<double>::UnitZ());
  const auto at = [](double x) { return Transform<double>::translation(Vector3<double>(x, 0, 0)); };
  b.addBody("turntable", "ground", "yaw", z, at(0.0), link(4.0, 0.3));
  b.addBody("upper", "turntable", "shoulder", z, at(0.3), link(2.0, 0.5));
  b.addBody("fore", "upper", "elbow", z, at(0.5), link(1.5, 0.4));
  b.setForceLaw("yaw", ForceLaw::Free);  // no motor, no spring: the joint transmits no torque about its axis
  b.setGravity(Vector3<double>(0, 0, -9.81));  // along the yaw axis: it cannot torque it either
  const Model<double> model = b.build();
  const Index n = model.nv();  // 3, all revolute (nq = nv)

  const Partition<double> part(model);  // passive: yaw; active: shoulder, elbow
  std::printf("underactuated arm: passive DoF %ld (yaw, free), active DoFs %ld, %ld\n",
              static_cast<long>(part.passive()[0]), static_cast<long>(part.active()[0]),
              static_cast<long>(part.active()[1]));

  // The motors trace a circle in shape space (shoulder, elbow), once every P seconds: a closed loop of shapes.
  const double A = 1.0, P = 1.5, w = 2 * M_PI / P;
  const auto reference = [&](double t, Eigen::Vector2d& qr, Eigen::Vector2d& vr, Eigen::Vector2d& ar) {
    qr << A * std::sin(w * t), A * (1 - std::cos(w * t));
    vr << A * w * std::cos(w * t), A * w * std::sin(w * t);
    ar << -A * w * w * std::sin(w * t), A * w * w * std::cos(w * t);
  };

  // Reduced computed torque with τp = 0 (the free joint's force): T = M q̈ + C, M and C the Schur-complement
  // operators of Eq. 28 over the active DoFs. The passive joint is never commanded.
  ReducedWorkspace<double> rws(model, part);
  Data<double> ctrl(model);
  const VectorX<double> tau_p = VectorX<double>::Zero(part.np());
  VectorX<double> q_p(part.np()), q_a(part.na()), v_p(part.np()), v_a(part.na()), qdd_a(part.na());
  const double Kp = 400.0, Kd = 40.0;
  const sim::Controller<double> motors = [&](double t, const VectorX<double>& q, const VectorX<double>& v,
                                             VectorX<double>& tau) {
    part.split(q, q_p, q_a);
    part.split(v, v_p, v_a);
    reducedOperators(model, ctrl, rws, q, v);
    Eigen::Vector2d qr, vr, ar;
    reference(t, qr, vr, ar);
    qdd_a = ar + Kd * (vr - v_a) + Kp * (qr - q_a);
    reducedInverseDynamics(rws, qdd_a, tau_p);
    part.merge(tau_p, rws.tau_a, tau);
  };

  // Start on the reference, moving with it (v_a = vr(0)), the turntable at the rate that makes L_z zero: the
  // momentum about its axis is Mp v_p + Map v_a, so v_p = −Mp⁻¹ Map v_a = −JD v_a (the disturbance Jacobian).
  VectorX<double> q0 = VectorX<double>::Zero(n), v0 = VectorX<double>::Zero(n);
  Eigen::Vector2d qr, vr, ar;
  reference(0.0, qr, vr, ar);
  part.merge(VectorX<double>::Zero(1), qr, q0);
  disturbanceJacobian(model, ctrl, rws, q0);
  part.merge(VectorX<double>(-rws.JD * vr), vr, v0);

  sim::OpenChainRhs<double> rhs(model, motors);
  sim::SimulationOptions so;  // Adams: a rigid, non-stiff system
  so.rtol = 1e-10;
  so.atol = 1e-12;
  sim::SimulationResult<double> res;
  try {
    res = sim::simulate(rhs, sim::makeState(model, q0, v0), 0.0, sim::outputGrid(0.0, 2 * P, P / 6), so);
  } catch (const sim::SimulationError& e) {  // the CVODE flag's name, the time, what went wrong
    std::printf("underactuated_arm: simulation failed: %s at t = %g s\n%s\n",
                e.flagName().c_str(), e.time(), e.what());
    try {
      std::rethrow_if_nested(e);  // an exception thrown by the controller comes back nested
    } catch (const std::exception& inner) {
      std::printf("  caused by: %s\n", inner.what());
    }
    return 1;
  }

  // L_z: the world z component of the angular momentum about the origin, which lies on the yaw axis. Its scale:
  // the two parts that cancel in it, the turntable's own Mp v_p and the motors' Map v_a.
  double Lz = 0, scale = 0, motor_err = 0;
  std::printf("   t [s]   yaw [rad]    L_z [N m s]   motor error [rad]\n");
  for (size_t k = 0; k < res.t.size(); ++k) {
    const VectorX<double> q = res.x[k].head(n), v = res.x[k].tail(n);
    forwardKinematics(model, ctrl, q, v);
    const double lz = spatialMomentum(model, ctrl).angular().z();
    reference(res.t[k], qr, vr, ar);
    part.split(q, q_p, q_a);
    part.split(v, v_p, v_a);
    disturbanceJacobian(model, ctrl, rws, q);  // the position stage: Mp, Map, JD at q
    scale = std::max(scale, std::abs(rws.Mp(0, 0) * v_p[0]));
    Lz = std::max(Lz, std::abs(lz));
    motor_err = std::max(motor_err, (qr - q_a).cwiseAbs().maxCoeff());
    std::printf("  %5.2f   %9.6f    %10.3e    %.3e\n", res.t[k], q_p[0], lz, motor_err);
  }
  std::printf("net turn per loop of shapes: %.6f rad; %ld CVODE steps, %.2f s wall\n", q_p[0] / 2, res.stats.steps,
              res.stats.wall_time_s);
  const bool ok = motor_err < 1e-6 && Lz < 1e-8 * scale && std::abs(q_p[0]) > 1e-2;
  std::printf("%s: motor tracking error %.3e rad (bound 1e-6); |L_z| <= %.3e N m s, %.1e of the %.3f N m s that "
              "cancel in it (bound 1e-8); the arm turned %.4f rad net\n", ok ? "PASS" : "FAIL", motor_err, Lz,
              Lz / scale, scale, q_p[0]);
  return ok ? 0 : 1;
}
