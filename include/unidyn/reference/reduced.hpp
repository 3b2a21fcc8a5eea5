#pragma once
/// The explicit reduced model: the paper's dense operator products (Eqs. 11–28, 38, 41, 48 and the forms of Appendix
/// B), for the paper's partition (the base's DoFs passive, every joint DoF active). A reference for tests, never the
/// fast path; allocates freely. The velocity-product accelerations are stacked from their recursion's own operator
/// form, a = Xb ab + X c with cᵢ = Vᵢ × Φᵢ q̇ᵢ and ab the base's (−g seen in the base), so Ẋ is never formed.

#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "unidyn/reference/operators.hpp"

namespace unidyn::reference {

template <typename S>
struct DenseReduced {
  DenseOperators<S> op;
  Index db = 0, dm = 0;
  VectorX<S> V, a, b;  // 6N: stacked link twists, velocity-product accelerations, bias forces b = V ×* Mq V
  VectorX<S> Vb, ab, bb;  // 6: base twist, its gravity offset, its bias force
  MatrixX<S> Jb;          // 6m × db: Jb Φb
  // the block form (notes section 3), with the partial base's Φb
  MatrixX<S> Mp, Map, Ma;  // Φb^T (Mb + Xb^T Mq Xb) Φb,  Φb^T Xb^T Mq X Φ,  Φ^T X^T Mq X Φ
  VectorX<S> Cp, Ca;       // Φb^T (Mb ab + bb + Xb^T (Mq a + b)),  Φ^T X^T (Mq a + b)
  // Eq. 28
  MatrixX<S> JD, M, J;  // Mp^{-1} Map, Ma − Map^T Mp^{-1} Map, Jq − Jb JD
  VectorX<S> C;         // Ca − Map^T Mp^{-1} Cp
  MatrixX<S> Hb;        // Jb Mp^{-1} Jb^T, the base term of Eq. 48

