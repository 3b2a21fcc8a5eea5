// The simulator core (include/unidyn/sim/): the state's rate against integrate, RK4's observed order, CVODE's
// conservation of momentum, energy and quaternion norms, a torque-free spin, events, a sampled controller, the
// failure paths (CV_TOO_MUCH_WORK, a NaN right-hand side, an exception in a callback) and a closed chain held by
// Baumgarte stabilisation. Durations are short: the suite also runs under ASan + UBSan in Debug.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include "support/random_model.hpp"
#include "unidyn/algorithm/cooperative.hpp"
#include "unidyn/algorithm/energy.hpp"
#include "unidyn/models/space_robot.hpp"
#include "unidyn/sim/cvode.hpp"
#include "unidyn/sim/rhs.hpp"
#include "unidyn/sim/rk4.hpp"
#include "unidyn/sim/state.hpp"

using namespace unidyn;
using unidyn::test::relErr;

namespace {

Model<double> spaceRobot(int arms) {
  models::SpaceRobotOptions o;
  o.arms = arms;
  o.base = BaseMode::FreeFloating;
  return models::spaceRobot<double>(o);
}

// A lively state of the space robot: base displaced, turned and moving, arms bent and swinging.
VectorX<double> spaceRobotState(const Model<double>& model) {
  VectorX<double> q = VectorX<double>::Zero(model.nq()), v = VectorX<double>::Zero(model.nv());
  q.head<3>() << 0.1, -0.2, 0.3;
  q.segment<4>(3) = Eigen::Vector4d(0.1, -0.2, 0.15, 0.95).normalized();
  v.head<6>() << 0.05, -0.1, 0.08, 0.02, 0.01, -0.03;
  const double a[7] = {0.3, -0.6, 0.4, 0.9, -0.2, 0.7, 0.1}, w[7] = {0.5, -0.4, 0.3, 0.6, -0.5, 0.4, 0.7};
  for (Index k = 0; k < model.nv() - 6; ++k) {
    const double s = (k / 7) % 2 ? -1.0 : 1.0;  // the second arm mirrored
    q[7 + k] = s * a[k % 7];
    v[6 + k] = s * w[k % 7];
  }
  return sim::makeState(model, q, v);
}

// The error of state x against the reference xr: q on the manifold (difference), v directly; the largest entry.
double stateError(const Model<double>& model, const VectorX<double>& x, const VectorX<double>& xr) {
  VectorX<double> q = x.head(model.nq()), qr = xr.head(model.nq());
  sim::normalizeQuaternions(model, q);
  sim::normalizeQuaternions(model, qr);
  const VectorX<double> dq = difference(model, qr, q);
  return std::max(dq.cwiseAbs().maxCoeff(), (x.tail(model.nv()) - xr.tail(model.nv())).cwiseAbs().maxCoeff());
}

// A single free rigid body (COM at the frame origin, principal axes along the frame's).
Model<double> freeBody() {
  ModelBuilder<double> b;
  b.setBase("body", RigidInertia<double>::fromMassComInertia(2.0, Vector3<double>::Zero(),
                                                              Vector3<double>(1.0, 2.0, 3.0).asDiagonal()),
            BaseMode::FreeFloating);
  return b.build();
}

Matrix3<double> baseRotation(const VectorX<double>& x) {
  return unidyn::detail::readQuaternion<double>(x, 3).normalized().toRotationMatrix();
}

// Momentum (world, about the origin) and kinetic energy of the state x.
std::pair<Force<double>, double> momentumEnergy(const Model<double>& model, Data<double>& data, const VectorX<double>& x) {
  VectorX<double> q = x.head(model.nq());
  sim::normalizeQuaternions(model, q);
  const VectorX<double> v = x.tail(model.nv());
  forwardKinematics(model, data, q, v);
  return {spatialMomentum(model, data), kineticEnergy(model, data)};
}

}  // namespace

TEST_CASE("the state's configuration rate is the derivative of integrate, every joint type") {
  test::RandomTree<double> rt(7);
  for (const BaseMode mode : test::kBaseModes) {
    CAPTURE(toString(mode));
    const Model<double> model = rt.tree(mode, 12, 2);
    for (int trial = 0; trial < 3; ++trial) {
      const VectorX<double> q = rt.config(model), v = rt.velocity(model);
      VectorX<double> qd(model.nq());
      sim::configurationRate(model, q, v, qd);
      const double eps = 1e-6;
      const VectorX<double> fd = (integrate(model, q, VectorX<double>(eps * v)) -
                                  integrate(model, q, VectorX<double>(-eps * v))) / (2 * eps);
      CHECK(relErr(qd, fd) < 1e-8);
      // the ambient quaternion rate is tangent: d/dt ‖q‖² = 0
      for (Index i = 0; i < model.bodies(); ++i) {
        const int off = model.joint(i).quaternionOffset();
        if (off < 0) continue;
        const Index at = model.qIndex(i) + off;
        CHECK(std::abs(q.segment<4>(at).dot(qd.segment<4>(at))) < 1e-14);
      }
    }
    VectorX<double> q = rt.config(model);
    q *= 1.0;  // a copy
    for (Index i = 0; i < model.bodies(); ++i)
      if (model.joint(i).quaternionOffset() >= 0) q.segment<4>(model.qIndex(i) + model.joint(i).quaternionOffset()) *= 1.3;
    const bool has_quaternion = sim::quaternionNormError(model, q) > 0;
    if (has_quaternion) CHECK(sim::quaternionNormError(model, q) == Approx(0.3).epsilon(1e-12));
    CHECK(sim::normalizeQuaternions(model, q));
    CHECK(sim::quaternionNormError(model, q) < 1e-15);
  }
}

