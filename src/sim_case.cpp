// One simulation of a scenario (sim_case.hpp): what is simulated, its controllers, the run and its figures.
//
// Controllers (the scenario's "controller"):
//   none             zero commands; the passive force laws still act
//   pd               τ = −kp (q ⊖ target) − kd v at the active DoFs (N m/rad, N m s/rad); a free-flying base's
//                    thrusters fb = −base_kp (q_b ⊖ target_b) − base_kd V_b hold it
//   computed_torque  open chain: the active joints follow a min-jerk path from the initial q to `target` in `time`,
//                    q̈_a = q̈_ref + kd (v_ref − v) + kp (q_ref ⊖ q), τ from the library's inverse dynamics (RNEA
//                    with every DoF active, else the reduced form, Eq. 28, which leaves the base free);
//                    with an object: the object follows a min-jerk path (path.translation in world axes,
//                    path.rpy about its own axes) in `time`, V̇o = V̇ref + kd (Vref − Vo) + kp e, τ from the
//                    cooperative inverse dynamics (the arms' null space damped by null_kd)
//   capture          until the weld, a virtual spring–damper pulls the hand toward the handle in the hand's axes:
//                    force kp e_p + kd ė_p (N/m, N s/m; e_p the handle's origin seen from the hand), moment
//                    rotation_kp e_R + rotation_kd ė_R (e_R the log of the handle's attitude; default 0: the hand
//                    closes wherever it points), through the generalized Jacobian, τa = J*ᵀ F (Eq. 41: the torques that
//                    move the hand so on a free base, whose momentum they do not change), and the joints damped,
//                    −null_kd va; after it, the joints damped only (the system comes to turn as one body)

#include "sim_case.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "state.hpp"
#include "unidyn/algorithm/cooperative.hpp"
#include "unidyn/algorithm/dynamics.hpp"
#include "unidyn/algorithm/energy.hpp"
#include "unidyn/algorithm/impact.hpp"
#include "unidyn/algorithm/jacobian.hpp"  // frameVelocity
#include "unidyn/algorithm/kinematics.hpp"  // framePlacement
#include "unidyn/algorithm/reduced.hpp"
#include "unidyn/io/urdf_writer.hpp"
#include "unidyn/model/configuration.hpp"
#include "unidyn/sim/cvode.hpp"
#include "unidyn/sim/rhs.hpp"

namespace unidyn::cli {

namespace {

using Eigen::VectorXd;

constexpr const char* kObjectLink = "captured_object";
constexpr const char* kObjectJoint = "captured_object_free";

/// Checks a vector read from the scenario against the robot, naming the key as the scenario's errors do.
void checkSize(const Scenario& s, const VectorXd& x, Index n, const std::string& key, const char* size_name) {
  if (x.size() != n)
    throw std::runtime_error(s.path + ": " + key + ": expected " + std::to_string(n) + " numbers (" + size_name +
                             "), got " + std::to_string(x.size()));
}

/// Unit quaternions in q (within kQuaternionTolerance, then normalised), naming the key and the joint otherwise.
void checkQuaternions(const Model<double>& model, VectorXd& q, const std::string& where) {
  for (Index i = 0; i < model.bodies(); ++i) {
    const int offset = model.joint(i).quaternionOffset();
    if (offset < 0) continue;
    const Index at = model.qIndex(i) + offset;
    const double norm = q.segment<4>(at).norm();
    if (!(std::abs(norm - 1.0) <= kQuaternionTolerance))
      throw std::runtime_error(where + "[" + std::to_string(at) + ".." + std::to_string(at + 3) + "] (joint '" +
                               model.jointName(i) + "', quaternion x y z w): not unit length (norm " +
                               formatNumber(norm, 17) + ")");
    q.segment<4>(at) /= norm;
  }
}

// The min-jerk profile s(t) = 10 τ³ − 15 τ⁴ + 6 τ⁵ (τ = t / T) and its two derivatives; a step for T = 0.
struct Profile {
  double s, ds, dds;
};
Profile minJerk(double t, double T) {
  if (!(T > 0) || t >= T) return {1, 0, 0};
  if (t <= 0) return {0, 0, 0};
  const double u = t / T;
  return {u * u * u * (10 - 15 * u + 6 * u * u), 30 * u * u * (1 - u) * (1 - u) / T, 60 * u * (1 - u) * (1 - 2 * u) / (T * T)};
}

/// The robot's coordinates inside the capture model (the robot with the object on a floating joint): q and v
/// indices by joint name, so they hold whatever order the URDF reader gives the added joint.
struct RobotInCapture {
  std::vector<Index> q, v;  // robot index k → capture-model index
  Index object_body = -1, object_q = -1, object_v = -1;
  void toRobot(const VectorXd& qc, const VectorXd& vc, VectorXd& q_out, VectorXd& v_out) const {
    for (size_t k = 0; k < q.size(); ++k) q_out[static_cast<Index>(k)] = qc[q[k]];
    for (size_t k = 0; k < v.size(); ++k) v_out[static_cast<Index>(k)] = vc[v[k]];
  }
};

/// The controller of the scenario, with every buffer it needs (built once; the callback allocates nothing).
class Controllers {
 public:
  Controllers(const Scenario& s, const Model<double>& model, const CooperativeSystem<double>* sys, const VectorXd& q0)
      : c_(s.sim.controller), model_(model), sys_(sys), data_(model), q0_(q0), target_(q0),
        delta_(VectorXd::Zero(model.nv())), e_(VectorXd::Zero(model.nv())), qdd_(VectorXd::Zero(model.nv())),
        qref_(VectorXd::Zero(model.nq())) {
    if (c_.target) {
      checkSize(s, *c_.target, model.nq(), "controller.target", "nq");
      target_ = *c_.target;
      checkQuaternions(model, target_, s.path + ": controller.target");
    }
    if ((c_.base_kp > 0 || c_.base_kd > 0) && model.baseMode() != BaseMode::FreeFlying)
      throw std::runtime_error(s.path + ": controller.base_kp: thrusters need a free-flying base (robot.base is '" +
                               toString(model.baseMode()) + "')");
    if (c_.type == "computed_torque" && sys) {
      inverse_.emplace(*sys);
      f_int_ = VectorXd::Zero(6 * sys->grasps());
      tau_p_ = VectorXd::Zero(inverse_->np);
      qdd_des_ = VectorXd::Zero(inverse_->na);
      active_ = inverse_->reduced.partition.active();
      forwardKinematics(model, data_, q0, VectorXd::Zero(model.nv()));
      X0_ = sys->objectPlacement(data_, 0);
      phi_ = logSO3<double>(urdf::rpyToRotation(c_.rpy));
    } else if (c_.type == "computed_torque") {
      const Partition<double> partition(model);
      if (partition.np() > 0) {
        reduced_.emplace(model, partition, std::vector<Index>{});
        tau_p_ = VectorXd::Zero(reduced_->np);
        qdd_des_ = VectorXd::Zero(reduced_->na);
      }
      difference(model, q0_, target_, delta_);  // the path: q0 ⊕ s Δ
    }
  }

