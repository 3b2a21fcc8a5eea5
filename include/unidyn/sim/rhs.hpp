#pragma once
/// Right-hand sides ẋ = f(t, x) of the simulation state x = [q; v] (sim/state.hpp), for an open-chain system
/// (forwardDynamics: the model's passive force laws + ABA) and for a robot rigidly holding an object
/// (closedChainForwardDynamics, the paper's Table I with Baumgarte stabilisation). Each object owns its Data and
/// workspaces, made once; an evaluation does not allocate (beyond what the user's callbacks do).
///
/// Commands come from a controller callback τ_cmd(t, q, v) (nv: the active DoFs' commands and the prescribed
/// forces, e.g. a free-flying base's thrust fb, as forwardDynamics takes them), either
///   - continuous: called at every evaluation (the default), or
///   - sampled: called by the integrator at the controller's sample instants through sample(t, x) and held
///     (zero-order hold) between them; setSampled(true) selects it. A ZOH command makes f discontinuous at the
///     samples, so the drivers stop there (CVodeSetStopTime) and restart.
/// The callbacks see the normalised q and v as plain vectors (copies: the state's q is not unit). τ is zeroed
/// before each controller call, so a controller may write only the DoFs it drives.
///
/// The interface the drivers (sim/rk4.hpp, sim/cvode.hpp) use: Scalar, size(), model(), operator()(t, x, ẋ),
/// sample(t, x), setSampled(bool), sampled(), controllerCalls().

#include <functional>
#include <vector>

#include "unidyn/algorithm/dynamics.hpp"
#include "unidyn/cooperative/constraints.hpp"
#include "unidyn/cooperative/forward_dynamics.hpp"
#include "unidyn/sim/state.hpp"

namespace unidyn::sim {

/// τ_cmd (nv, zeroed before the call) at time t and state (q normalised, v).
template <typename S>
using Controller = std::function<void(S t, const VectorX<S>& q, const VectorX<S>& v, VectorX<S>& tau_cmd)>;

/// External wrenches on the bodies (one per body, body coordinates, as aba; zeroed before the call), evaluated at
/// every evaluation: they model the environment, not a sampled controller.
template <typename S>
using ExternalWrenches =
    std::function<void(S t, const VectorX<S>& q, const VectorX<S>& v, std::vector<Force<S>>& fext)>;

namespace detail {

// The part every right-hand side shares, as its base: the normalised q, v, the command (continuous or held), the
// count of controller calls, and the drivers' interface to them (public); the derived classes' evaluations read
// the protected part.
template <typename S>
class CommandStage {
 public:
  /// Sample the controller at (t, x) and hold its command (sampled mode; the drivers call it at each sample).
  template <typename X>
  void sample(S t, const Eigen::MatrixBase<X>& x) {
    loadState(x);
    command(t);
  }
  void setSampled(bool on) { sampled_ = on; }
  bool sampled() const { return sampled_; }
  long controllerCalls() const { return calls_; }
  void resetControllerCalls() { calls_ = 0; }
  /// The command used by the last evaluation (or held since the last sample).
  const VectorX<S>& command() const { return tau_; }

 protected:
  CommandStage(const Model<S>& model, Controller<S> controller)
      : stage_model_(&model),
        controller_(std::move(controller)),
        q_(VectorX<S>::Zero(model.nq())),
        v_(VectorX<S>::Zero(model.nv())),
        tau_(VectorX<S>::Zero(model.nv())) {}

  // q_ ← normalised q of x, v_ ← v of x, and the command at (t, x) unless it is held.
  template <typename X>
  void load(S t, const Eigen::MatrixBase<X>& x) {
    loadState(x);
    if (!sampled_) command(t);
  }
  const VectorX<S>& q() const { return q_; }
  const VectorX<S>& v() const { return v_; }
  const VectorX<S>& tau() const { return tau_; }

 private:
  template <typename X>
  void loadState(const Eigen::MatrixBase<X>& x) {
    q_ = x.head(stage_model_->nq());
    v_ = x.tail(stage_model_->nv());
    normalizeQuaternions(*stage_model_, q_);  // a zero quaternion gives NaN, which the drivers catch
  }
  void command(S t) {
    tau_.setZero();
    if (controller_) {
      controller_(t, q_, v_, tau_);
      ++calls_;
    }
  }
  const Model<S>* stage_model_;
  Controller<S> controller_;
  VectorX<S> q_, v_, tau_;
  bool sampled_ = false;
  long calls_ = 0;
};

}  // namespace detail

/// ẋ of an open-chain system: [q̇ from v; forwardDynamics(q, v, τ_cmd, fext)].
template <typename S>
class OpenChainRhs : public detail::CommandStage<S> {
 public:
  using Scalar = S;

  /// model must outlive the object.
  explicit OpenChainRhs(const Model<S>& model, Controller<S> controller = {}, ExternalWrenches<S> wrenches = {})
      : detail::CommandStage<S>(model, std::move(controller)),
        model_(&model),
        data_(model),
        wrenches_(std::move(wrenches)),
        fext_(static_cast<size_t>(model.bodies()), Force<S>::Zero()) {}

