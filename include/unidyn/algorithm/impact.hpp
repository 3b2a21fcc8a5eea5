#pragma once
/// The perfectly plastic "weld" impact between two frames of one model (a capture: a hand closing on a free-floating
/// object that is a body of the same model, e.g. on a free joint from the base). At the impact the two frames are
/// rigidly joined at their current relative pose, so afterwards the twist of frame b equals the twist of frame a
/// carried rigidly to b:
///   G v⁺ = 0,  G = J_b − X_ab J_a   (6 × nv; J_a, J_b the frame Jacobians in Local coordinates, X_ab: a → b)
/// The impulse is a constraint impulse M Δv = −Gᵀ λ' of the weld alone, so v⁺ is the velocity closest to v⁻ in the
/// kinetic-energy metric with G v⁺ = 0:
///   v⁺ = v⁻ − M⁻¹ Gᵀ A⁻¹ G v⁻,  A = G M⁻¹ Gᵀ (6 × 6)
/// The weld impulse is internal, so the total spatial momentum is kept; gravity and other forces are bounded and
/// play no part in an instantaneous impulse. The kinetic energy lost is ½ (G v⁻)ᵀ A⁻¹ (G v⁻) = ½ Δvᵀ M Δv ≥ 0
/// (computed so, not as a difference of two energies: no cancellation when little is lost).
/// The configuration does not change. O(n · depth) for M plus O(nv²) for its solves; no heap after the workspace.

#include <string>

#include <Eigen/Cholesky>

#include "unidyn/algorithm/crba.hpp"
#include "unidyn/algorithm/jacobian.hpp"
#include "unidyn/algorithm/kinematics.hpp"

namespace unidyn {

/// The buffers and results of weldImpact for one model (made once: this allocates).
template <typename S>
struct WeldImpactWorkspace {
  explicit WeldImpactWorkspace(const Model<S>& model)
      : nv(model.nv()),
        M_llt(nv),
        Ja(Matrix6X<S>::Zero(6, nv)),
        Jb(Matrix6X<S>::Zero(6, nv)),
        G(Matrix6X<S>::Zero(6, nv)),
        Minv_Gt(MatrixX<S>::Zero(nv, 6)) {}

  Index nv;  // velocity DoFs of the model the workspace was made for
  // A's Cholesky pivots: min²/max² below this is a singular weld (the frames cannot move relative to each other
  // in some direction, so no impulse can stop that relative motion)
  S singular_tolerance = S(1e-12);

  // ---- buffers (M itself is data.M, from crba)
  Eigen::LLT<MatrixX<S>> M_llt;  // nv × nv
  Matrix6X<S> Ja, Jb;            // 6 × nv, frame Jacobians in their own Local coordinates
  Matrix6X<S> G;                 // 6 × nv, J_b − X_ab J_a
  MatrixX<S> Minv_Gt;            // nv × 6, M⁻¹ Gᵀ
  Matrix6<S> A = Matrix6<S>::Zero();  // G M⁻¹ Gᵀ
  Eigen::LLT<Matrix6<S>> A_llt;
  Vector6<S> Gv = Vector6<S>::Zero();  // the relative twist G v⁻ (frame b's coordinates), then G v⁺
  Vector6<S> y = Vector6<S>::Zero();   // A⁻¹ G v⁻
  Transform<S> X_ab;                   // frame a → frame b at the impact