  /// The callback for the right-hand side (empty for type none; capture's are CaptureController's).
  sim::Controller<double> callback() {
    if (c_.type == "none" || c_.type == "capture") return {};
    return [this](double t, const VectorXd& q, const VectorXd& v, VectorXd& tau) {
      if (c_.type == "pd") pd(q, v, tau);
      else if (sys_) objectComputedTorque(t, q, v, tau);
      else jointComputedTorque(t, q, v, tau);
    };
  }

  /// The object's reference pose at t (computed_torque with an object): world → object.
  Transform<double> objectReference(double t) const {
    const Profile p = minJerk(t, c_.time);
    const Matrix3<double> R = X0_.E.transpose() * expSO3<double>(p.s * phi_);
    return Transform<double>::fromPose(R, X0_.r + p.s * c_.translation);
  }
  /// The joints' reference at t (open-chain computed_torque, pd: the target).
  VectorXd jointReference(double t) {
    if (c_.type == "pd") return target_;
    VectorXd q(model_.nq());
    integrate(model_, q0_, VectorXd(minJerk(t, c_.time).s * delta_), q);
    return q;
  }
  bool tracksObject() const { return c_.type == "computed_torque" && sys_; }
  bool tracksJoints() const { return (c_.type == "pd" || c_.type == "computed_torque") && !tracksObject(); }

 private:
  void pd(const VectorXd& q, const VectorXd& v, VectorXd& tau) {
    difference(model_, target_, q, e_);  // q ⊖ target
    const bool thrusters = model_.baseMode() == BaseMode::FreeFlying;
    for (Index k = 0; k < model_.nv(); ++k) {
      if (model_.forceLaw(k) == ForceLaw::Active) tau[k] = -c_.kp * e_[k] - c_.kd * v[k];
      else if (thrusters && k < 6) tau[k] = -c_.base_kp * e_[k] - c_.base_kd * v[k];
    }
  }

  void jointComputedTorque(double t, const VectorXd& q, const VectorXd& v, VectorXd& tau) {
    const Profile p = minJerk(t, c_.time);
    integrate(model_, q0_, VectorXd(p.s * delta_), qref_);
    difference(model_, q, qref_, e_);  // q_ref ⊖ q
    qdd_ = p.dds * delta_ + c_.kd * (p.ds * delta_ - v) + c_.kp * e_;
    if (!reduced_) {  // every DoF active: RNEA gives τ
      tau = inverseDynamics(model_, data_, q, v, qdd_);
      return;
    }
    ReducedWorkspace<double>& rw = *reduced_;
    reducedOperators(model_, data_, rw, q, v);
    detail::springDamperForces(model_, data_, q, v);
    for (Index k = 0; k < rw.np; ++k) tau_p_[k] = data_.tau_passive[rw.partition.passive()[static_cast<size_t>(k)]];
    for (Index k = 0; k < rw.na; ++k) qdd_des_[k] = qdd_[rw.partition.active()[static_cast<size_t>(k)]];
    reducedInverseDynamics(rw, qdd_des_, tau_p_);
    for (Index k = 0; k < rw.na; ++k) tau[rw.partition.active()[static_cast<size_t>(k)]] = rw.tau_a[k];
  }

  void objectComputedTorque(double t, const VectorXd& q, const VectorXd& v, VectorXd& tau) {
    forwardKinematics(model_, data_, q, v);
    const Transform<double> X = sys_->objectPlacement(data_, 0);
    const Motion<double> Vo = sys_->objectTwist(data_, 0);
    const Matrix3<double> R = X.E.transpose();
    const Profile p = minJerk(t, c_.time);
    const Matrix3<double> Rref = X0_.E.transpose() * expSO3<double>(p.s * phi_);
    const Matrix3<double> Rrel = R.transpose() * Rref;  // reference in object axes
    const Vector3<double> w = Vo.data.head<3>(), vb = Vo.data.tail<3>();
    const Vector3<double> pdot = R * vb;
    // body angular acceleration toward the reference rotation R0 Exp(s φ) (its body rate is ṡ φ)
    const Vector3<double> wdot = Rrel * (p.dds * phi_) + c_.kd * (Rrel * (p.ds * phi_) - w) + c_.kp * logSO3<double>(Rrel);
    const Vector3<double> pdd = p.dds * c_.translation + c_.kd * (p.ds * c_.translation - pdot) +
                                c_.kp * (X0_.r + p.s * c_.translation - X.r);
    Vector6<double> Vdot;
    Vdot << wdot, R.transpose() * pdd - w.cross(vb);  // d/dt of the body twist [ω; Rᵀ ṗ]
    for (Index k = 0; k < inverse_->na; ++k) qdd_des_[k] = -c_.null_kd * v[active_[static_cast<size_t>(k)]];
    cooperativeInverseDynamics(*sys_, data_, *inverse_, q, v, Motion<double>(Vdot), f_int_, tau_p_, qdd_des_);
    tau = inverse_->tau_cmd;
  }