TEST_CASE("RK4 on the ambient state is 4th order: free-floating space robot, 1 arm, driven joints") {
  const Model<double> model = spaceRobot(1);
  const sim::Controller<double> drive = [](double t, const VectorX<double>&, const VectorX<double>&, VectorX<double>& tau) {
    // small: the distal links' inertias are ~0.01 kg m², so a larger drive spins them beyond what h = 1/20 resolves
    for (Index k = 6; k < tau.size(); ++k) tau[k] = 0.02 * std::sin(2.0 * t + 0.5 * double(k));
  };
  sim::OpenChainRhs<double> rhs(model, drive);
  const VectorX<double> x0 = spaceRobotState(model);
  const double T = 0.5;
  // reference: CVODE Adams at a tolerance far below RK4's errors
  sim::SimulationOptions ref_opt;
  ref_opt.rtol = 1e-12;
  ref_opt.atol = 1e-13;
  const VectorX<double> x_ref = sim::simulateCvode(rhs, x0, 0.0, {T}, ref_opt).x.back();
  double err[3];
  const int steps[3] = {10, 20, 40};
  for (int i = 0; i < 3; ++i) {
    sim::SimulationOptions o;
    o.method = sim::Method::Rk4;
    o.rk4_step = T / steps[i];
    const auto r = sim::simulateRk4(rhs, x0, 0.0, {T}, o);
    CHECK(r.stats.steps == steps[i]);
    CHECK(r.stats.rhs_evals == 4 * steps[i]);
    err[i] = stateError(model, r.x.back(), x_ref);
    CHECK(sim::quaternionNormError(model, r.x.back().head(model.nq())) < 1e-15);
  }
  const double p1 = std::log2(err[0] / err[1]), p2 = std::log2(err[1] / err[2]);
  WARN("RK4 errors at h = 1/20, 1/40, 1/80 over 0.5 s: " << err[0] << ", " << err[1] << ", " << err[2] << "; ratios "
                                               << err[0] / err[1] << ", " << err[1] / err[2] << "; observed order "
                                               << p1 << ", " << p2);
  CHECK(err[2] > 1e-11);  // well above the reference's error
  CHECK(p1 > 3.7);
  CHECK(p1 < 4.3);
  CHECK(p2 > 3.7);
  CHECK(p2 < 4.3);
}

TEST_CASE("free-floating, no gravity, no torques: Adams keeps momentum, energy and the quaternion norm") {
  const Model<double> model = spaceRobot(1);
  sim::OpenChainRhs<double> rhs(model);
  const VectorX<double> x0 = spaceRobotState(model);
  sim::SimulationOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  const auto r = sim::simulateCvode(rhs, x0, 0.0, sim::outputGrid(0.0, 3.0, 0.1), o);
  REQUIRE(r.t.size() == 31);
  CHECK(r.t.back() == 3.0);
  Data<double> data(model);
  const auto [h0, E0] = momentumEnergy(model, data, r.x.front());
  double dh = 0, dE = 0, dn = 0;
  for (const auto& x : r.x) {
    const auto [h, E] = momentumEnergy(model, data, x);
    dh = std::max(dh, (h.data - h0.data).norm() / h0.data.norm());
    dE = std::max(dE, std::abs(E - E0) / E0);
    dn = std::max(dn, sim::quaternionNormError(model, x.head(model.nq())));
  }
  WARN("3 s, Adams rtol 1e-10: momentum drift " << dh << ", energy drift " << dE << ", quaternion norm error " << dn
                                                << "; steps " << r.stats.steps << ", RHS evaluations "
                                                << r.stats.rhs_evals << ", last order " << r.stats.last_order
                                                << ", wall " << r.stats.wall_time_s << " s");
  CHECK(dh < 1e-9);
  CHECK(dE < 1e-8);
  CHECK(dn < 1e-12);
  CHECK(r.stats.steps > 0);
  CHECK(r.stats.rhs_evals >= r.stats.steps);
  CHECK(r.stats.last_order >= 1);
  CHECK(r.stats.last_step > 0);
  CHECK(r.stats.jacobian_evals == 0);  // Adams: no Jacobian
  CHECK(r.stats.restarts == 0);
  // BDF (Newton, dense difference-quotient Jacobian) on the same run: the same state, Jacobians counted
  sim::SimulationOptions b = o;
  b.method = sim::Method::Bdf;
  const auto rb = sim::simulateCvode(rhs, x0, 0.0, {0.5}, b);
  auto it = std::find(r.t.begin(), r.t.end(), 0.5);
  REQUIRE(it != r.t.end());
  const double e_bdf = stateError(model, rb.x.back(), r.x[static_cast<size_t>(it - r.t.begin())]);
  WARN("BDF vs Adams at t = 0.5: " << e_bdf << "; BDF steps " << rb.stats.steps << ", Jacobian evaluations "
                                 << rb.stats.jacobian_evals << ", RHS evaluations for them "
                                 << rb.stats.rhs_evals_jacobian);
  CHECK(e_bdf < 1e-7);
  CHECK(rb.stats.jacobian_evals > 0);
  CHECK(rb.stats.rhs_evals_jacobian >= rb.stats.jacobian_evals * rhs.size());
}