  // ---- results
  Vector6<S> impulse = Vector6<S>::Zero();  // λ: the impulse on frame b (b's coordinates, angular first); −X_abᵀ λ on a
  S energy_lost = S(0);                     // kinetic energy before − after (≥ 0)
  S residual = S(0);                        // |G v⁺|∞ after
};

/// Welds frames a and b at their current relative pose: a perfectly plastic impact. v (nv, in place) becomes
/// v⁺ = v − M⁻¹ Gᵀ (G M⁻¹ Gᵀ)⁻¹ G v with G = J_b − X_ab J_a (see the header comment); ws.impulse, ws.energy_lost and
/// ws.residual say what the impulse was. Runs crba and forwardKinematics(q) in data. Throws ModelError for q or v of
/// the wrong size, a workspace made for another model, a frame index out of range, two frames on one body, or a
/// weld the model cannot resist (A not positive definite, or M not).
template <typename S, typename Q, typename V>
void weldImpact(const Model<S>& model, Data<S>& data, WeldImpactWorkspace<S>& ws, const Eigen::MatrixBase<Q>& q,
                const Eigen::MatrixBase<V>& v_, Index frame_a, Index frame_b) {
  auto& v = const_cast<Eigen::MatrixBase<V>&>(v_);
  if (q.size() != model.nq() || v.size() != model.nv())
    throw ModelError("unidyn: weldImpact: q has " + std::to_string(q.size()) + " entries and v " +
                     std::to_string(v.size()) + ", the model has nq = " + std::to_string(model.nq()) + ", nv = " +
                     std::to_string(model.nv()));
  if (ws.nv != model.nv())
    throw ModelError("unidyn: weldImpact: the workspace was made for nv = " + std::to_string(ws.nv) +
                     ", the model has nv = " + std::to_string(model.nv()));
  for (const Index f : {frame_a, frame_b})
    if (f < 0 || f >= model.frames())
      throw ModelError("unidyn: weldImpact: frame index " + std::to_string(f) + " is out of range (the model has " +
                       std::to_string(model.frames()) + " frames)");
  const Frame<S>& fa = model.frame(frame_a);
  const Frame<S>& fb = model.frame(frame_b);
  // on one body the weld holds already: G would be zero (A singular)
  if (fa.body == fb.body)
    throw ModelError("unidyn: weldImpact: frames '" + fa.name + "' and '" + fb.name + "' are on the same body '" +
                     model.bodyName(fa.body) + "'");

  crba(model, data, q);  // data.M, both triangles
  forwardKinematics(model, data, q);
  ws.M_llt.compute(data.M);
  if (ws.M_llt.info() != Eigen::Success)
    throw ModelError("unidyn: weldImpact: the generalized inertia is not positive definite at q");

  // G = J_b − X_ab J_a: X_ab = X_wb X_wa⁻¹ carries a's twist rigidly to b's coordinates
  frameJacobian(model, data, frame_a, ReferenceFrame::Local, ws.Ja);
  frameJacobian(model, data, frame_b, ReferenceFrame::Local, ws.Jb);
  ws.X_ab = (fb.placement * data.X_world[fb.body]) * (fa.placement * data.X_world[fa.body]).inverse();
  ws.X_ab.applyColumns(ws.Ja, ws.G);
  ws.G = ws.Jb - ws.G;

  ws.Minv_Gt = ws.G.transpose();
  ws.M_llt.solveInPlace(ws.Minv_Gt);
  ws.A.noalias() = ws.G * ws.Minv_Gt;
  ws.A_llt.compute(ws.A);
  bool ok = ws.A_llt.info() == Eigen::Success;
  if (ok) {
    const auto d = ws.A_llt.matrixLLT().diagonal();
    const S lo = d.minCoeff(), hi = d.maxCoeff();
    ok = lo > S(0) && (lo / hi) * (lo / hi) > ws.singular_tolerance;
  }
  if (!ok)
    throw ModelError("unidyn: weldImpact: frames '" + fa.name + "' and '" + fb.name +
                     "' cannot move relative to each other in some direction (G M^-1 G^T is singular): the weld "
                     "impulse is undetermined");

  ws.Gv.noalias() = ws.G * v;
  ws.y = ws.A_llt.solve(ws.Gv);
  // ½ Δvᵀ M Δv = ½ yᵀ A y = ½ yᵀ G v⁻: the loss without the cancellation of T⁻ − T⁺
  ws.energy_lost = ws.y.dot(ws.Gv) / S(2);
  ws.impulse = -ws.y;  // M Δv = −Gᵀ y = J_bᵀ (−y) + J_aᵀ X_abᵀ y
  v.noalias() -= ws.Minv_Gt * ws.y;
  ws.Gv.noalias() = ws.G * v;
  ws.residual = ws.Gv.cwiseAbs().maxCoeff();
}

}  // namespace unidyn