  ScenarioController c_;
  const Model<double>& model_;
  const CooperativeSystem<double>* sys_;
  Data<double> data_;
  VectorXd q0_, target_, delta_, e_, qdd_, qref_, f_int_, tau_p_, qdd_des_;
  std::optional<CooperativeInverseWorkspace<double>> inverse_;
  std::optional<ReducedWorkspace<double>> reduced_;
  std::vector<Index> active_;
  Transform<double> X0_;
  Vector3<double> phi_ = Vector3<double>::Zero();
};

/// The capture controller (type capture; none and pd act through Controllers on the robot's DoFs) and the
/// hand–handle geometry the event and the figures need. Works on the capture model before the weld, on the robot
/// after it.
class CaptureController {
 public:
  CaptureController(const ScenarioController& c, const Model<double>& robot, const Model<double>& capture_model,
                    const RobotInCapture& map, Index hand_robot, Index hand_capture, const Transform<double>& handle)
      : c_(c), robot_(robot), cm_(capture_model), map_(map), hand_r_(hand_robot), hand_c_(hand_capture),
        handle_(handle), data_c_(capture_model), data_r_(robot),
        rw_(robot, Partition<double>(robot), std::vector<Index>{hand_robot}),
        q_(VectorXd::Zero(robot.nq())), v_(VectorXd::Zero(robot.nv())), tau_a_(VectorXd::Zero(rw_.na)) {}

  /// Before the weld: τ on the capture model's DoFs (the object's joint gets none).
  void approach(const VectorXd& qc, const VectorXd& vc, VectorXd& tau) {
    forwardKinematics(cm_, data_c_, qc, vc);
    const Transform<double> X_h = framePlacement(cm_, data_c_, hand_c_);
    const Motion<double> V_h = frameVelocity(cm_, data_c_, hand_c_, ReferenceFrame::Local);
    const Transform<double> X_d = handle_ * data_c_.X_world[map_.object_body];  // world → handle
    const Motion<double> V_d = handle_.apply(data_c_.V[map_.object_body]);
    const Transform<double> X_hd = X_d * X_h.inverse();  // hand → handle
    const Vector6<double> de = X_hd.applyInverse(V_d).data - V_h.data;  // the handle's twist less the hand's
    Vector6<double> F;  // the handle's attitude and origin seen from the hand, pulled on
    F << c_.rotation_kp * logSO3<double>(X_hd.E.transpose()) + c_.rotation_kd * de.head<3>(),
        c_.kp * X_hd.r + c_.kd * de.tail<3>();
    map_.toRobot(qc, vc, q_, v_);
    generalizedJacobians(robot_, data_r_, rw_, q_, ReferenceFrame::Local);
    tau_a_.noalias() = rw_.J.topRows<6>().transpose() * F;
    const std::vector<Index>& active = rw_.partition.active();
    for (size_t k = 0; k < active.size(); ++k)
      tau[map_.v[static_cast<size_t>(active[k])]] = tau_a_[static_cast<Index>(k)] - c_.null_kd * v_[active[k]];
  }

  /// After the weld: the robot's joints damped.
  void hold(const VectorXd& v, VectorXd& tau) const {
    for (const Index k : rw_.partition.active()) tau[k] = -c_.null_kd * v[k];
  }

  /// The hand's origin from the handle's (m), capture model at qc (normalised).
  double distance(const VectorXd& qc) {
    forwardKinematics(cm_, data_c_, qc);
    const Transform<double> X_h = framePlacement(cm_, data_c_, hand_c_);
    const Transform<double> X_d = handle_ * data_c_.X_world[map_.object_body];
    return (X_h.r - X_d.r).norm();
  }

 private:
  ScenarioController c_;
  const Model<double>& robot_;
  const Model<double>& cm_;
  const RobotInCapture& map_;
  Index hand_r_, hand_c_;
  Transform<double> handle_;
  Data<double> data_c_, data_r_;
  ReducedWorkspace<double> rw_;
  VectorXd q_, v_, tau_a_;
};

/// A right-hand side that also reports the integrator's progress (the drivers see the same interface).
template <typename Base>
class Observed : public Base {
 public:
  template <typename... A>
  explicit Observed(const std::function<void(double)>& progress, A&&... args)
      : Base(std::forward<A>(args)...), progress_(&progress) {}
  template <typename X, typename Xd>
  void operator()(double t, const Eigen::MatrixBase<X>& x, const Eigen::MatrixBase<Xd>& xdot) {
    Base::operator()(t, x, xdot);
    if (*progress_) (*progress_)(t);
  }

 private:
  const std::function<void(double)>* progress_;
};

/// The figures of a row: on the robot (with the held object's system), or on the capture model before the weld.
class Judge {
 public:
  Judge(const Model<double>& model, const CooperativeSystem<double>* sys) : model_(model), sys_(sys), data_(model) {
    if (sys) constraints_.emplace(*sys);
  }