  Index size() const { return stateSize(*model_); }
  const Model<S>& model() const { return *model_; }
  Data<S>& data() { return data_; }

  /// x onto its manifold in place (CVODE's projection, SimulationOptions::project): unit quaternions. False if a
  /// quaternion is zero.
  bool project(VectorX<S>& x) const {
    normalizeQuaternions(*model_, x.head(model_->nq()));
    return x.allFinite();
  }

  /// xdot (size()) = f(t, x).
  template <typename X, typename Xd>
  void operator()(S t, const Eigen::MatrixBase<X>& x, const Eigen::MatrixBase<Xd>& xdot_) {
    auto& xdot = const_cast<Eigen::MatrixBase<Xd>&>(xdot_);
    const Index nq = model_->nq(), nv = model_->nv();
    this->load(t, x);
    const std::vector<Force<S>>* fext = nullptr;
    if (wrenches_) {
      for (auto& f : fext_) f = Force<S>::Zero();
      wrenches_(t, this->q(), this->v(), fext_);
      fext = &fext_;
    }
    configurationRate(*model_, x.head(nq), this->v(), xdot.head(nq));
    xdot.tail(nv) = forwardDynamics(*model_, data_, this->q(), this->v(), this->tau(), fext);
  }

 private:
  const Model<S>* model_;
  Data<S> data_;
  ExternalWrenches<S> wrenches_;
  std::vector<Force<S>> fext_;
};

/// ẋ of a robot rigidly holding an object: [q̇ from v; closedChainForwardDynamics(q, v, τ_cmd)] with the
/// Baumgarte gains kp (1/s²), kd (1/s) on the grasp errors (cooperative/workspace.hpp). The object is no state of
/// its own: grasp 0 carries it. closedChainForwardDynamics takes no external wrenches on the robot's bodies.
template <typename S>
class ClosedChainRhs : public detail::CommandStage<S> {
 public:
  using Scalar = S;

  /// system (and its robot Model) must outlive the object.
  ClosedChainRhs(const CooperativeSystem<S>& system, Controller<S> controller = {}, S kp = S(0), S kd = S(0))
      : detail::CommandStage<S>(system.robot(), std::move(controller)),
        sys_(&system),
        data_(system.robot()),
        ws_(system),
        project_data_(system.robot()),
        project_ws_(system) {
    ws_.settings.kp = kp;
    ws_.settings.kd = kd;
  }

  Index size() const { return stateSize(sys_->robot()); }
  const Model<S>& model() const { return sys_->robot(); }
  const CooperativeSystem<S>& system() const { return *sys_; }
  Data<S>& data() { return data_; }
  /// The closed-chain results of the last evaluation (fe, V̇o, the singular flag, the grasp errors) and its
  /// settings (Baumgarte gains, singular policy).
  ClosedChainWorkspace<S>& workspace() { return ws_; }

  /// x onto the constraint manifold in place (CVODE's projection, SimulationOptions::project): unit quaternions,
  /// then q onto the grasp constraints (projectConfiguration: Gauss–Newton) and v onto their velocity constraints
  /// (projectVelocity). False if the configuration's projection does not converge (CVODE then retries the step).
  bool project(VectorX<S>& x) {
    const Model<S>& model = sys_->robot();
    auto q = x.head(model.nq());
    normalizeQuaternions(model, q);
    VectorX<S>& qp = project_q_;
    qp = q;
    if (!projectConfiguration(*sys_, project_data_, project_ws_, qp).converged) return false;
    q = qp;
    project_v_ = x.tail(model.nv());
    projectVelocity(*sys_, project_data_, project_ws_, qp, project_v_);
    x.tail(model.nv()) = project_v_;
    return x.allFinite();
  }
  /// The projection's workspace (its settings: tolerance, iterations).
  GraspConstraintWorkspace<S>& projectionWorkspace() { return project_ws_; }

  template <typename X, typename Xd>
  void operator()(S t, const Eigen::MatrixBase<X>& x, const Eigen::MatrixBase<Xd>& xdot_) {
    auto& xdot = const_cast<Eigen::MatrixBase<Xd>&>(xdot_);
    const Model<S>& model = sys_->robot();
    const Index nq = model.nq(), nv = model.nv();
    this->load(t, x);
    configurationRate(model, x.head(nq), this->v(), xdot.head(nq));
    xdot.tail(nv) = closedChainForwardDynamics(*sys_, data_, ws_, this->q(), this->v(), this->tau());
  }

 private:
  const CooperativeSystem<S>* sys_;
  Data<S> data_;
  ClosedChainWorkspace<S> ws_;
  Data<S> project_data_;
  GraspConstraintWorkspace<S> project_ws_;
  VectorX<S> project_q_, project_v_;
};

}  // namespace unidyn::sim