TEST_CASE("a torque-free body spinning about a principal axis keeps its axis and its world velocity") {
  const Model<double> model = freeBody();
  sim::OpenChainRhs<double> rhs(model);
  const Matrix3<double> R0 = expSO3<double>(Vector3<double>(0.3, -0.5, 0.2));
  const double w = 2.0;
  const Vector3<double> p0(0.5, -0.3, 1.0), v_world(0.3, -0.1, 0.2);
  VectorX<double> q(7), v(6);
  q.head<3>() = p0;
  unidyn::detail::writeQuaternion<double>(Quaternion<double>(R0), q, 3);
  v << 0, 0, w, R0.transpose() * v_world;  // body coordinates: [ω; v]
  sim::SimulationOptions o;
  o.rtol = 1e-11;
  o.atol = 1e-13;
  const auto r = sim::simulateCvode(rhs, sim::makeState(model, q, v), 0.0, sim::outputGrid(0.0, 2.0, 0.25), o);
  double e_axis = 0, e_rot = 0, e_pos = 0, e_w = 0;
  for (size_t k = 0; k < r.t.size(); ++k) {
    const double t = r.t[k];
    const VectorX<double>& x = r.x[k];
    const Matrix3<double> R = baseRotation(x);
    const Matrix3<double> R_exact = R0 * expSO3<double>(Vector3<double>(0, 0, w * t));
    e_axis = std::max(e_axis, (R.col(2) - R0.col(2)).norm());  // the spin axis in the world
    e_rot = std::max(e_rot, (R - R_exact).cwiseAbs().maxCoeff());
    e_pos = std::max(e_pos, (x.head<3>() - (p0 + t * v_world)).norm());
    e_w = std::max(e_w, (x.segment<3>(7) - Vector3<double>(0, 0, w)).norm());
  }
  WARN("spin about the major axis, 2 s: axis error " << e_axis << ", rotation error " << e_rot << ", position error "
                                                     << e_pos << ", ω error " << e_w);
  CHECK(e_axis < 1e-9);
  CHECK(e_rot < 1e-8);
  CHECK(e_pos < 1e-9);
  CHECK(e_w < 1e-10);
}

TEST_CASE("events: roots located exactly, each reported once, directions honoured, terminal stop") {
  const Model<double> model = freeBody();
  sim::OpenChainRhs<double> rhs(model);
  const double w = 2.0;
  VectorX<double> q(7), v(6);
  q << 0, 0, 0, 0, 0, 0, 1;
  v << 0, 0, w, 0, 0, 0;
  const VectorX<double> x0 = sim::makeState(model, q, v);
  // g = the world x component of the body's x axis, cos(w t): roots at π/4 (falling) and 3π/4 (rising)
  sim::EventFunctions ev;
  ev.count = 2;
  ev.g = [](double, const Eigen::Ref<const VectorX<double>>& x, Eigen::Ref<VectorX<double>> g) {
    const double c = baseRotation(VectorX<double>(x))(0, 0);
    g[0] = c;
    g[1] = c;
  };
  ev.direction = {0, +1};  // component 1: rising only
  sim::SimulationOptions o;
  o.rtol = 1e-11;
  o.atol = 1e-13;
  // an output time at a root, too (3π/8 · 2 = 3π/4 is not on the grid; π/4 is put on it)
  std::vector<double> outs = {0.5, M_PI / 4, 1.0, 1.5, 2.0, 2.5, 3.0};
  const auto r = sim::simulateCvode(rhs, x0, 0.0, outs, o, &ev);
  REQUIRE(r.events.size() == 3);
  CHECK(r.events[0].index == 0);
  CHECK(r.events[0].direction == -1);
  CHECK(r.events[1].direction == +1);
  CHECK(r.events[2].direction == +1);
  CHECK(((r.events[1].index == 0 && r.events[2].index == 1) || (r.events[1].index == 1 && r.events[2].index == 0)));
  const double e0 = std::abs(r.events[0].t - M_PI / 4), e1 = std::abs(r.events[1].t - 3 * M_PI / 4);
  WARN("event time errors: " << e0 << ", " << e1 << "; root-function evaluations " << r.stats.root_evals);
  CHECK(e0 < 1e-9);
  CHECK(e1 < 1e-9);
  CHECK(r.events[2].t == r.events[1].t);
  CHECK(r.t.size() == outs.size() + 1);  // every output still delivered
  CHECK(!r.stopped_by_event);
  // terminal: the run ends at the first root, its state the last sample
  ev.terminal = true;
  const auto rt = sim::simulateCvode(rhs, x0, 0.0, outs, o, &ev);
  REQUIRE(rt.events.size() == 1);
  CHECK(rt.stopped_by_event);
  CHECK(rt.t.back() == rt.events[0].t);
  CHECK(std::abs(baseRotation(rt.x.back())(0, 0)) < 1e-9);
}