  /// object_body: the capture model's object body (its pose and its share are the model's own).
  Figures at(const VectorXd& x, Index object_body = -1) {
    const Index nq = model_.nq(), nv = model_.nv();
    Figures f;
    VectorXd q = x.head(nq);
    const VectorXd v = x.tail(nv);
    f.quaternion_error = sim::quaternionNormError(model_, q);
    sim::normalizeQuaternions(model_, q);
    forwardKinematics(model_, data_, q, v);
    f.kinetic = kineticEnergy(model_, data_);
    f.potential = potentialEnergy(model_, data_) + springPotentialEnergy(model_, q);
    f.momentum = spatialMomentum(model_, data_).data;
    for (Index i = 0; i < model_.bodies(); ++i) {
      const Vector6<double> hi = data_.X_world[i].applyTranspose(model_.inertia(i) * data_.V[i]).data;
      f.angular_parts += hi.head<3>().norm();
      f.linear_parts += hi.tail<3>().norm();
    }
    if (object_body >= 0) {
      f.X_object = data_.X_world[object_body];
      f.constraint_error = std::numeric_limits<double>::quiet_NaN();
    }
    if (sys_) {
      f.X_object = sys_->objectPlacement(data_, 0);
      const Motion<double> Vo = sys_->objectTwist(data_, 0);
      const Vector6<double> ho = sys_->objectInertia() * Vo.data;
      f.kinetic += 0.5 * Vo.data.dot(ho);
      const Vector6<double> ho_world = f.X_object.applyTranspose(Force<double>(ho)).data;  // world, about the origin
      f.momentum += ho_world;
      f.angular_parts += ho_world.head<3>().norm();
      f.linear_parts += ho_world.tail<3>().norm();
      f.potential -= sys_->object().mass * model_.gravity().dot(f.X_object.E.transpose() * sys_->object().com + f.X_object.r);
      graspErrors(*sys_, data_, *constraints_, q, v);
      f.constraint_error = largestGraspPoseMismatch(*constraints_);
    }
    return f;
  }
  /// A frame's world placement at the last row's kinematics.
  Transform<double> frame(Index f) const { return framePlacement(model_, data_, f); }

 private:
  const Model<double>& model_;
  const CooperativeSystem<double>* sys_;
  Data<double> data_;
  std::optional<GraspConstraintWorkspace<double>> constraints_;
};

/// Whether energy is conserved: no command, no damper, nothing prescribed (then its drift is a figure of merit).
bool energyConserved(const Model<double>& model, const ScenarioController& c, bool capture) {
  if (c.type != "none" || capture) return false;  // a capture's weld is a plastic impact
  if (model.baseMode() == BaseMode::Flexible && !model.baseDamping().isZero(0.0)) return false;
  for (Index k = 0; k < model.nv(); ++k) {
    if (model.forceLaw(k) == ForceLaw::Prescribed) return false;
    if (model.forceLaw(k) == ForceLaw::SpringDamper && model.damping()[k] != 0.0 &&
        !(k < 6 && model.baseMode() == BaseMode::Flexible))
      return false;
  }
  return true;
}

/// Whether total momentum is conserved: a free-floating base in zero gravity (joint forces are internal, and so is
/// a capture's weld).
bool momentumConserved(const Model<double>& model) {
  return model.baseMode() == BaseMode::FreeFloating && model.gravity().isZero(0.0);
}

void addStatistics(sim::SimulationStatistics& a, const sim::SimulationStatistics& b) {
  a.steps += b.steps;
  a.rhs_evals += b.rhs_evals;
  a.rhs_evals_jacobian += b.rhs_evals_jacobian;
  a.jacobian_evals += b.jacobian_evals;
  a.linear_solver_setups += b.linear_solver_setups;
  a.error_test_failures += b.error_test_failures;
  a.nonlinear_iterations += b.nonlinear_iterations;
  a.nonlinear_convergence_failures += b.nonlinear_convergence_failures;
  a.recoverable_rhs_failures += b.recoverable_rhs_failures;
  a.root_evals += b.root_evals;
  a.restarts += b.restarts;
  a.projections += b.projections;
  a.controller_calls += b.controller_calls;
  a.last_step = b.last_step;
  a.last_order = b.last_order;
  a.wall_time_s += b.wall_time_s;
}

std::string g(double x) {
  std::ostringstream ss;
  ss.precision(17);
  ss << x;
  return ss.str();
}

/// The captured object as URDF: a link with the object's inertia on a floating joint from the base.
std::string objectUrdf(const RigidObject<double>& o, const std::string& base_link) {
  const Matrix3<double>& I = o.inertia;
  std::ostringstream ss;
  ss << "  <link name=\"" << kObjectLink << "\">\n    <inertial>\n      <origin xyz=\"" << g(o.com[0]) << " " << g(o.com[1])
     << " " << g(o.com[2]) << "\" rpy=\"0 0 0\"/>\n      <mass value=\"" << g(o.mass) << "\"/>\n      <inertia ixx=\""
     << g(I(0, 0)) << "\" ixy=\"" << g(I(0, 1)) << "\" ixz=\"" << g(I(0, 2)) << "\" iyy=\"" << g(I(1, 1)) << "\" iyz=\""
     << g(I(1, 2)) << "\" izz=\"" << g(I(2, 2)) << "\"/>\n    </inertial>\n  </link>\n  <joint name=\"" << kObjectJoint
     << "\" type=\"floating\">\n    <parent link=\"" << base_link << "\"/>\n    <child link=\"" << kObjectLink
     << "\"/>\n  </joint>\n";
  return ss.str();
}

}  // namespace

// ---- the case ---------------------------------------------------------------------------------------------------

struct SimulationCase::Impl {
  Scenario s;
  LoadedModel loaded;
  std::optional<CooperativeSystem<double>> sys;  // a held object
  VectorXd q0, v0;
  sim::SimulationOptions opt;
  std::string method;
  double duration = 0, output_step = 0;
  std::vector<double> outputs;
  std::unique_ptr<Controllers> controllers;

  // a capture
  std::optional<LoadedModel> capture_model;
  RobotInCapture map;
  Index hand_robot = -1, hand_capture = -1;
  std::unique_ptr<CaptureController> capture_controller;
  VectorXd qc0, vc0;  // the capture model's initial state

