#pragma once
/// The grasp constraints for integration (issue 11 item 4): each grasp's pose and twist error, the largest pose
/// mismatch, and the projection of a simulator's (q, v) back onto the constraint manifold.
///
/// Grasp 0 defines the object (its pose and twist follow from the robot state through grasp 0, as in
/// closedChainForwardDynamics), so the constraint is that every other grasp frame sits where that object puts it:
///   ε_e = log(X_actual,e X_desired,e^{-1}) = 0,  X_desired,e = W_e X_object     (pose, grasp e's coordinates)
///   Ve − W_e Vo = G_e v = 0,  G_e = J_e − W_e P_0 J_0                           (twist; P_0 = placement_0)
/// with J_e the frame Jacobians in Local coordinates (algorithm/jacobian.hpp; Vo = P_0 J_0 v). Grasp 0's rows are
/// identically zero, so G stacks grasps 1..m−1: 6(m−1) × nv (empty for one grasp).
///
/// Projection (a simulator's drift correction, after a step):
///   position  Gauss–Newton on the loop closure: residual r(q) = [ε_1; …; ε_{m−1}], step δ = −G⁺ r (the
///             minimum-norm step in v-coordinates), q ← q ⊕ δ (integrate, model/configuration.hpp), until the
///             largest mismatch (max over grasps of the origin distance in length units and the rotation angle in
///             radians) is below the tolerance. G is the exact Jacobian of r only at r = 0 (the log's dexp⁻¹ factor is
///             dropped), which keeps the quadratic rate in the limit the projection is used in (small drift).
///             Not converging within max_iterations is not an exception: the result says so (converged = false)
///             and q is the last iterate, because a simulator decides itself whether a large residual is fatal.
///   velocity  v ← v − M⁻¹ G^T (G M⁻¹ G^T)⁺ G v, M the inertia of robot and object together in v-coordinates,
///             M_robot + Jo^T Mo Jo (Jo = P_0 J_0: the object rides on grasp 0): the velocity on the constraint's
///             null space that changes the kinetic energy least (the impulse G^T λ is a constraint impulse; it
///             is internal, so the system's momentum is kept).
/// Where G G^T (or G M⁻¹ G^T) is singular the pseudo-inverse drops eigenvalues below settings.singular_tolerance
/// times the largest (the minimum-norm step). The buffers are in GraspConstraintWorkspace; the regular path does
/// not allocate (graspErrors, projectConfiguration, projectVelocity counted zero on the 2-arm space robot by a
/// standalone check, not yet in tests/test_allocation.cpp), the singular fallback's eigendecomposition does.

#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "unidyn/algorithm/crba.hpp"
#include "unidyn/algorithm/jacobian.hpp"
#include "unidyn/cooperative/system.hpp"
#include "unidyn/model/configuration.hpp"