TEST_CASE("a sampled controller (zero-order hold): exactly T / Ts calls, the held command integrated exactly") {
  // a slider: a 2 kg body on a prismatic joint, fixed base, no gravity; ẍ = u / m with u(t) = cos(t) held
  ModelBuilder<double> b;
  b.setBase("ground", RigidInertia<double>::fromMassComInertia(1.0, Vector3<double>::Zero(), Matrix3<double>::Identity()),
            BaseMode::Fixed);
  b.addBody("slider", "ground", "slide", Joint<double>::prismatic(Vector3<double>::UnitX()), Transform<double>(),
            RigidInertia<double>::fromMassComInertia(2.0, Vector3<double>::Zero(), 0.1 * Matrix3<double>::Identity()));
  const Model<double> model = b.build();
  long calls = 0;
  const sim::Controller<double> u = [&calls](double t, const VectorX<double>&, const VectorX<double>&, VectorX<double>& tau) {
    ++calls;
    tau[0] = std::cos(t);
  };
  const double T = 1.0, Ts = 0.05, m = 2.0;
  const int N = 20;
  // the ZOH solution: on [k Ts, (k+1) Ts) the acceleration is cos(k Ts) / m
  double x_exact = 0, v_exact = 0;
  for (int k = 0; k < N; ++k) {
    const double a = std::cos(k * Ts) / m;
    x_exact += v_exact * Ts + 0.5 * a * Ts * Ts;
    v_exact += a * Ts;
  }
  const VectorX<double> x0 = VectorX<double>::Zero(2);
  for (const sim::Method method : {sim::Method::Adams, sim::Method::Bdf, sim::Method::Rk4}) {
    CAPTURE(sim::toString(method));
    sim::OpenChainRhs<double> rhs(model, u);
    sim::SimulationOptions o;
    o.method = method;
    o.rtol = 1e-12;
    o.atol = 1e-14;
    o.controller_period = Ts;
    o.rk4_step = 0.01;
    calls = 0;
    const auto r = sim::simulate(rhs, x0, 0.0, sim::outputGrid(0.0, T, 0.25), o);
    CHECK(calls == N);
    CHECK(r.stats.controller_calls == N);
    CHECK(rhs.controllerCalls() == N);
    if (method != sim::Method::Rk4) CHECK(r.stats.restarts == N - 1);
    // RK4 is exact on the piecewise quadratic x(t); CVODE restarts at order 1 at each of the 20 samples
    const double tol = method == sim::Method::Rk4 ? 1e-13 : 1e-9;
    CHECK(std::abs(r.x.back()[0] - x_exact) < tol);
    CHECK(std::abs(r.x.back()[1] - v_exact) < tol);
    CHECK(std::abs(r.x.back()[1] - std::sin(T) / m) > 1e-3);  // not the continuous command's answer
    // a controller period that does not divide the outputs: still ceil(T / Ts) calls
    sim::SimulationOptions o2 = o;
    o2.controller_period = 0.3;
    calls = 0;
    sim::OpenChainRhs<double> rhs2(model, u);
    sim::simulate(rhs2, x0, 0.0, sim::outputGrid(0.0, T, 0.25), o2);
    CHECK(calls == 4);  // t = 0, 0.3, 0.6, 0.9
  }
}

TEST_CASE("failures: CV_TOO_MUCH_WORK by name with the last good state") {
  const Model<double> model = spaceRobot(1);
  sim::OpenChainRhs<double> rhs(model);
  const VectorX<double> x0 = spaceRobotState(model);
  sim::SimulationOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  o.max_steps = 20;
  bool thrown = false;
  try {
    sim::simulateCvode(rhs, x0, 0.0, {1.0}, o);
  } catch (const sim::SimulationError& e) {
    thrown = true;
    WARN(e.what());
    CHECK(e.flag() == CV_TOO_MUCH_WORK);
    CHECK(e.flagName() == "CV_TOO_MUCH_WORK");
    CHECK(std::string(e.what()).find("CV_TOO_MUCH_WORK") != std::string::npos);
    REQUIRE(e.time() > 0);
    CHECK(e.time() < 1.0);
    REQUIRE(e.lastGoodState().size() == x0.size());
    CHECK(e.lastGoodState().allFinite());
    CHECK(e.partialResult().stats.steps == 20);
    CHECK(e.partialResult().t.size() == 1);  // the initial state only
    // the state kept is the solution at the time reported
    sim::SimulationOptions tight = o;
    tight.max_steps = 100000;
    const auto r = sim::simulateCvode(rhs, x0, 0.0, {e.time()}, tight);
    CHECK(stateError(model, e.lastGoodState(), r.x.back()) < 1e-8);
  }
  CHECK(thrown);
}

