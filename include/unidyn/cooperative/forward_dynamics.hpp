#pragma once
/// Closed-chain forward dynamics of a robot rigidly holding an object, by the paper's Table I (with the corrected
/// object equation, notes erratum 3), on every base mode and with every force law of the model:
///   1. open chain, fe = 0: q̈_open and the grasp-frame accelerations V̇e_open (one forwardDynamics: aba + laws)
///   2. H = J M^{-1} J^T of the whole system by recursion (graspInverseInertia; = J M^{-1} J^T + Jb Mp^{-1} Jb^T)
///   3. with V̇e = V̇e_open − H fe (Eq. 46), V̇e = W V̇o (rigid grasps in body coordinates: Ẇ Vo = 0) and the
///      object's Newton–Euler equation Mo V̇o + bo = W^T fe, eliminate V̇o:
///        (H + W Mo^{-1} W^T) fe = V̇e_open + W Mo^{-1} bo
///      which is Eq. 49's (Mo + W^T H^{-1} W) V̇o = W^T H^{-1} V̇e_open − bo solved for fe instead, so that H may be
///      singular (an arm at a singularity, a planar arm with a 6D grasp): A = H + W Mo^{-1} W^T keeps its rank
///      wherever the grasps do;
///   4. V̇o = Mo^{-1}(W^T fe − bo), q̈ = q̈_open − G fe (G = M^{-1} J^T from step 2's sweep).
/// Gravity acts on robot and object alike; V̇e_open are true accelerations (aba's are offset by −g, and the offset is
/// removed per grasp rather than kept: it cancels from the constraint only where the loops are closed, and a
/// simulator's state drifts off them), and gravity is in the object's bias, bo = Vo ×* Mo Vo − Mo (0, g_o).
///
/// Where A is singular, q̈ and V̇o are still unique (the indeterminate part of fe lies in the null spaces of J^T and
/// W^T); fe is then the minimum-norm solution and ws.singular is set, or ModelError is thrown if the settings ask.
/// No heap allocation on the regular path.

#include <string>

#include "unidyn/algorithm/dynamics.hpp"
#include "unidyn/cooperative/constraints.hpp"
#include "unidyn/cooperative/grasp_inertia.hpp"

