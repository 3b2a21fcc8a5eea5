#pragma once
/// Scalar-templated Eigen aliases used throughout unidyn.
/// Fixed-size types for 3- and 6-vectors; dynamic types only for whole-system quantities.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace unidyn {

using Index = Eigen::Index;

template <typename S> using Vector3 = Eigen::Matrix<S, 3, 1>;
template <typename S> using Vector6 = Eigen::Matrix<S, 6, 1>;
template <typename S> using Matrix3 = Eigen::Matrix<S, 3, 3>;
template <typename S> using Matrix6 = Eigen::Matrix<S, 6, 6>;
template <typename S> using Matrix6X = Eigen::Matrix<S, 6, Eigen::Dynamic>;
template <typename S> using VectorX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <typename S> using MatrixX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <typename S> using Quaternion = Eigen::Quaternion<S>;

/// Skew-symmetric cross-product matrix: skew(a) * b = a x b (the paper's p̃).
template <typename S>
Matrix3<S> skew(const Vector3<S>& a) {
  Matrix3<S> m;
  m << S(0), -a.z(), a.y(),  //
      a.z(), S(0), -a.x(),   //
      -a.y(), a.x(), S(0);
  return m;
}

}  // namespace unidyn
