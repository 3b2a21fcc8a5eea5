#pragma once
// What a Pinocchio user writes to reduce a free-floating robot onto its joints after pinocchio::crba, in plain Eigen
// with every buffer allocated once: the 6 × 6 LLT of Mp, Y = L⁻¹ Map, M = Ma − Yᵀ Y (Eq. 28), and for the reduced
// forward dynamics q̈ = M⁻¹ (T − C − Yᵀ L⁻¹ (fb − Cp)), V̇b = Mp⁻¹ (fb − Cp − Map q̈) from τ and the nonlinear effects.
// Both Pinocchio sides of the suite time this: the mirror (pinocchio.cpp) and the URDF-loaded robot
// (pinocchio_urdf.cpp). It reads crba's upper triangle, base block first; the base's coordinates (Pinocchio's are
// linear first, in the base frame) leave M as it is.

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace unidyn::bench {

struct PinocchioUserSchur {
  Eigen::Matrix<double, 6, 6> Mp;
  Eigen::LLT<Eigen::Matrix<double, 6, 6>> Mp_llt;
  Eigen::MatrixXd Y, M;  // 6 × na, na × na (both triangles)
  Eigen::LLT<Eigen::MatrixXd> M_llt;
  Eigen::Matrix<double, 6, 1> tp, vdot_p;
  Eigen::VectorXd qdd_a;

  explicit PinocchioUserSchur(Eigen::Index na) : Y(6, na), M(na, na), M_llt(na), qdd_a(na) {}

  // false if Mp is not positive definite (nothing formed); data_M: crba's output (upper triangle)
  bool form(const Eigen::MatrixXd& data_M) {
    const Eigen::Index na = M.rows();
    Mp = data_M.topLeftCorner<6, 6>().selfadjointView<Eigen::Upper>();
    Mp_llt.compute(Mp);
    if (Mp_llt.info() != Eigen::Success) return false;
    Y = data_M.topRightCorner(6, na);
    Mp_llt.matrixL().solveInPlace(Y);
    M = data_M.bottomRightCorner(na, na).selfadjointView<Eigen::Upper>();
    M.noalias() -= Y.transpose() * Y;
    return true;
  }

  // after form(); data_M as given to it
  void forward(const Eigen::MatrixXd& data_M, const Eigen::VectorXd& tau, const Eigen::VectorXd& nle) {
    const Eigen::Index na = M.rows();
    tp = tau.head<6>() - nle.head<6>();
    vdot_p = tp;
    Mp_llt.matrixL().solveInPlace(vdot_p);  // L⁻¹ (fb − Cp)
    qdd_a = tau.tail(na) - nle.tail(na);
    qdd_a.noalias() -= Y.transpose() * vdot_p;
    M_llt.compute(M);
    M_llt.solveInPlace(qdd_a);
    vdot_p = tp;
    vdot_p.noalias() -= data_M.topRightCorner(6, na) * qdd_a;
    Mp_llt.solveInPlace(vdot_p);
  }
};

}  // namespace unidyn::bench