namespace unidyn {

namespace detail {

// World placements of the support bodies, and the object's placement and twist through grasp 0 (after aba).
template <typename S>
void graspKinematics(const CooperativeSystem<S>& sys, const Data<S>& data, ClosedChainWorkspace<S>& ws) {
  const Model<S>& model = sys.robot();
  for (const Index i : sys.supportBodies()) {
    const Index p = model.parent(i);
    ws.X_world[static_cast<size_t>(i)] = p < 0 ? data.X_up[i] : data.X_up[i] * ws.X_world[static_cast<size_t>(p)];
  }
  const Frame<S>& f0 = model.frame(sys.frames()[0]);
  ws.X_object = sys.grasp(0).placement * (f0.placement * ws.X_world[static_cast<size_t>(f0.body)]);
  ws.Vo = sys.grasp(0).placement.apply(f0.placement.apply(data.V[f0.body]));
}

// graspErrorsFromKinematics (the per-grasp pose and twist errors of the Baumgarte terms): constraints.hpp.

// L L^T = A (lower triangle of L, stored by rows; A is 6m × 6m, a few dozen rows), every entry one contiguous dot
// product: Eigen's LLT of a dynamic matrix goes through its blocked kernels and general triangular solves, slower
// at this size. False at a pivot that is not positive.
template <typename S>
bool choleskyLower(const MatrixX<S>& A, RowMatrixX<S>& L) {
  using std::sqrt;
  const Index n = A.rows();
  for (Index j = 0; j < n; ++j) {
    const auto lj = L.row(j).head(j);
    const S d = A(j, j) - lj.squaredNorm();
    if (!(d > S(0))) return false;
    const S ljj = sqrt(d);
    L(j, j) = ljj;
    for (Index i = j + 1; i < n; ++i) L(i, j) = (A(i, j) - L.row(i).head(j).dot(lj)) / ljj;
  }
  return true;
}

// x = A^{-1} x with A = L L^T (choleskyLower), in place: forward by dot products, back by row updates.
template <typename S>
void choleskySolveInPlace(const RowMatrixX<S>& L, VectorX<S>& x) {
  const Index n = L.rows();
  for (Index i = 0; i < n; ++i) x[i] = (x[i] - L.row(i).head(i).dot(x.head(i))) / L(i, i);
  for (Index i = n; i-- > 0;) {
    x[i] /= L(i, i);
    x.head(i) -= x[i] * L.row(i).head(i).transpose();
  }
}

// fe from A fe = rhs: Cholesky, or the minimum-norm eigen solve where A is singular (settings.singular_tolerance).
template <typename S>
void solveGraspWrenches(ClosedChainWorkspace<S>& ws) {
  const ClosedChainSettings<S>& st = ws.settings;
  bool ok = choleskyLower(ws.A, ws.A_L);
  if (ok) {
    const auto d = ws.A_L.diagonal();
    const S lo = d.minCoeff(), hi = d.maxCoeff();
    ws.condition = lo > S(0) ? (hi / lo) * (hi / lo) : S(INFINITY);
    ok = ws.condition * st.singular_tolerance < S(1);
  }
  if (ok) {
    ws.singular = false;
    ws.rank = 6 * ws.m;
    ws.fe = ws.rhs;
    choleskySolveInPlace(ws.A_L, ws.fe);
    return;
  }
  ws.A_eig.compute(ws.A);
  const auto& lam = ws.A_eig.eigenvalues();  // ascending
  const S top = lam[lam.size() - 1];
  const S cut = st.singular_tolerance * top;
  ws.eig_tmp.noalias() = ws.A_eig.eigenvectors().transpose() * ws.rhs;
  ws.rank = 0;
  for (Index k = 0; k < lam.size(); ++k) {
    if (lam[k] > cut) {
      ws.eig_tmp[k] /= lam[k];
      ++ws.rank;
    } else {
      ws.eig_tmp[k] = S(0);
    }
  }
  ws.condition = lam[0] > S(0) ? top / lam[0] : S(INFINITY);
  ws.singular = true;
  if (st.on_singular == SingularGrasp::Throw)
    throw ModelError("unidyn: closedChainForwardDynamics: the grasp system is singular (H + W Mo^{-1} W^T has rank " +
                     std::to_string(ws.rank) + " of " + std::to_string(6 * ws.m) + ", condition estimate " +
                     std::to_string(detail::valueAsDouble(ws.condition)) + ")");
  ws.fe.noalias() = ws.A_eig.eigenvectors() * ws.eig_tmp;
}

}  // namespace detail

/// The closed-chain dynamics at (q, v) under τ_cmd (as forwardDynamics: commands, prescribed forces; the model's
/// spring–damper laws are added): ws.qdd (nv, base first), ws.Vdot_o (object coordinates, the derivative of Vo),
/// ws.fe (6m), ws.singular, ws.condition, ws.rank; ws.settings chooses Baumgarte gains and the singular policy.
/// The object's pose and twist are those grasp 0 gives it; with Baumgarte gains the other grasps' errors are fed
/// back. data holds the open-chain pass (data.qdd is q̈_open). Returns ws.qdd.
template <typename S, typename Q, typename V, typename T>
const VectorX<S>& closedChainForwardDynamics(const CooperativeSystem<S>& sys, Data<S>& data, ClosedChainWorkspace<S>& ws,
                                             const Eigen::MatrixBase<Q>& q, const Eigen::MatrixBase<V>& v,
                                             const Eigen::MatrixBase<T>& tau_cmd) {
  const Model<S>& model = sys.robot();
  // 1. the open chain
  forwardDynamics(model, data, q, v, tau_cmd);
  ws.qdd_open = data.qdd;
  detail::graspKinematics(sys, data, ws);
  const Motion<S> a_world = detail::gravityAcceleration(model);
  for (Index e = 0; e < ws.m; ++e) {
    const Frame<S>& fr = model.frame(sys.frames()[static_cast<size_t>(e)]);
    const Motion<S> A_body = data.A_g[fr.body] - ws.X_world[static_cast<size_t>(fr.body)].apply(a_world);
    ws.Vdot_e_open.template segment<6>(6 * e) = fr.placement.apply(A_body).data;
  }
  // 2. H, then A = H + W Mo^{-1} W^T
  graspInverseInertia(sys, data, ws);
  ws.A = ws.H + sys.objectInverseInertiaAtGrasps();
  // 3. A fe = V̇e_open + W Mo^{-1} bo (+ the Baumgarte terms)
  const Matrix6<S>& Mo = sys.objectInertia();
  Vector6<S> g_o;  // gravity as an acceleration, object coordinates
  g_o << Vector3<S>::Zero(), ws.X_object.E * model.gravity();
  const Vector6<S> bo = ws.Vo.crossForce(Force<S>(Vector6<S>(Mo * ws.Vo.data))).data - Mo * g_o;
  const Vector6<S> Moinv_bo = sys.objectInertiaInverse() * bo;
  ws.rhs = ws.Vdot_e_open;
  ws.rhs.noalias() += sys.graspMatrix() * Moinv_bo;
  if (ws.settings.kp != S(0) || ws.settings.kd != S(0)) {
    detail::graspErrorsFromKinematics(sys, data, ws);
    ws.rhs += ws.settings.kp * ws.pos_error + ws.settings.kd * ws.vel_error;
  }
  detail::solveGraspWrenches(ws);
  // 4. V̇o = Mo^{-1}(W^T fe − bo); q̈ = q̈_open − M^{-1} J^T fe
  Vector6<S> fo;
  fo.noalias() = sys.graspMatrix().transpose() * ws.fe;
  ws.Vdot_o = Motion<S>(Vector6<S>(sys.objectInertiaInverse() * (fo - bo)));
  ws.dqdd.noalias() = -ws.G * ws.fe;  // −M^{-1} J^T fe: the object pushes −fe on the robot
  ws.qdd = ws.qdd_open + ws.dqdd;
  return ws.qdd;
}

}  // namespace unidyn