namespace unidyn {

namespace detail {

// Per grasp the pose error ε_e = log(X_actual X_desired^{-1}) (grasp frame's coordinates; the desired pose is where
// grasp 0's object puts the frame) and the twist error Ve − W_e Vo, into ws.pos_error and ws.vel_error. ws: any
// workspace with m, X_world (per body, the support bodies valid), X_object, Vo (through grasp 0), pos_error and
// vel_error (6m): ClosedChainWorkspace and GraspConstraintWorkspace.
template <typename S, typename WS>
void graspErrorsFromKinematics(const CooperativeSystem<S>& sys, const Data<S>& data, WS& ws) {
  const Model<S>& model = sys.robot();
  for (Index e = 0; e < ws.m; ++e) {
    const Frame<S>& fr = model.frame(sys.frames()[static_cast<size_t>(e)]);
    const Transform<S> X_actual = fr.placement * ws.X_world[static_cast<size_t>(fr.body)];
    const Transform<S> X_desired = sys.objectToGrasp(e) * ws.X_object;
    ws.pos_error.template segment<6>(6 * e) = logSE3(Transform<S>(X_actual * X_desired.inverse()));
    ws.vel_error.template segment<6>(6 * e) =
        (fr.placement.apply(data.V[fr.body]) - sys.objectToGrasp(e).apply(ws.Vo)).data;
  }
}

}  // namespace detail

/// Settings of the projection onto the constraint manifold.
template <typename S>
struct GraspConstraintSettings {
  S tolerance = S(1e-12);          // largest pose mismatch accepted (length units and radians)
  int max_iterations = 20;         // Gauss–Newton iterations at most
  S singular_tolerance = S(1e-12); // eigenvalues below this times the largest are dropped (minimum-norm step)
};

/// What projectConfiguration did.
template <typename S>
struct GraspProjectionResult {
  bool converged = false;
  int iterations = 0;   // Gauss–Newton steps taken
  S error = S(0);       // the largest pose mismatch at the returned q (largestGraspPoseMismatch)
};

/// The buffers of graspErrors and the projections for one CooperativeSystem (made once: this allocates).
template <typename S>
struct GraspConstraintWorkspace {
  explicit GraspConstraintWorkspace(const CooperativeSystem<S>& system)
      : m(system.grasps()),
        nv(system.robot().nv()),
        nc(6 * (m - 1)),
        pos_error(VectorX<S>::Zero(6 * m)),
        vel_error(VectorX<S>::Zero(6 * m)),
        X_world(static_cast<size_t>(system.robot().bodies())),
        J_frame(Matrix6X<S>::Zero(6, nv)),
        Jo(Matrix6X<S>::Zero(6, nv)),
        G(MatrixX<S>::Zero(nc, nv)),
        r(VectorX<S>::Zero(nc)),
        y(VectorX<S>::Zero(nc)),
        GGt(MatrixX<S>::Zero(nc, nc)),
        llt(nc),
        eig(nc),
        eig_tmp(VectorX<S>::Zero(nc)),
        dq(VectorX<S>::Zero(nv)),
        zero_v(VectorX<S>::Zero(nv)),
        M(MatrixX<S>::Zero(nv, nv)),
        M_llt(nv),
        MinvGt(MatrixX<S>::Zero(nv, nc)) {}

  Index m, nv, nc;  // grasps, velocity DoFs, constraint rows 6(m − 1)
  GraspConstraintSettings<S> settings;

  // ---- graspErrors
  VectorX<S> pos_error;              // 6m, per grasp ε_e (grasp 0's is zero by definition)
  VectorX<S> vel_error;              // 6m, per grasp Ve − W_e Vo
  std::vector<Transform<S>> X_world; // world → body (copied from forwardKinematics)
  Transform<S> X_object;             // world → object, through grasp 0
  Motion<S> Vo = Motion<S>::Zero();  // the object's twist through grasp 0