TEST_CASE("failures: a NaN right-hand side is returned as recoverable, then reported with the last good state") {
  const Model<double> model = freeBody();
  const double t_bad = 0.17;
  const sim::Controller<double> bad = [t_bad](double t, const VectorX<double>&, const VectorX<double>&, VectorX<double>& tau) {
    if (t > t_bad) tau[2] = NAN;  // a NaN torque about z from t_bad on
  };
  sim::OpenChainRhs<double> rhs(model, bad);
  VectorX<double> q(7), v(6);
  q << 0, 0, 0, 0, 0, 0, 1;
  v << 0.1, 0.2, 0.3, 0.1, 0, 0;
  const VectorX<double> x0 = sim::makeState(model, q, v);
  for (const sim::Method method : {sim::Method::Adams, sim::Method::Bdf}) {
    CAPTURE(sim::toString(method));
    sim::SimulationOptions o;
    o.method = method;
    bool thrown = false;
    try {
      sim::simulateCvode(rhs, x0, 0.0, sim::outputGrid(0.0, 0.5, 0.05), o);
    } catch (const sim::SimulationError& e) {
      thrown = true;
      WARN(sim::toString(method) << ": " << e.what());
      CHECK(e.flag() < 0);
      CHECK(e.flagName() == (method == sim::Method::Adams ? "CV_CONV_FAILURE" : "CV_RHSFUNC_FAIL"));
      CHECK(e.time() <= t_bad);
      CHECK(e.time() > t_bad - 0.05);
      CHECK(std::string(e.what()).find("not finite") != std::string::npos);
      CHECK(e.lastGoodState().allFinite());
      CHECK(e.partialResult().stats.recoverable_rhs_failures > 0);  // returned as recoverable first
      CHECK(e.partialResult().stats.recoverable_rhs_failures <= o.max_recoverable_failures + 1);
      CHECK(e.partialResult().t.size() == 4);  // t = 0, 0.05, 0.1, 0.15
    }
    CHECK(thrown);
  }
}

TEST_CASE("failures: an exception in the controller crosses no C frame; it comes back nested in SimulationError") {
  const Model<double> model = freeBody();
  const sim::Controller<double> broken = [](double t, const VectorX<double>&, const VectorX<double>&, VectorX<double>&) {
    if (t > 0.2) throw std::logic_error("controller broke");
  };
  sim::OpenChainRhs<double> rhs(model, broken);
  VectorX<double> q(7), v(6);
  q << 0, 0, 0, 0, 0, 0, 1;
  v << 0.1, 0.2, 0.3, 0.1, 0, 0;
  const VectorX<double> x0 = sim::makeState(model, q, v);
  for (const sim::Method method : {sim::Method::Adams, sim::Method::Bdf, sim::Method::Rk4}) {
    CAPTURE(sim::toString(method));
    sim::SimulationOptions o;
    o.method = method;
    o.rk4_step = 0.01;
    bool thrown = false, nested = false;
    try {
      sim::simulate(rhs, x0, 0.0, {0.1, 0.5}, o);
    } catch (const sim::SimulationError& e) {
      thrown = true;
      CHECK(std::string(e.what()).find("controller broke") != std::string::npos);
      // CVODE's flag: Adams' fixed-point iteration counts the failed evaluation as a convergence failure
      if (method == sim::Method::Adams) CHECK(e.flagName() == "CV_CONV_FAILURE");
      if (method == sim::Method::Bdf) CHECK(e.flagName() == "CV_RHSFUNC_FAIL");
      if (method == sim::Method::Rk4) CHECK(e.flagName() == "RK4_RHS_EXCEPTION");
      CHECK(e.partialResult().stats.steps < 1000);  // failed at once, no creeping toward t = 0.2
      CHECK(e.time() <= 0.2 + 1e-12);
      CHECK(e.time() > 0.1);
      CHECK(e.lastGoodState().allFinite());
      CHECK(e.partialResult().t.size() == 2);  // t = 0 and 0.1
      try {
        std::rethrow_if_nested(e);
      } catch (const std::logic_error& inner) {
        nested = std::string(inner.what()) == "controller broke";
      }
    }
    CHECK(thrown);
    CHECK(nested);
  }
  // a sampled controller runs outside CVODE's frames: the same error, its own flag name
  sim::SimulationOptions o;
  o.controller_period = 0.05;
  bool nested = false;
  try {
    sim::simulateCvode(rhs, x0, 0.0, {0.1, 0.5}, o);
  } catch (const sim::SimulationError& e) {
    CHECK(e.flagName() == "CONTROLLER_EXCEPTION");
    CHECK(e.time() == Approx(0.25).margin(1e-15));  // the first sample after t = 0.2
    CHECK(e.lastGoodState().allFinite());
    try {
      std::rethrow_if_nested(e);
    } catch (const std::logic_error& inner) {
      nested = std::string(inner.what()) == "controller broke";
    }
  }
  CHECK(nested);
}