  // the benchmarks' right-hand sides (made on first use)
  std::unique_ptr<sim::OpenChainRhs<double>> open_rhs, open_rhs_bare;
  std::unique_ptr<sim::ClosedChainRhs<double>> closed_rhs, closed_rhs_bare;
  sim::Controller<double> bench_controller;
  VectorXd bench_q, bench_v;
  bool bench_made = false;

  const Model<double>& model() const { return loaded.model; }
  const Model<double>& firstModel() const { return capture_model ? capture_model->model : loaded.model; }

  sim::Controller<double> approachCallback() {
    if (s.sim.controller.type != "capture") return {};  // none (the scenario reader allows no other)
    return [this](double, const VectorXd& q, const VectorXd& v, VectorXd& tau) {
      capture_controller->approach(q, v, tau);
    };
  }
  sim::Controller<double> holdCallback() {
    if (s.sim.controller.type != "capture") return {};
    return [this](double, const VectorXd&, const VectorXd& v, VectorXd& tau) { capture_controller->hold(v, tau); };
  }
  sim::Controller<double> firstCallback() { return capture_model ? approachCallback() : controllers->callback(); }

  void buildCapture(const std::function<void(const std::string&)>& warn);
  void initialState(const SimSettings& settings, const std::function<void(const std::string&)>& warn);
  SimRun runCapture(const std::function<void(double)>& progress, bool judge);
};

void SimulationCase::Impl::initialState(const SimSettings& settings, const std::function<void(const std::string&)>& warn) {
  const Model<double>& m = model();
  q0 = neutral(m);
  v0 = VectorXd::Zero(m.nv());
  if (settings.state_file) {
    const State st = readState(*settings.state_file, m);
    q0 = st.q;
    v0 = st.v;
  } else {
    if (s.sim.q) {
      checkSize(s, *s.sim.q, m.nq(), "initial.q", "nq");
      q0 = *s.sim.q;
      checkQuaternions(m, q0, s.path + ": initial.q");
    }
    if (s.sim.v) {
      checkSize(s, *s.sim.v, m.nv(), "initial.v", "nv");
      v0 = *s.sim.v;
    }
  }
  if (!sys) return;
  Data<double> data(m);
  GraspConstraintWorkspace<double> cw(*sys);
  graspErrors(*sys, data, cw, q0, v0);
  const double before = largestGraspPoseMismatch(cw);
  if (before > 1e-9) {
    const GraspProjectionResult<double> r = projectConfiguration(*sys, data, cw, q0);
    warn("the initial q does not close the grasps (largest pose mismatch " + formatNumber(before, 3) +
         " m or rad); projected onto them: " + formatNumber(r.error, 3) + " after " + std::to_string(r.iterations) +
         " Gauss-Newton steps");
    if (!r.converged)
      throw std::runtime_error(s.path + ": initial.q: the projection onto the grasp constraints did not converge (error " +
                               formatNumber(r.error, 3) + ")");
  }
  const VectorXd v_given = v0;
  projectVelocity(*sys, data, cw, q0, v0);
  if ((v0 - v_given).lpNorm<Eigen::Infinity>() > 1e-9)
    warn("the initial v breaks the grasp constraints; projected onto them (changed by " +
         formatNumber((v0 - v_given).lpNorm<Eigen::Infinity>(), 3) + ")");
}

void SimulationCase::Impl::buildCapture(const std::function<void(const std::string&)>&) {
  const Model<double>& m = model();
  const ScenarioCapture& c = *s.capture;
  if (!m.hasFrame(c.frame)) {
    std::vector<std::string> all;
    for (Index f = 0; f < m.frames(); ++f) all.push_back(m.frame(f).name);
    const std::string guess = closestName(c.frame, all);
    throw std::runtime_error(s.path + ": capture.frame: the robot has no frame '" + c.frame + "'" +
                             (guess.empty() ? "" : " (did you mean '" + guess + "'?)"));
  }
  for (Index i = 0; i < m.bodies(); ++i)
    if (m.bodyName(i) == kObjectLink || m.jointName(i) == kObjectJoint)
      throw std::runtime_error(s.path + ": the robot has a link or joint named '" + m.bodyName(i) +
                               "', the name a captured object takes");
  if (m.joint(0).type != JointType::Free)
    throw std::runtime_error(s.path + ": capture: the robot's base is '" + std::string(toString(m.baseMode())) +
                             "'; a capture needs a free-floating or free-flying base (the object's floating joint "
                             "hangs from it)");
  capture_model.emplace(loadScenarioRobot(s, InertiaPolicy::Keep, objectUrdf(s.object, m.bodyName(0)),
                                          {urdf::PassiveJoint{kObjectJoint, ForceLaw::Free}}));
  const Model<double>& cm = capture_model->model;
  // the robot's coordinates in the capture model, joint by joint
  map.q.assign(static_cast<size_t>(m.nq()), -1);
  map.v.assign(static_cast<size_t>(m.nv()), -1);
  for (Index i = 0; i < m.bodies(); ++i) {
    const Index j = cm.bodyId(m.bodyName(i));
    for (int k = 0; k < m.joint(i).nq; ++k) map.q[static_cast<size_t>(m.qIndex(i) + k)] = cm.qIndex(j) + k;
    for (int k = 0; k < m.joint(i).nv; ++k) map.v[static_cast<size_t>(m.vIndex(i) + k)] = cm.vIndex(j) + k;
  }
  map.object_body = cm.bodyId(kObjectLink);
  map.object_q = cm.qIndex(map.object_body);
  map.object_v = cm.vIndex(map.object_body);
  hand_robot = m.frameId(c.frame);
  hand_capture = cm.frameId(c.frame);

  // the object's state relative to the base: its floating joint's q (position, quaternion x y z w) and v (the
  // object's twist less the base's, object coordinates)
  qc0 = VectorXd::Zero(cm.nq());
  vc0 = VectorXd::Zero(cm.nv());
  for (size_t k = 0; k < map.q.size(); ++k) qc0[map.q[k]] = q0[static_cast<Index>(k)];
  for (size_t k = 0; k < map.v.size(); ++k) vc0[map.v[k]] = v0[static_cast<Index>(k)];
  Data<double> data(m);
  forwardKinematics(m, data, q0, v0);
  const Transform<double> X_bo = s.sim.object_pose * data.X_world[0].inverse();  // base → object
  const Eigen::Quaterniond quat(X_bo.E.transpose());
  qc0.segment<3>(map.object_q) = X_bo.r;
  qc0.segment<4>(map.object_q + 3) << quat.x(), quat.y(), quat.z(), quat.w();
  vc0.segment<6>(map.object_v) = s.sim.object_twist - X_bo.apply(data.V[0]).data;
  capture_controller = std::make_unique<CaptureController>(s.sim.controller, m, cm, map, hand_robot, hand_capture,
                                                           s.capture->handle);
}

SimulationCase::SimulationCase(const Scenario& scenario, const SimSettings& a,
                               const std::function<void(const std::string&)>& warn)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.s = scenario;
  d.loaded = loadScenarioRobot(d.s);
  const Model<double>& model = d.loaded.model;
  if (d.s.closed()) {
    try {
      d.sys.emplace(model, d.s.object, scenarioGrasps(d.s, model));
    } catch (const ModelError& e) {
      std::string msg = errorMessage(e);
      const std::string prefix = "cooperative system: ";
      if (msg.compare(0, prefix.size(), prefix) == 0) msg.erase(0, prefix.size());
      throw std::runtime_error(d.s.path + ": " + msg);
    }
  }
  d.initialState(a, warn);

