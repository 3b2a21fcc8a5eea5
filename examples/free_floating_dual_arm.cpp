// Free-floating dual-arm manipulation (the paper's section 8.2 with sections 5.4 and 7): the two arms of the space
// robot hold a 20 kg bar between their end-effectors and carry it 10 cm, the 500 kg base floating free (fb = 0).
//
// What you learn: how to set up a CooperativeSystem from a configuration (the grasps welded where the hands are),
// how cooperativeInverseDynamics turns a desired object acceleration and a squeeze into joint torques (the reduced
// operators take the base's reaction into account), how ClosedChainRhs simulates the closed chain with Baumgarte
// stabilisation, and how to check the grasps (graspErrors) and the momentum of robot + object.
//   build/examples/free_floating_dual_arm   exit status 0 when the grasps hold to 1e-8 m and momentum is kept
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
  const Model<double> model = models::spaceRobot<double>({/*arms=*/2});  // free-floating, no gravity
  const Index nq = model.nq(), nv = model.nv();

  // Both arms bend forward (+x) and toward each other (joints 2, 4, 6; the rolls 3 and 5 a little off zero, away
  // from a singularity); the second arm's pitch axes are mirrored, so the same angles bend it the mirror way.
  VectorX<double> q = neutral(model);
  const double bend[7] = {0.0, 0.9, 0.1, 1.2, -0.1, 1.0416, 0.0};
  for (Index k = 0; k < 7; ++k) q[7 + k] = q[14 + k] = bend[k];
  const VectorX<double> v0 = VectorX<double>::Zero(nv);

  // The bar's frame: midway between the hands, world axes. Each grasp's placement (hand → bar) is read off this
  // configuration, so the initial state is closed by construction.
  Data<double> data(model);
  forwardKinematics(model, data, q);
  updateFramePlacements(model, data);
  const Index f1 = model.frameId("arm1_ee"), f2 = model.frameId("arm2_ee");
  const Vector3<double> p1 = data.X_world_frame[f1].r, p2 = data.X_world_frame[f2].r;
  const Transform<double> X_bar = Transform<double>::translation(0.5 * (p1 + p2));
  const double L = (p1 - p2).norm();
  const Matrix3<double> I_bar = Vector3<double>(20 * L * L / 12, 0.01, 20 * L * L / 12).asDiagonal();  // along y
  const RigidObject<double> bar{20.0, Vector3<double>::Zero(), I_bar};  // mass, COM, inertia about the COM
  const CooperativeSystem<double> sys(model, bar, {{f1, X_bar * data.X_world_frame[f1].inverse()},
                                                   {f2, X_bar * data.X_world_frame[f2].inverse()}});

  // A 50 N squeeze along the bar: hand 2 pushes (its own axes), internalWrenchBasis adds the opposite push at
  // hand 1, so the squeeze moves nothing.
  const Vector3<double> d2 = data.X_world_frame[f2].E * (p1 - p2).normalized();
  const VectorX<double> f_int = sys.internalWrenchBasis() * (Vector6<double>() << Vector3<double>::Zero(), 50.0 * d2).finished();

  // The task: the bar's origin moves 0.1 m along x in 2 s (a smooth cosine ramp), its attitude held; a PD on the
  // pose error gives the object acceleration, in the object's own coordinates as cooperativeInverseDynamics wants.
  const Vector3<double> p0 = X_bar.r, dx(0.1, 0, 0);
  const double Tm = 2.0, Kp = 100.0, Kd = 20.0;
  const auto target = [&](double t, Vector3<double>& p, Vector3<double>& pd, Vector3<double>& pdd) {
    const double s = t < Tm ? t / Tm : 1.0, w = M_PI / Tm, on = t < Tm ? 1.0 : 0.0;
    p = p0 + dx * 0.5 * (1 - std::cos(M_PI * s));
    pd = dx * (0.5 * w * std::sin(M_PI * s) * on);
    pdd = dx * (0.5 * w * w * std::cos(M_PI * s) * on);
  };
  Data<double> ctrl(model);
  CooperativeInverseWorkspace<double> cws(sys);
  const VectorX<double> fb = VectorX<double>::Zero(cws.np);  // free-floating: no base wrench
  const sim::Controller<double> carry = [&](double t, const VectorX<double>& qc, const VectorX<double>& vc,
                                            VectorX<double>& tau) {
    forwardKinematics(model, ctrl, qc, vc);
    const Transform<double> X = sys.objectPlacement(ctrl);
    const Motion<double> V = sys.objectTwist(ctrl);
    const Matrix3<double> R = X.rotationMatrix();
    Vector3<double> p, pd, pdd;
    target(t, p, pd, pdd);
    const Vector3<double> w_world = R * V.angular(), a = pdd + Kd * (pd - R * V.linear()) + Kp * (p - X.r);
    const Vector3<double> alpha = -Kp * logSO3<double>(R) - Kd * w_world;  // the target attitude is the world's
    const Motion<double> Vdot(Vector3<double>(R.transpose() * alpha),
                              Vector3<double>(R.transpose() * a - V.angular().cross(V.linear())));
    cooperativeInverseDynamics(sys, ctrl, cws, qc, vc, Vdot, f_int, fb);
    tau = cws.tau_cmd;  // T at the joints, the (zero) base wrench at the base
  };

  // Baumgarte gains kp = 100 / s², kd = 20 / s pull the integrator's drift off the grasps back to zero.
  sim::ClosedChainRhs<double> rhs(sys, carry, 100.0, 20.0);
  sim::SimulationOptions so;  // Adams: the closed chain is not stiff at these gains
  so.rtol = 1e-10;
  so.atol = 1e-12;
  sim::SimulationResult<double> res;
  try {
    res = sim::simulate(rhs, sim::makeState(model, q, v0), 0.0, sim::outputGrid(0.0, 3.0, 0.5), so);
  } catch (const sim::SimulationError& e) {  // the CVODE flag's name, the time, what went wrong
    std::printf("free_floating_dual_arm: simulation failed: %s at t = %g s\n%s\n",
                e.flagName().c_str(), e.time(), e.what());
    try {
      std::rethrow_if_nested(e);  // an exception thrown by the controller comes back nested
    } catch (const std::exception& inner) {
      std::printf("  caused by: %s\n", inner.what());
    }
    return 1;
  }

  // Momentum of robot + bar (world, about the origin): the torques are internal, so it stays at its initial zero.
  GraspConstraintWorkspace<double> gw(sys);
  double grasp_err = 0, h_drift = 0, bar_err = 0, p_bar = 0;  // p_bar: the bar's largest momentum, the scale
  std::printf("dual-arm space robot carrying a %.2f m, 20 kg bar, free-floating base, 50 N squeeze\n", L);
  std::printf("   t [s]   bar x [m]   base x [m]    grasp error [m]   |h| [N s]\n");
  for (size_t k = 0; k < res.t.size(); ++k) {
    VectorX<double> qk = res.x[k].head(nq);
    sim::normalizeQuaternions(model, qk);
    const VectorX<double> vk = res.x[k].tail(nv);
    graspErrors(sys, data, gw, qk, vk);  // runs forwardKinematics(qk, vk) in data
    Force<double> h = spatialMomentum(model, data);
    h += sys.objectPlacement(data).applyTranspose(bar.spatialInertia() * sys.objectTwist(data));
    Vector3<double> p, pd, pdd;
    target(res.t[k], p, pd, pdd);
    bar_err = (sys.objectPlacement(data).r - p).norm();
    grasp_err = std::max(grasp_err, largestGraspPoseMismatch(gw));
    h_drift = std::max(h_drift, h.data.norm());
    p_bar = std::max(p_bar, bar.mass * sys.objectTwist(data).linear().norm());
    std::printf("  %5.2f   %9.6f   %10.3e   %.3e         %.3e\n", res.t[k], sys.objectPlacement(data).r.x(), qk[0],
                largestGraspPoseMismatch(gw), h.data.norm());
  }
  std::printf("%ld CVODE steps, %ld RHS evaluations, %.2f s wall\n", res.stats.steps, res.stats.rhs_evals,
              res.stats.wall_time_s);
  const bool ok = grasp_err < 1e-8 && h_drift < 1e-8 * p_bar && bar_err < 1e-6;
  std::printf("%s: grasp error %.3e m (bound 1e-8); momentum %.3e N s, %.1e of the bar's peak %.2f N s (bound "
              "1e-8); bar off target %.3e m (bound 1e-6)\n", ok ? "PASS" : "FAIL", grasp_err, h_drift,
              h_drift / p_bar, p_bar, bar_err);
  return ok ? 0 : 1;
}