// The 2-arm space robot holding an object at a closed state (grasp 0 fixes the object on arm 1; grasp 1 is placed
// where that object is at q), v projected onto the constraints; half speed: fewer steps under ASan.
struct HeldObject {
  Model<double> model = spaceRobot(2);
  RigidObject<double> obj{20.0, Vector3<double>(0.01, -0.02, 0.03), Vector3<double>(0.5, 0.6, 0.7).asDiagonal()};
  std::optional<CooperativeSystem<double>> sys;
  VectorX<double> q, v;
  HeldObject() {
    const VectorX<double> x0 = spaceRobotState(model);
    q = x0.head(model.nq());
    v = 0.5 * x0.tail(model.nv());
    Data<double> data(model);
    forwardKinematics(model, data, q);
    const Frame<double>& f0 = model.frame(model.frameId("arm1_ee"));
    const Frame<double>& f1 = model.frame(model.frameId("arm2_ee"));
    const Transform<double> P0 = Transform<double>::translation(Vector3<double>(0, 0, 0.1));
    const Transform<double> X_o = P0 * (f0.placement * data.X_world[f0.body]);
    const Transform<double> P1 = X_o * (f1.placement * data.X_world[f1.body]).inverse();
    sys.emplace(model, obj, std::vector<Grasp<double>>{{model.frameId("arm1_ee"), P0}, {model.frameId("arm2_ee"), P1}});
    GraspConstraintWorkspace<double> gw(*sys);
    projectVelocity(*sys, data, gw, q, v);
    REQUIRE(gw.velocity_residual < 1e-12);
    graspErrors(*sys, data, gw, q, v);
    REQUIRE(largestGraspPoseMismatch(gw) < 1e-12);
  }
  HeldObject(const HeldObject&) = delete;
  HeldObject& operator=(const HeldObject&) = delete;
  // the largest grasp pose mismatch over a trajectory
  double largestMismatch(const std::vector<VectorX<double>>& xs) const {
    Data<double> data(model);
    GraspConstraintWorkspace<double> gw(*sys);
    double e = 0;
    for (const auto& x : xs) {
      VectorX<double> qq = x.head(model.nq());
      sim::normalizeQuaternions(model, qq);
      graspErrors(*sys, data, gw, qq, VectorX<double>(x.tail(model.nv())));
      e = std::max(e, largestGraspPoseMismatch(gw));
    }
    return e;
  }
};

TEST_CASE("closed chain: the 2-arm space robot holding an object keeps its grasps (Baumgarte), Adams rtol 1e-10") {
  const HeldObject held;
  const Model<double>& model = held.model;
  const RigidObject<double>& obj = held.obj;
  const CooperativeSystem<double>& sys = *held.sys;
  const VectorX<double>&q = held.q, &v = held.v;
  Data<double> data(model);
  GraspConstraintWorkspace<double> gw(sys);

  // internal torques only (no base wrench): the momentum of robot and object is kept
  const sim::Controller<double> stir = [](double t, const VectorX<double>&, const VectorX<double>&, VectorX<double>& tau) {
    for (Index k = 6; k < tau.size(); ++k) tau[k] = 0.1 * std::sin(3.0 * t + double(k));
  };
  sim::ClosedChainRhs<double> rhs(sys, stir, /*kp=*/100.0, /*kd=*/20.0);
  sim::SimulationOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  const auto r = sim::simulateCvode(rhs, sim::makeState(model, q, v), 0.0, sim::outputGrid(0.0, 1.0, 0.25), o);
  const auto totalMomentum = [&](const VectorX<double>& x) {
    VectorX<double> qq = x.head(model.nq());
    sim::normalizeQuaternions(model, qq);
    forwardKinematics(model, data, qq, VectorX<double>(x.tail(model.nv())));
    Force<double> h = spatialMomentum(model, data);
    const RigidInertia<double> Mo = obj.spatialInertia();
    h += sys.objectPlacement(data, 0).applyTranspose(Mo * sys.objectTwist(data, 0));
    return h;
  };
  const Force<double> h0 = totalMomentum(r.x.front());
  double e_pos = 0, e_rot = 0, e_vel = 0, dh = 0;
  for (const auto& x : r.x) {
    VectorX<double> qq = x.head(model.nq());
    sim::normalizeQuaternions(model, qq);
    graspErrors(sys, data, gw, qq, VectorX<double>(x.tail(model.nv())));
    double p = 0, a = 0;
    largestGraspPoseMismatch(gw, &p, &a);
    e_pos = std::max(e_pos, p);
    e_rot = std::max(e_rot, a);
    e_vel = std::max(e_vel, gw.vel_error.cwiseAbs().maxCoeff());
    dh = std::max(dh, (totalMomentum(x).data - h0.data).norm() / h0.data.norm());
  }
  WARN("closed chain, 1 s: grasp position error " << e_pos << " m, rotation " << e_rot << " rad, twist " << e_vel
                                                  << ", momentum drift " << dh << "; steps " << r.stats.steps
                                                  << ", RHS evaluations " << r.stats.rhs_evals << ", wall "
                                                  << r.stats.wall_time_s << " s");
  CHECK(e_pos < 1e-9);
  CHECK(e_rot < 1e-9);
  CHECK(e_vel < 1e-8);
  CHECK(dh < 1e-8);
  CHECK(!rhs.workspace().singular);
}