  // Appendix B's forms, only for a 6-DoF base (they invert Mb); ab must be zero (no gravity) for C_B5
  bool has_lemma_forms = false;
  MatrixX<S> G;          // (Mq^{-1} + Xb Mb^{-1} Xb^T)^{-1}, inverted as written (Eq. 26)
  MatrixX<S> Ghat;       // Mq − Mq Xb Mp^{-1} Xb^T Mq (its matrix-inversion-lemma form)
  MatrixX<S> M_B3;       // Φ^T X^T Ĝ X Φ
  MatrixX<S> JT_B4;      // Φ^T X^T Ĝ Mq^{-1} D
  VectorX<S> C_B5;       // Φ^T X^T Ĝ (a + Mq^{-1} b − Xb Mb^{-1} bb)
  MatrixX<S> K_B6;       // Φ^T X^T Ĝ Xb Mb^{-1}: T̂ = T − K_B6 fb
  MatrixX<S> JD_B15;     // Mb^{-1} Xb^T G X Φ
  MatrixX<S> Hb_Eq48;    // B Xb Mb^{-1} Xb^T (E − G Xb Mb^{-1} Xb^T) D
};

/// The inertia terms of the block form (notes section 3) from the dense operators, with the partial base's Φb.
template <typename S>
void denseInertiaBlocks(const DenseOperators<S>& op, MatrixX<S>& Mp, MatrixX<S>& Map, MatrixX<S>& Ma) {
  const MatrixX<S> XbPb = op.Xb * op.Phib;
  Mp = op.Phib.transpose() * (op.Mb + op.Xb.transpose() * op.Mq * op.Xb) * op.Phib;  // Mp = Mb + Xb^T Mq Xb
  Map = XbPb.transpose() * op.Mq * op.X * op.Phi;                                  // Map = Xb^T Mq X Φ
  Ma = op.Phi.transpose() * op.X.transpose() * op.Mq * op.X * op.Phi;              // Ma = Φ^T X^T Mq X Φ
}

/// The explicit path to the reduced inertia alone, M = Ma − Map^T Mp^{-1} Map (Eq. 28) from the dense operators
/// (what the benchmark of the explicit path times; denseReduced forms it the same way among everything else).
template <typename S>
MatrixX<S> denseSchurComplement(const Model<S>& model, const VectorX<S>& q) {
  const DenseOperators<S> op = denseOperators(model, q);
  MatrixX<S> Mp, Map, Ma;
  denseInertiaBlocks(op, Mp, Map, Ma);
  if (op.db == 0) return Ma;
  return Ma - Map.transpose() * Mp.inverse() * Map;
}

/// Dense reduced model at (q, v) for `frames` (default: the model's end-effectors).
template <typename S>
DenseReduced<S> denseReduced(const Model<S>& model, const VectorX<S>& q, const VectorX<S>& v, std::vector<Index> frames = {}) {
  DenseReduced<S> r;
  r.op = denseOperators(model, q, frames);
  const DenseOperators<S>& op = r.op;
  const Index N = op.N, db = r.db = op.db, dm = r.dm = op.dm;
  const MatrixX<S>& Phib = op.Phib;

  // stacked twists and the velocity-product recursion's inputs
  r.Vb = Phib * v.head(db);
  const VectorX<S> qd = v.tail(dm);
  r.V = op.Xb * r.Vb + op.X * op.Phi * qd;  // Eq. 11
  VectorX<S> c = VectorX<S>::Zero(6 * N), b = VectorX<S>::Zero(6 * N);
  for (Index i = 1; i < model.bodies(); ++i) {
    const Motion<S> Vi(Vector6<S>(r.V.template segment<6>(6 * (i - 1))));
    const Joint<S>& j = model.joint(i);
    const Motion<S> vJ(Vector6<S>(j.Phi.leftCols(j.nv) * v.segment(model.vIndex(i), j.nv)));
    c.template segment<6>(6 * (i - 1)) = Vi.cross(vJ).data;
    b.template segment<6>(6 * (i - 1)) = biasForce(model.inertia(i), Vi).data;
  }
  r.b = b;
  const Transform<S> X0 = jointTransform(model.joint(0), q.segment(model.qIndex(0), model.joint(0).nq)) *
                          model.jointPlacement(0);
  r.ab = X0.apply(Motion<S>(Vector3<S>::Zero(), Vector3<S>(-model.gravity()))).data;
  r.bb = biasForce(model.inertia(0), Motion<S>(Vector6<S>(r.Vb))).data;
  r.a = op.Xb * r.ab + op.X * c;

  // the block form
  denseInertiaBlocks(op, r.Mp, r.Map, r.Ma);
  const VectorX<S> F = op.Mq * r.a + b;
  r.Cp = Phib.transpose() * (op.Mb * r.ab + r.bb + op.Xb.transpose() * F);  // Cp = bb + Xb^T (Mq a + b), notes §3
  r.Ca = op.Phi.transpose() * op.X.transpose() * F;                          // Ca = Φ^T X^T (Mq a + b)
  r.Jb = op.Jb * Phib;

  // Eq. 28
  if (db > 0) {
    const MatrixX<S> Mp_inv = r.Mp.inverse();
    r.JD = Mp_inv * r.Map;                                // JD = Mp^{-1} Map, Eq. 38
    r.M = r.Ma - r.Map.transpose() * Mp_inv * r.Map;      // M = Ma − Map^T Mp^{-1} Map, Eq. 28
    r.C = r.Ca - r.Map.transpose() * Mp_inv * r.Cp;       // C = Ca − Map^T Mp^{-1} Cp, Eq. 28
    r.J = op.Jq - r.Jb * r.JD;                            // J = Jq − Jb JD, Eq. 41
    r.Hb = r.Jb * Mp_inv * r.Jb.transpose();
  } else {
    r.JD = MatrixX<S>::Zero(0, dm);
    r.M = r.Ma;
    r.C = r.Ca;
    r.J = op.Jq;
    r.Hb = MatrixX<S>::Zero(6 * op.m, 6 * op.m);
  }

  if (db == 6) {
    r.has_lemma_forms = true;
    const MatrixX<S> Mb_inv = op.Mb.inverse();
    const MatrixX<S> Mq_inv = op.Mq.inverse();
    const MatrixX<S> Mp_inv = r.Mp.inverse();
    const MatrixX<S> E = MatrixX<S>::Identity(6 * N, 6 * N);
    r.G = (Mq_inv + op.Xb * Mb_inv * op.Xb.transpose()).inverse();
    r.Ghat = op.Mq - op.Mq * op.Xb * Mp_inv * op.Xb.transpose() * op.Mq;
    const MatrixX<S> PXG = op.Phi.transpose() * op.X.transpose() * r.Ghat;
    r.M_B3 = PXG * op.X * op.Phi;                                            // Eq. B3
    r.JT_B4 = PXG * Mq_inv * op.D;                                           // Eq. B4
    r.C_B5 = PXG * (r.a + Mq_inv * b - op.Xb * Mb_inv * r.bb);               // Eq. B5 (a = Ẋb Vb + Ẋ Φ q̇)
    r.K_B6 = PXG * op.Xb * Mb_inv;                                           // Eq. B6
    r.JD_B15 = Mb_inv * op.Xb.transpose() * r.G * op.X * op.Phi;             // Eq. B15
    // Eq. 48's base term. Eq. 45 prints (E − G Mb^{-1} Xb^T E) D, which cannot be formed: G is 6N × 6N, Mb^{-1} 6 × 6.
    r.Hb_Eq48 = op.B * op.Xb * Mb_inv * op.Xb.transpose() * (E - r.G * op.Xb * Mb_inv * op.Xb.transpose()) * op.D;
  }
  return r;
}

}  // namespace unidyn::reference