  sim::SimulationOptions& opt = d.opt;
  const ScenarioIntegrator& in = d.s.sim.integrator;
  d.method = a.method ? *a.method : in.method.value_or("adams");
  opt.method = d.method == "bdf" ? sim::Method::Bdf : d.method == "rk4" ? sim::Method::Rk4 : sim::Method::Adams;
  opt.rtol = a.rtol ? *a.rtol : in.rtol.value_or(1e-8);
  opt.atol = a.atol ? *a.atol : in.atol.value_or(1e-10);
  opt.max_step = a.max_step ? *a.max_step : in.max_step.value_or(0.0);
  opt.rk4_step = a.step ? *a.step : in.step.value_or(1e-3);
  if (in.max_steps) opt.max_steps = *in.max_steps;
  opt.project = a.project || in.project.value_or(false);
  opt.controller_period = d.s.sim.controller.period;
  d.duration = a.duration ? *a.duration : d.s.sim.duration.value_or(10.0);
  d.output_step = std::min(d.duration, a.output_step ? *a.output_step : d.s.sim.output_step.value_or(0.01));
  d.outputs = sim::outputGrid(0.0, d.duration, d.output_step);

  d.controllers = std::make_unique<Controllers>(d.s, model, d.sys ? &*d.sys : nullptr, d.q0);
  if (d.s.capturing()) {
    if (opt.method == sim::Method::Rk4)
      throw std::runtime_error(d.s.path + ": integrator.method: a capture finds the moment the hand closes by CVODE's "
                               "root finding; rk4 has none (use adams or bdf)");
    d.buildCapture(warn);
  }
}

SimulationCase::~SimulationCase() = default;

const Model<double>& SimulationCase::model() const { return impl_->model(); }
const CooperativeSystem<double>* SimulationCase::system() const { return impl_->sys ? &*impl_->sys : nullptr; }
bool SimulationCase::hasObject() const { return impl_->s.closed() || impl_->s.capturing(); }
bool SimulationCase::capturing() const { return impl_->s.capturing(); }
const sim::SimulationOptions& SimulationCase::options() const { return impl_->opt; }
const std::string& SimulationCase::method() const { return impl_->method; }
double SimulationCase::duration() const { return impl_->duration; }
const std::vector<double>& SimulationCase::outputs() const { return impl_->outputs; }
const std::string& SimulationCase::controllerType() const { return impl_->s.sim.controller.type; }
const std::vector<std::string>& SimulationCase::loadWarnings() const { return impl_->loaded.report.warnings; }

namespace {

// The run's rows from a driver's result (or a failure's partial one, ending at the last good state).
void takeRows(SimRun& run, sim::SimulationResult<double>&& r, bool skip_first) {
  for (size_t k = skip_first ? 1 : 0; k < r.t.size(); ++k) {
    run.t.push_back(r.t[k]);
    run.x.push_back(std::move(r.x[k]));
  }
  addStatistics(run.stats, r.stats);
}

template <typename Rhs>
void runPhase(SimRun& run, Rhs& rhs, const VectorXd& x0, double t0, const std::vector<double>& outputs,
              const sim::SimulationOptions& opt, const sim::EventFunctions* events, bool skip_first,
              sim::SimulationResult<double>* kept = nullptr) {
  try {
    sim::SimulationResult<double> r = sim::simulate(rhs, x0, t0, outputs, opt, events);
    if (kept) *kept = r;
    takeRows(run, std::move(r), skip_first);
  } catch (const sim::SimulationError& e) {
    sim::SimulationResult<double> r = e.partialResult();
    if (r.t.empty() || e.time() > r.t.back()) {  // the last good state, after the last output reached
      r.t.push_back(e.time());
      r.x.push_back(e.lastGoodState());
    }
    takeRows(run, std::move(r), skip_first);
    run.failure.emplace(e);
  }
}

}  // namespace