namespace {
// Total energy T + U (gravity and springs) of the state x.
double totalEnergy(const Model<double>& model, Data<double>& data, const VectorX<double>& x) {
  VectorX<double> q = x.head(model.nq());
  sim::normalizeQuaternions(model, q);
  forwardKinematics(model, data, q, VectorX<double>(x.tail(model.nv())));
  return kineticEnergy(model, data) + potentialEnergy(model, data, q);
}

// The former spring law −K (q ⊖ q₀), −Kb Δxb (no Jacobian), as a command on top of the model's own springs.
sim::Controller<double> formerSpringLaw(const Model<double>& model) {
  auto data = std::make_shared<Data<double>>(model);
  return [&model, data](double, const VectorX<double>& q, const VectorX<double>&, VectorX<double>& tau) {
    const VectorX<double> zero = VectorX<double>::Zero(model.nv()), dx = difference(model, model.restConfiguration(), q);
    passiveForces(model, *data, q, zero, zero);  // the springs alone (the runs have no dampers)
    tau = -(model.stiffness().array() * dx.array()).matrix() - data->tau_passive;
    if (model.baseMode() == BaseMode::Flexible) tau.head<6>() = -model.baseStiffness() * dx.head<6>() - data->tau_passive.head<6>();
  };
}

struct Conservation {
  double energy = 0, momentum = 0, wall = 0;
  long steps = 0;
};

// Adams rtol 1e-10 for T seconds, sampled every 0.1 s: the largest relative energy (and momentum) change.
Conservation runConservation(const Model<double>& model, const VectorX<double>& x0, double T,
                             sim::Controller<double> u = {}) {
  sim::OpenChainRhs<double> rhs(model, std::move(u));
  sim::SimulationOptions o;
  o.method = sim::Method::Adams;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  const auto r = sim::simulate(rhs, x0, 0.0, sim::outputGrid(0.0, T, 0.1), o);
  REQUIRE(r.t.back() == T);
  Data<double> data(model);
  const double E0 = totalEnergy(model, data, x0);
  const Force<double> h0 = spatialMomentum(model, data);
  Conservation c;
  for (const auto& x : r.x) {
    c.energy = std::max(c.energy, std::abs(totalEnergy(model, data, x) - E0) / E0);
    c.momentum = std::max(c.momentum, (spatialMomentum(model, data).data - h0.data).norm() / h0.data.norm());
  }
  c.wall = r.stats.wall_time_s;
  c.steps = r.stats.steps;
  return c;
}
}  // namespace

// Small hand-built models: 10 s at rtol 1e-10 with the 1-arm space robot takes ~3 minutes per run under ASan + UBSan.
TEST_CASE("flexible base, coupled SPD Kb, no damping: Adams keeps the energy T + ½ Δxᵀ Kb Δx for 10 s") {
  // a 500 kg base (unequal principal moments, COM off its origin) on a coupled spring, carrying an unactuated boom
  test::RandomTree<double> rt(21);
  const Matrix6<double> A = Matrix6<double>::NullaryExpr([&] { return rt.uniform(-1, 1); });
  Vector6<double> scale;
  scale << 20, 20, 20, 55, 55, 55;  // ~400 N m/rad and ~3000 N/m: periods of a few seconds
  const Matrix6<double> Kb = scale.asDiagonal() * (A * A.transpose() + 0.3 * Matrix6<double>::Identity()) * scale.asDiagonal();
  ModelBuilder<double> b;
  b.setBase("base", RigidInertia<double>::fromMassComInertia(500.0, Vector3<double>(0.02, -0.03, 0.01), Vector3<double>(60, 80, 100).asDiagonal()),
            BaseMode::Flexible);
  b.setBaseSpring(Kb, Matrix6<double>::Zero());
  b.addBody("boom", "base", "boom_joint", Joint<double>::revolute(Vector3<double>::UnitY()), Transform<double>::translation(Vector3<double>(0, 0.5, 0)),
            RigidInertia<double>::fromMassComInertia(20.0, Vector3<double>(0, 0, 0.4), Vector3<double>(0.5, 0.5, 0.1).asDiagonal()));
  const Model<double> model = b.build();
  VectorX<double> dq(7), v(7);
  dq << 0.3, -0.2, 0.4, 0.2, -0.15, 0.25, 0.5;  // base turned 0.54 rad and displaced 0.35 m from its rest pose
  v << 0.05, -0.1, 0.08, 0.02, 0.01, -0.03, 0.5;
  const VectorX<double> x0 = sim::makeState(model, integrate(model, model.restConfiguration(), dq), v);
  const Conservation now = runConservation(model, x0, 10.0);
  const Conservation former = runConservation(model, x0, 1.0, formerSpringLaw(model));
  WARN("flexible base, 10 s: energy drift " << now.energy << " (the former −Kb Δx law, 1 s: " << former.energy << "); steps "
                                            << now.steps << ", wall " << now.wall << " s + " << former.wall << " s");
  CHECK(now.energy < 1e-8);
  CHECK(former.energy > 1e-4);
}

