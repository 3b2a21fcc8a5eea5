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

// The part every right-hand side shares: the normalised q, v, the command (continuous or held) and the count of
// controller calls.
template <typename S>
class CommandStage {
 public:
  CommandStage(const Model<S>& model, Controller<S> controller)
      : model_(&model),
        controller_(std::move(controller)),
        q_(VectorX<S>::Zero(model.nq())),
        v_(VectorX<S>::Zero(model.nv())),
        tau_(VectorX<S>::Zero(model.nv())) {}

  // q_ ← normalised q of x, v_ ← v of x, and the command at (t, x) unless it is held.
  template <typename X>
  void load(S t, const Eigen::MatrixBase<X>& x) {
    q_ = x.head(model_->nq());
    v_ = x.tail(model_->nv());
    normalizeQuaternions(*model_, q_);  // a zero quaternion gives NaN, which the drivers catch
    if (!sampled_) command(t);
  }
  template <typename X>
  void sample(S t, const Eigen::MatrixBase<X>& x) {
    q_ = x.head(model_->nq());
    v_ = x.tail(model_->nv());
    normalizeQuaternions(*model_, q_);
    command(t);
  }
  void setSampled(bool on) { sampled_ = on; }
  bool sampled() const { return sampled_; }
  long controllerCalls() const { return calls_; }
  void resetControllerCalls() { calls_ = 0; }
  const VectorX<S>& q() const { return q_; }
  const VectorX<S>& v() const { return v_; }
  const VectorX<S>& tau() const { return tau_; }

 private:
  void command(S t) {
    tau_.setZero();
    if (controller_) {
      controller_(t, q_, v_, tau_);
      ++calls_;
    }
  }
  const Model<S>* model_;
  Controller<S> controller_;
  VectorX<S> q_, v_, tau_;
  bool sampled_ = false;
  long calls_ = 0;
};

}  // namespace detail

/// ẋ of an open-chain system: [q̇ from v; forwardDynamics(q, v, τ_cmd, fext)].
template <typename S>
class OpenChainRhs {
 public:
  using Scalar = S;

  /// model must outlive the object.
  explicit OpenChainRhs(const Model<S>& model, Controller<S> controller = {}, ExternalWrenches<S> wrenches = {})
      : model_(&model),
        data_(model),
        stage_(model, std::move(controller)),
        wrenches_(std::move(wrenches)),
        fext_(static_cast<size_t>(model.bodies()), Force<S>::Zero()) {}

  Index size() const { return stateSize(*model_); }
  const Model<S>& model() const { return *model_; }
  Data<S>& data() { return data_; }

  /// xdot (size()) = f(t, x).
  template <typename X, typename Xd>
  void operator()(S t, const Eigen::MatrixBase<X>& x, const Eigen::MatrixBase<Xd>& xdot_) {
    auto& xdot = const_cast<Eigen::MatrixBase<Xd>&>(xdot_);
    const Index nq = model_->nq(), nv = model_->nv();
    stage_.load(t, x);
    const std::vector<Force<S>>* fext = nullptr;
    if (wrenches_) {
      for (auto& f : fext_) f = Force<S>::Zero();
      wrenches_(t, stage_.q(), stage_.v(), fext_);
      fext = &fext_;
    }
    configurationRate(*model_, x.head(nq), stage_.v(), xdot.head(nq));
    xdot.tail(nv) = forwardDynamics(*model_, data_, stage_.q(), stage_.v(), stage_.tau(), fext);
  }

  template <typename X>
  void sample(S t, const Eigen::MatrixBase<X>& x) { stage_.sample(t, x); }
  void setSampled(bool on) { stage_.setSampled(on); }
  bool sampled() const { return stage_.sampled(); }
  long controllerCalls() const { return stage_.controllerCalls(); }
  void resetControllerCalls() { stage_.resetControllerCalls(); }
  /// The command used by the last evaluation (or held since the last sample).
  const VectorX<S>& command() const { return stage_.tau(); }

 private:
  const Model<S>* model_;
  Data<S> data_;
  detail::CommandStage<S> stage_;
  ExternalWrenches<S> wrenches_;
  std::vector<Force<S>> fext_;
};

/// ẋ of a robot rigidly holding an object: [q̇ from v; closedChainForwardDynamics(q, v, τ_cmd)] with the
/// Baumgarte gains kp (1/s²), kd (1/s) on the grasp errors (cooperative/workspace.hpp). The object is no state of
/// its own: grasp 0 carries it. closedChainForwardDynamics takes no external wrenches on the robot's bodies.
template <typename S>
class ClosedChainRhs {
 public:
  using Scalar = S;

  /// system (and its robot Model) must outlive the object.
  ClosedChainRhs(const CooperativeSystem<S>& system, Controller<S> controller = {}, S kp = S(0), S kd = S(0))
      : sys_(&system), data_(system.robot()), ws_(system), stage_(system.robot(), std::move(controller)) {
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

  template <typename X, typename Xd>
  void operator()(S t, const Eigen::MatrixBase<X>& x, const Eigen::MatrixBase<Xd>& xdot_) {
    auto& xdot = const_cast<Eigen::MatrixBase<Xd>&>(xdot_);
    const Model<S>& model = sys_->robot();
    const Index nq = model.nq(), nv = model.nv();
    stage_.load(t, x);
    configurationRate(model, x.head(nq), stage_.v(), xdot.head(nq));
    xdot.tail(nv) = closedChainForwardDynamics(*sys_, data_, ws_, stage_.q(), stage_.v(), stage_.tau());
  }

  template <typename X>
  void sample(S t, const Eigen::MatrixBase<X>& x) { stage_.sample(t, x); }
  void setSampled(bool on) { stage_.setSampled(on); }
  bool sampled() const { return stage_.sampled(); }
  long controllerCalls() const { return stage_.controllerCalls(); }
  void resetControllerCalls() { stage_.resetControllerCalls(); }
  const VectorX<S>& command() const { return stage_.tau(); }

 private:
  const CooperativeSystem<S>* sys_;
  Data<S> data_;
  ClosedChainWorkspace<S> ws_;
  detail::CommandStage<S> stage_;
};

}  // namespace unidyn::sim