SimRun SimulationCase::run(const std::function<void(double)>& progress, bool judge) {
  Impl& d = *impl_;
  if (d.capture_model) return d.runCapture(progress, judge);
  SimRun run;
  const Model<double>& model = d.model();
  const VectorXd x0 = sim::makeState(model, d.q0, d.v0);
  if (d.sys) {
    Observed<sim::ClosedChainRhs<double>> rhs(progress, *d.sys, d.controllers->callback(), d.s.sim.baumgarte_kp,
                                              d.s.sim.baumgarte_kd);
    rhs.workspace().settings.on_singular = SingularGrasp::Throw;  // a singular chain ends the run, named
    rhs.setSampled(d.opt.controller_period > 0);
    runPhase(run, rhs, x0, 0.0, d.outputs, d.opt, nullptr, false);
  } else {
    Observed<sim::OpenChainRhs<double>> rhs(progress, model, d.controllers->callback());
    rhs.setSampled(d.opt.controller_period > 0);
    runPhase(run, rhs, x0, 0.0, d.outputs, d.opt, nullptr, false);
  }
  if (judge) {
    Judge judge_(model, d.sys ? &*d.sys : nullptr);
    for (const VectorXd& x : run.x) run.figures.push_back(judge_.at(x));
  }
  return run;
}

SimRun SimulationCase::Impl::runCapture(const std::function<void(double)>& progress, bool judge) {
  const Model<double>& m = model();
  const Model<double>& cm = capture_model->model;
  SimRun run;
  // ---- before the weld: the capture model as an open chain, the hand–handle distance watched
  Observed<sim::OpenChainRhs<double>> rhs1(progress, cm, approachCallback());
  rhs1.setSampled(opt.controller_period > 0);
  VectorXd qn(cm.nq());
  sim::EventFunctions events;
  events.count = 1;
  events.direction = {-1};
  events.terminal = true;
  events.g = [&](double, const Eigen::Ref<const VectorXd>& x, Eigen::Ref<VectorXd> gout) {
    qn = x.head(cm.nq());
    sim::normalizeQuaternions(cm, qn);
    gout[0] = capture_controller->distance(qn) - s.capture->distance;
  };
  const VectorXd x1 = sim::makeState(cm, qc0, vc0);
  sim::SimulationResult<double> r1;
  SimRun phase1;
  runPhase(phase1, rhs1, x1, 0.0, outputs, opt, &events, false, &r1);
  const bool welded = !phase1.failure && r1.stopped_by_event;
  // the rows on the robot's coordinates, judged on the capture model (the object a body of it); the weld's own
  // instant is not an output time: its row goes
  const size_t rows1 = phase1.t.size() - (welded ? 1 : 0);
  Judge judge1(cm, nullptr);
  VectorXd qr(m.nq()), vr(m.nv());
  for (size_t k = 0; k < rows1; ++k) {
    const VectorXd& xc = phase1.x[k];
    map.toRobot(xc.head(cm.nq()), xc.tail(cm.nv()), qr, vr);
    run.t.push_back(phase1.t[k]);
    run.x.push_back(sim::makeState(m, qr, vr));
    if (judge) {
      Figures f = judge1.at(xc, map.object_body);
      f.capture_distance = (judge1.frame(hand_capture).r - (s.capture->handle * f.X_object).r).norm();
      run.figures.push_back(f);
    }
  }
  run.stats = phase1.stats;
  run.failure = phase1.failure;
  if (!welded) return run;  // failed, or the hand never closed

  // ---- the weld: a plastic impact at the hand's pose of that instant
  const double tc = phase1.t.back();
  VectorXd qc = phase1.x.back().head(cm.nq()), vc = phase1.x.back().tail(cm.nv());
  sim::normalizeQuaternions(cm, qc);
  Data<double> dc(cm);
  const Figures f_before = judge1.at(sim::makeState(cm, qc, vc), map.object_body);
  CaptureRecord rec;
  rec.t = tc;
  rec.distance = capture_controller->distance(qc);
  WeldImpactWorkspace<double> iw(cm);
  weldImpact(cm, dc, iw, qc, vc, hand_capture, cm.frameId(kObjectLink));
  forwardKinematics(cm, dc, qc, vc);
  const Transform<double> X_wh = framePlacement(cm, dc, hand_capture);
  const Transform<double> X_wo = dc.X_world[map.object_body];
  const Motion<double> Vo_free = dc.V[map.object_body];
  sys.emplace(m, s.object, std::vector<Grasp<double>>{Grasp<double>{hand_robot, X_wo * X_wh.inverse()}});
  map.toRobot(qc, vc, qr, vr);
  Data<double> dr(m);
  forwardKinematics(m, dr, qr, vr);
  rec.twist_mismatch = (sys->objectTwist(dr, 0).data - Vo_free.data).lpNorm<Eigen::Infinity>();
  Judge judge2(m, &*sys);
  const Figures f_after = judge2.at(sim::makeState(m, qr, vr));
  rec.energy_lost = f_before.kinetic - f_after.kinetic;
  const Vector6<double> dh = f_after.momentum - f_before.momentum;
  rec.momentum_jump = std::max(dh.head<3>().norm() / std::max(f_before.angular_parts, 1e-300),
                               dh.tail<3>().norm() / std::max(f_before.linear_parts, 1e-300));
  run.capture = rec;

  // ---- after it: the robot holding the object
  std::vector<double> rest;
  for (const double t : outputs)
    if (t > tc) rest.push_back(t);
  if (rest.empty()) return run;
  Observed<sim::ClosedChainRhs<double>> rhs2(progress, *sys, holdCallback(), s.sim.baumgarte_kp, s.sim.baumgarte_kd);
  rhs2.workspace().settings.on_singular = SingularGrasp::Throw;
  rhs2.setSampled(opt.controller_period > 0);
  SimRun phase2;
  runPhase(phase2, rhs2, sim::makeState(m, qr, vr), tc, rest, opt, nullptr, true);
  for (size_t k = 0; k < phase2.t.size(); ++k) {
    run.t.push_back(phase2.t[k]);
    run.x.push_back(phase2.x[k]);
    if (judge) {
      Figures f = judge2.at(phase2.x[k]);
      const Transform<double> X_d = s.capture->handle * f.X_object;
      f.capture_distance = (judge2.frame(hand_robot).r - X_d.r).norm();
      run.figures.push_back(f);
    }
  }
  addStatistics(run.stats, phase2.stats);
  run.failure = phase2.failure;
  return run;
}