TEST_CASE("flexible arm: elastic revolute, spherical and free joints, free-floating, no damping: energy and momentum for 10 s") {
  // a free-floating base, an elastic revolute link, a payload on an elastic spherical joint (unequal stiffnesses) and
  // a tip body on an elastic free joint (6 unequal stiffnesses)
  ModelBuilder<double> b;
  b.setBase("base", RigidInertia<double>::fromMassComInertia(50.0, Vector3<double>(0.02, -0.03, 0.01), Vector3<double>(6, 8, 10).asDiagonal()),
            BaseMode::FreeFloating);
  b.addBody("link", "base", "joint", Joint<double>::revolute(Vector3<double>::UnitY()), Transform<double>::translation(Vector3<double>(0, 0.5, 0)),
            RigidInertia<double>::fromMassComInertia(10.0, Vector3<double>(0, 0, 0.4), Vector3<double>(0.5, 0.5, 0.1).asDiagonal()));
  b.addBody("payload", "link", "payload_joint", Joint<double>::spherical(), Transform<double>::translation(Vector3<double>(0, 0, 0.8)),
            RigidInertia<double>::fromMassComInertia(5.0, Vector3<double>(0.02, -0.01, 0.1), Vector3<double>(0.2, 0.25, 0.3).asDiagonal()));
  b.addBody("tip", "payload", "tip_joint", Joint<double>::free(), Transform<double>::translation(Vector3<double>(0, 0, 0.3)),
            RigidInertia<double>::fromMassComInertia(2.0, Vector3<double>(0.01, 0.0, 0.02), Vector3<double>(0.05, 0.06, 0.07).asDiagonal()));
  b.setForceLaw("joint", ForceLaw::SpringDamper, 20.0);
  const double k_payload[3] = {1, 1.5, 2.2}, k_tip[6] = {0.4, 0.6, 0.8, 6, 9, 12};
  for (int k = 0; k < 3; ++k) b.setForceLaw("payload_joint", ForceLaw::SpringDamper, k_payload[k], 0.0, k);
  for (int k = 0; k < 6; ++k) b.setForceLaw("tip_joint", ForceLaw::SpringDamper, k_tip[k], 0.0, k);
  const Model<double> model = b.build();
  REQUIRE(model.nv() == 6 + 1 + 3 + 6);
  // displaced and moving everywhere, the springs stretched by a few tenths (rad, m); the rotation errors stay below
  // 1.9 rad (the log chart's potential jumps where a free joint's rotation error passes π)
  VectorX<double> dq(16), v(16);
  dq << 0.3, -0.2, 0.4, 0.2, -0.15, 0.25, 0.5, 0.5, -0.4, 0.6, 0.3, -0.25, 0.2, 0.05, -0.08, 0.06;
  v << 0.05, -0.1, 0.08, 0.02, 0.01, -0.03, 0.5, 0.3, -0.5, 0.4, -0.4, 0.3, 0.2, 0.1, -0.1, 0.05;
  const VectorX<double> x0 = sim::makeState(model, integrate(model, model.restConfiguration(), dq), v);
  const Conservation now = runConservation(model, x0, 10.0);
  const Conservation former = runConservation(model, x0, 1.0, formerSpringLaw(model));
  WARN("flexible arm, 10 s: energy drift " << now.energy << ", momentum drift " << now.momentum << " (the former −K Δx law, 1 s: energy "
                                           << former.energy << "); steps " << now.steps << ", wall " << now.wall << " s + "
                                           << former.wall << " s");
  CHECK(now.energy < 1e-8);
  CHECK(now.momentum < 1e-8);
  CHECK(former.energy > 1e-4);
}

TEST_CASE("BDF with projection holds the grasps to the projection's tolerance; Adams refuses projection by name") {
  const HeldObject held;
  const sim::Controller<double> stir = [](double t, const VectorX<double>&, const VectorX<double>&, VectorX<double>& tau) {
    for (Index k = 6; k < tau.size(); ++k) tau[k] = 0.1 * std::sin(3.0 * t + double(k));
  };
  sim::SimulationOptions o;
  o.method = sim::Method::Bdf;
  o.rtol = 1e-8;
  o.atol = 1e-10;
  const VectorX<double> x0 = sim::makeState(held.model, held.q, held.v);
  const std::vector<double> grid = sim::outputGrid(0.0, 2.0, 0.1);
  sim::ClosedChainRhs<double> plain(*held.sys, stir);  // no Baumgarte: only the projection holds the loop
  const auto free_run = sim::simulateCvode(plain, x0, 0.0, grid, o);
  o.project = true;
  sim::ClosedChainRhs<double> projected(*held.sys, stir);
  const auto run = sim::simulateCvode(projected, x0, 0.0, grid, o);
  const double e_free = held.largestMismatch(free_run.x), e_proj = held.largestMismatch(run.x);
  WARN("BDF rtol 1e-8, 2 s, no Baumgarte: largest grasp mismatch " << e_free << " without projection, " << e_proj
                                                                     << " with (" << run.stats.projections
                                                                     << " projections, " << run.stats.steps << " steps)");
  CHECK(run.stats.projections > 0);
  CHECK(e_proj <= 1e-11);       // projectConfiguration's tolerance is 1e-12
  CHECK(e_free > 10 * e_proj);  // and the projection is what holds it
  CHECK(sim::quaternionNormError(held.model, run.x.back().head(held.model.nq())) <= 1e-14);
  // the projected run follows the same motion as the free one, to the free run's own constraint drift
  CHECK(stateError(held.model, run.x.back(), free_run.x.back()) < 1e-5);

  o.method = sim::Method::Adams;
  sim::ClosedChainRhs<double> adams(*held.sys, stir);
  try {
    sim::simulateCvode(adams, x0, 0.0, grid, o);
    FAIL("projection with Adams must fail");
  } catch (const sim::SimulationError& e) {
    CHECK(e.flagName() == "CV_ILL_INPUT");
    CHECK(e.time() == 0.0);
    CHECK_THAT(e.what(), Catch::Contains("CVodeSetProjFn"));
  }
}