  // ---- the velocity-constraint Jacobian and the solves
  Matrix6X<S> J_frame, Jo;  // 6 × nv: one frame's Jacobian (Local); the object's, P_0 J_0
  MatrixX<S> G;             // 6(m−1) × nv, rows of grasps 1..m−1: J_e − W_e Jo
  VectorX<S> r, y;          // 6(m−1): residual, multipliers
  MatrixX<S> GGt;           // 6(m−1) square: G G^T or G M^{-1} G^T
  Eigen::LLT<MatrixX<S>> llt;
  Eigen::SelfAdjointEigenSolver<MatrixX<S>> eig;
  VectorX<S> eig_tmp;
  VectorX<S> dq, zero_v;    // nv: the step; zeros (graspErrors at a configuration alone)
  MatrixX<S> M;             // nv × nv, M_robot + Jo^T Mo Jo
  Eigen::LLT<MatrixX<S>> M_llt;
  MatrixX<S> MinvGt;        // nv × 6(m−1)
  S velocity_residual = S(0);  // |G v|∞ after projectVelocity
};

namespace detail {

// Object placement and twist through grasp 0 and every grasp's errors, after forwardKinematics(q, v) in data.
template <typename S>
void graspErrorsAfterKinematics(const CooperativeSystem<S>& sys, const Data<S>& data, GraspConstraintWorkspace<S>& ws) {
  for (const Index i : sys.supportBodies()) ws.X_world[static_cast<size_t>(i)] = data.X_world[i];
  ws.X_object = sys.objectPlacement(data, 0);
  ws.Vo = sys.objectTwist(data, 0);
  graspErrorsFromKinematics(sys, data, ws);
}

// G (rows of grasps 1..m−1: J_e − W_e P_0 J_0) and ws.Jo = P_0 J_0, after forwardKinematics at q.
template <typename S>
void velocityConstraintJacobian(const CooperativeSystem<S>& sys, const Data<S>& data, GraspConstraintWorkspace<S>& ws) {
  const Model<S>& model = sys.robot();
  frameJacobian(model, data, sys.frames()[0], ReferenceFrame::Local, ws.J_frame);
  sys.grasp(0).placement.applyColumns(ws.J_frame, ws.Jo);  // Vo = P_0 V_0
  for (Index e = 1; e < ws.m; ++e) {
    auto Ge = ws.G.middleRows(6 * (e - 1), 6);
    frameJacobian(model, data, sys.frames()[static_cast<size_t>(e)], ReferenceFrame::Local, ws.J_frame);
    sys.objectToGrasp(e).applyColumns(ws.Jo, Ge);  // W_e Vo, the twist frame e must have
    Ge = ws.J_frame - Ge;
  }
}

// ws.y = (ws.GGt)⁺ ws.r: Cholesky, or the eigen solve dropping eigenvalues below singular_tolerance · largest.
template <typename S>
void solveConstraintSystem(GraspConstraintWorkspace<S>& ws) {
  ws.llt.compute(ws.GGt);
  bool ok = ws.llt.info() == Eigen::Success;
  if (ok) {
    const auto d = ws.llt.matrixLLT().diagonal();
    const S lo = d.minCoeff(), hi = d.maxCoeff();
    ok = lo > S(0) && (hi / lo) * (hi / lo) * ws.settings.singular_tolerance < S(1);
  }
  if (ok) {
    ws.y = ws.r;
    ws.llt.solveInPlace(ws.y);
    return;
  }
  ws.eig.compute(ws.GGt);
  const auto& lam = ws.eig.eigenvalues();  // ascending
  const S cut = ws.settings.singular_tolerance * lam[lam.size() - 1];
  ws.eig_tmp.noalias() = ws.eig.eigenvectors().transpose() * ws.r;
  for (Index k = 0; k < lam.size(); ++k) ws.eig_tmp[k] = lam[k] > cut ? ws.eig_tmp[k] / lam[k] : S(0);
  ws.y.noalias() = ws.eig.eigenvectors() * ws.eig_tmp;
}

}  // namespace detail

/// Each grasp's pose error ε_e (log of the frame's actual pose relative to where grasp 0's object puts it, in the
/// frame's coordinates, angular first) into ws.pos_error and twist error Ve − W_e Vo into ws.vel_error (6m each;
/// grasp 0's rows are zero). Runs forwardKinematics(q, v) in data.
template <typename S, typename Q, typename V>
void graspErrors(const CooperativeSystem<S>& sys, Data<S>& data, GraspConstraintWorkspace<S>& ws,
                 const Eigen::MatrixBase<Q>& q, const Eigen::MatrixBase<V>& v) {
  const Model<S>& model = sys.robot();
  if (q.size() != model.nq() || v.size() != model.nv())
    throw ModelError("unidyn: graspErrors: q has " + std::to_string(q.size()) + " entries and v " +
                     std::to_string(v.size()) + ", the robot has nq = " + std::to_string(model.nq()) + ", nv = " +
                     std::to_string(model.nv()));
  forwardKinematics(model, data, q, v);
  detail::graspErrorsAfterKinematics(sys, data, ws);
}

/// The largest grasp pose mismatch in ws.pos_error (after graspErrors, or closedChainForwardDynamics's
/// ws.pos_error with Baumgarte gains): per grasp the distance between the actual and desired frame origins (length
/// units) and the rotation angle between them (radians); the larger of the two maxima. position/rotation, if given,
/// receive the two maxima separately.
template <typename S>
S largestGraspPoseMismatch(const VectorX<S>& pos_error, S* position = nullptr, S* rotation = nullptr) {
  S p = S(0), a = S(0);
  for (Index e = 0; 6 * e < pos_error.size(); ++e) {
    const Vector6<S> eps = pos_error.template segment<6>(6 * e);
    using std::max;
    a = max(a, eps.template head<3>().norm());
    p = max(p, expSE3<S>(eps).r.norm());  // the origin's offset: exp(ε)'s translation, not ε's linear part
  }
  if (position) *position = p;
  if (rotation) *rotation = a;
  return p > a ? p : a;
}
template <typename S>
S largestGraspPoseMismatch(const GraspConstraintWorkspace<S>& ws, S* position = nullptr, S* rotation = nullptr) {
  return largestGraspPoseMismatch(ws.pos_error, position, rotation);
}

/// Gauss–Newton on the loop closure: q (nq, in place) moved onto the constraint manifold (see the header comment).
/// Returns whether the largest mismatch fell below ws.settings.tolerance within ws.settings.max_iterations, the
/// steps taken and the final mismatch; ws.pos_error holds the final errors. Overwrites data's kinematics.
template <typename S, typename Q>
GraspProjectionResult<S> projectConfiguration(const CooperativeSystem<S>& sys, Data<S>& data,
                                              GraspConstraintWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q_) {
  auto& q = const_cast<Eigen::MatrixBase<Q>&>(q_);
  const Model<S>& model = sys.robot();
  GraspProjectionResult<S> out;
  for (;;) {
    graspErrors(sys, data, ws, q, ws.zero_v);
    out.error = largestGraspPoseMismatch(ws);
    if (out.error <= ws.settings.tolerance) {
      out.converged = true;
      return out;
    }
    if (out.iterations >= ws.settings.max_iterations || ws.m < 2) return out;
    // δ = −G⁺ r = −G^T (G G^T)⁺ r, then q ← q ⊕ δ
    detail::velocityConstraintJacobian(sys, data, ws);
    ws.r = ws.pos_error.tail(ws.nc);
    ws.GGt.noalias() = ws.G * ws.G.transpose();
    detail::solveConstraintSystem(ws);
    ws.dq.noalias() = -ws.G.transpose() * ws.y;
    integrate(model, q, ws.dq, q);
    ++out.iterations;
  }
}

/// v (nv, in place) projected onto the null space of the velocity constraint at q, mass-weighted:
/// v ← v − M⁻¹ G^T (G M⁻¹ G^T)⁺ G v with M = M_robot + Jo^T Mo Jo (the least change of the kinetic energy of robot
/// and object; see the header comment). ws.velocity_residual = |G v|∞ afterwards. Runs crba and forwardKinematics
/// at q in data.
template <typename S, typename Q, typename V>
void projectVelocity(const CooperativeSystem<S>& sys, Data<S>& data, GraspConstraintWorkspace<S>& ws,
                     const Eigen::MatrixBase<Q>& q, const Eigen::MatrixBase<V>& v_) {
  auto& v = const_cast<Eigen::MatrixBase<V>&>(v_);
  const Model<S>& model = sys.robot();
  if (q.size() != model.nq() || v.size() != model.nv())
    throw ModelError("unidyn: projectVelocity: q has " + std::to_string(q.size()) + " entries and v " +
                     std::to_string(v.size()) + ", the robot has nq = " + std::to_string(model.nq()) + ", nv = " +
                     std::to_string(model.nv()));
  if (ws.m < 2) {
    ws.velocity_residual = S(0);
    return;
  }
  ws.M = crba(model, data, q);
  forwardKinematics(model, data, q);
  detail::velocityConstraintJacobian(sys, data, ws);
  // the object's kinetic energy ½ Vo^T Mo Vo, Vo = Jo v
  ws.J_frame.noalias() = sys.objectInertia() * ws.Jo;
  ws.M.noalias() += ws.Jo.transpose() * ws.J_frame;
  ws.M_llt.compute(ws.M);
  if (ws.M_llt.info() != Eigen::Success)
    throw ModelError("unidyn: projectVelocity: the inertia of robot and object is not positive definite at q");
  ws.MinvGt = ws.G.transpose();
  ws.M_llt.solveInPlace(ws.MinvGt);
  ws.GGt.noalias() = ws.G * ws.MinvGt;
  ws.r.noalias() = ws.G * v;
  detail::solveConstraintSystem(ws);
  v.noalias() -= ws.MinvGt * ws.y;
  ws.r.noalias() = ws.G * v;
  ws.velocity_residual = ws.r.size() > 0 ? ws.r.cwiseAbs().maxCoeff() : S(0);
}

}  // namespace unidyn