Drifts SimulationCase::drifts(const SimRun& run) const {
  const Impl& d = *impl_;
  Drifts r;
  // relative to the size of what drifts: total momentum against the largest sum of the bodies' own momenta
  // (angular and linear apart, their units differ), energy against its largest term, over the run (a run that
  // starts at rest, total momentum zero, still has a scale)
  double ang_scale = 0, lin_scale = 0, e_scale = 0;
  for (const Figures& f : run.figures) {
    r.quaternion = std::max(r.quaternion, f.quaternion_error);
    if (!std::isnan(f.constraint_error)) r.constraint = std::max(r.constraint, f.constraint_error);
    e_scale = std::max({e_scale, std::abs(f.kinetic), std::abs(f.potential)});
    ang_scale = std::max(ang_scale, f.angular_parts);
    lin_scale = std::max(lin_scale, f.linear_parts);
  }
  if (!run.figures.empty()) {
    const Figures& f0 = run.figures.front();
    for (const Figures& f : run.figures) {
      const Vector6<double> dh = f.momentum - f0.momentum;
      if (ang_scale > 0) r.momentum = std::max(r.momentum, dh.head<3>().norm() / ang_scale);
      if (lin_scale > 0) r.momentum = std::max(r.momentum, dh.tail<3>().norm() / lin_scale);
      if (e_scale > 0)
        r.energy = std::max(r.energy, std::abs((f.kinetic + f.potential) - (f0.kinetic + f0.potential)) / e_scale);
    }
  }
  r.momentum_conserved = momentumConserved(d.model());
  r.energy_conserved = energyConserved(d.model(), d.s.sim.controller, d.s.capturing());
  return r;
}

Tracking SimulationCase::tracking(const SimRun& run) {
  Impl& d = *impl_;
  Tracking tr;
  if (run.t.empty()) return tr;
  const double reached = run.reached();
  if (d.controllers->tracksObject() && !run.figures.empty()) {
    const Transform<double> Xr = d.controllers->objectReference(reached);
    const Transform<double>& X = run.figures.back().X_object;
    tr.object_position = (X.r - Xr.r).norm();
    tr.object_rotation = logSO3<double>(X.E * Xr.E.transpose()).norm();
  } else if (d.controllers->tracksJoints()) {
    const Model<double>& model = d.model();
    VectorXd e(model.nv()), qf = run.x.back().head(model.nq());
    sim::normalizeQuaternions(model, qf);
    difference(model, d.controllers->jointReference(reached), qf, e);
    double m = 0;
    for (Index k = 0; k < model.nv(); ++k)
      if (model.forceLaw(k) == ForceLaw::Active) m = std::max(m, std::abs(e[k]));
    tr.joint = m;
  }
  return tr;
}

VectorXd SimulationCase::initialState() const {
  const Impl& d = *impl_;
  return d.capture_model ? sim::makeState(d.capture_model->model, d.qc0, d.vc0) : sim::makeState(d.model(), d.q0, d.v0);
}

void SimulationCase::evaluate(double t, const VectorXd& x, VectorXd& xdot) {
  Impl& d = *impl_;
  if (d.sys && !d.capture_model) {
    if (!d.closed_rhs)
      d.closed_rhs = std::make_unique<sim::ClosedChainRhs<double>>(*d.sys, d.controllers->callback(), d.s.sim.baumgarte_kp,
                                                                   d.s.sim.baumgarte_kd);
    (*d.closed_rhs)(t, x, xdot);
    return;
  }
  if (!d.open_rhs) d.open_rhs = std::make_unique<sim::OpenChainRhs<double>>(d.firstModel(), d.firstCallback());
  (*d.open_rhs)(t, x, xdot);
}

void SimulationCase::evaluateUncontrolled(double t, const VectorXd& x, VectorXd& xdot) {
  Impl& d = *impl_;
  if (d.sys && !d.capture_model) {
    if (!d.closed_rhs_bare)
      d.closed_rhs_bare = std::make_unique<sim::ClosedChainRhs<double>>(*d.sys, sim::Controller<double>{},
                                                                        d.s.sim.baumgarte_kp, d.s.sim.baumgarte_kd);
    (*d.closed_rhs_bare)(t, x, xdot);
    return;
  }
  if (!d.open_rhs_bare) d.open_rhs_bare = std::make_unique<sim::OpenChainRhs<double>>(d.firstModel());
  (*d.open_rhs_bare)(t, x, xdot);
}

void SimulationCase::command(double t, const VectorXd& x, VectorXd& tau) {
  Impl& d = *impl_;
  const Model<double>& m = d.firstModel();
  if (!d.bench_made) {
    d.bench_controller = d.firstCallback();
    d.bench_q = VectorXd::Zero(m.nq());
    d.bench_v = VectorXd::Zero(m.nv());
    d.bench_made = true;
  }
  d.bench_q = x.head(m.nq());
  sim::normalizeQuaternions(m, d.bench_q);
  d.bench_v = x.tail(m.nv());
  if (tau.size() != m.nv()) tau.resize(m.nv());
  tau.setZero();
  if (d.bench_controller) d.bench_controller(t, d.bench_q, d.bench_v, tau);
}

}  // namespace unidyn::cli
