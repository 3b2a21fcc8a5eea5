#pragma once
/// The closed-chain dynamics by one dense KKT solve of robot and object together, the grasps as constraint rows: a
/// reference for tests, independent of the recursions (crba, rnea, frame Jacobians and their drift), never the fast
/// path. Allocates freely.
///
///   [ M    0    J^T ] [ v̇  ]   [ τ − nle(q, v)          ]
///   [ 0    Mo  −W^T ] [ V̇o ] = [ −bo + Mo (0, E_o g)    ]     (robot: M v̇ + nle = τ − J^T fe;
///   [ J   −W    0   ] [ fe ]   [ −J̇ v                   ]      object: Mo V̇o + bo = W^T fe + gravity)
/// J the grasp frames' Jacobians (Local), τ = τ_cmd + the model's spring–damper laws. Solved by a complete
/// orthogonal decomposition: the minimum-norm fe where the grasps are redundant.

#include <Eigen/QR>

#include "unidyn/algorithm/crba.hpp"
#include "unidyn/algorithm/jacobian.hpp"
#include "unidyn/algorithm/passive.hpp"
#include "unidyn/cooperative/system.hpp"

namespace unidyn::reference {

template <typename S>
struct ClosedChainSolution {
  VectorX<S> qdd;    // nv
  Vector6<S> Vdot_o; // object coordinates
  VectorX<S> fe;     // 6m, grasp frames' coordinates, the wrench each frame exerts on the object
  MatrixX<S> kkt;    // the matrix solved
  Index rank = 0;    // its numerical rank
};

template <typename S, typename Q, typename V, typename T>
ClosedChainSolution<S> closedChainKkt(const CooperativeSystem<S>& sys, const Eigen::MatrixBase<Q>& q,
                                      const Eigen::MatrixBase<V>& v, const Eigen::MatrixBase<T>& tau_cmd) {
  const Model<S>& model = sys.robot();
  Data<S> data(model);
  const Index nv = model.nv(), m = sys.grasps(), n = nv + 6 + 6 * m;
  const MatrixX<S> M = crba(model, data, q);
  const VectorX<S> nle = nonLinearEffects(model, data, q, v);
  passiveForces(model, data, q, v, VectorX<S>::Zero(nv));
  const VectorX<S> tau = tau_cmd + data.tau_passive;
  forwardKinematics(model, data, q, v);
  MatrixX<S> J(6 * m, nv);
  VectorX<S> drift(6 * m);
  Matrix6X<S> Jf(6, nv);
  for (Index e = 0; e < m; ++e) {
    frameJacobian(model, data, sys.frames()[static_cast<size_t>(e)], ReferenceFrame::Local, Jf);
    J.middleRows(6 * e, 6) = Jf;
    drift.template segment<6>(6 * e) =
        frameJacobianDrift(model, data, sys.frames()[static_cast<size_t>(e)], ReferenceFrame::Local).data;
  }
  const Matrix6<S>& Mo = sys.objectInertia();
  const Motion<S> Vo = sys.objectTwist(data, 0);
  const Transform<S> X_o = sys.objectPlacement(data, 0);
  const Vector6<S> bo = Vo.crossForce(Force<S>(Vector6<S>(Mo * Vo.data))).data;
  Vector6<S> g_o;
  g_o << Vector3<S>::Zero(), X_o.E * model.gravity();

  MatrixX<S> K = MatrixX<S>::Zero(n, n);
  K.topLeftCorner(nv, nv) = M;
  K.block(nv, nv, 6, 6) = Mo;
  K.block(0, nv + 6, nv, 6 * m) = J.transpose();
  K.block(nv, nv + 6, 6, 6 * m) = -sys.graspMatrix().transpose();
  K.block(nv + 6, 0, 6 * m, nv) = J;
  K.block(nv + 6, nv, 6 * m, 6) = -sys.graspMatrix();
  VectorX<S> rhs(n);
  rhs << tau - nle, Vector6<S>(-bo + Mo * g_o), -drift;
  Eigen::CompleteOrthogonalDecomposition<MatrixX<S>> cod(K);
  const VectorX<S> x = cod.solve(rhs);
  ClosedChainSolution<S> out;
  out.qdd = x.head(nv);
  out.Vdot_o = x.template segment<6>(nv);
  out.fe = x.tail(6 * m);
  out.kkt = K;
  out.rank = cod.rank();
  return out;
}

}  // namespace unidyn::reference
