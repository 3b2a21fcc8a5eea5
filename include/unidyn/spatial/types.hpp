#pragma once
/// Scalar-templated Eigen aliases used throughout unidyn.
/// Fixed-size types for 3- and 6-vectors; dynamic types only for whole-system quantities.

#include <type_traits>

#include <Eigen/Core>
#include <Eigen/Geometry>

// Unrolls the loop that follows in full: for the short loops of the 6 × 6 kernels whose bounds depend on an outer
// index, which GCC otherwise leaves rolled (a branch and a counter per multiply-add)
#if defined(__clang__)
#define UNIDYN_UNROLL _Pragma("unroll")
#elif defined(__GNUC__)
#define UNIDYN_UNROLL _Pragma("GCC unroll 8")
#else
#define UNIDYN_UNROLL
#endif

// Inlined whatever the compiler's size heuristics say. Only where measured to gain (an aligned joint's link
// transform, which GCC left as a call per body): forced on Transform::apply, it slowed aba by 5-10 %
#if defined(__GNUC__) || defined(__clang__)
#define UNIDYN_INLINE inline __attribute__((always_inline))
#else
#define UNIDYN_INLINE inline
#endif

namespace unidyn {

using Index = Eigen::Index;

namespace detail {
// A scalar's value as a double for an error message: an AutoDiffScalar's value (recursively), not its derivatives.
template <typename S>
double valueAsDouble(const S& x) {
  if constexpr (std::is_arithmetic_v<S>) return static_cast<double>(x);
  else return valueAsDouble(x.value());
}
}  // namespace detail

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

/// 3 × 3 products written out column by column: on AVX targets Eigen's own 3 × 3 product vectorises poorly (three
/// rows do not fill a register) and the rotation products are the inner loops of every recursion.
/// A B:
template <typename S>
Matrix3<S> mul33(const Matrix3<S>& A, const Matrix3<S>& B) {
  Matrix3<S> C;
  for (int c = 0; c < 3; ++c) C.col(c) = A.col(0) * B(0, c) + A.col(1) * B(1, c) + A.col(2) * B(2, c);
  return C;
}
/// A^T B:
template <typename S>
Matrix3<S> mul33tn(const Matrix3<S>& A, const Matrix3<S>& B) {
  Matrix3<S> C;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) C(r, c) = A(0, r) * B(0, c) + A(1, r) * B(1, c) + A(2, r) * B(2, c);
  return C;
}
/// A B^T:
template <typename S>
Matrix3<S> mul33nt(const Matrix3<S>& A, const Matrix3<S>& B) {
  Matrix3<S> C;
  for (int c = 0; c < 3; ++c) C.col(c) = A.col(0) * B(c, 0) + A.col(1) * B(c, 1) + A.col(2) * B(c, 2);
  return C;
}

}  // namespace unidyn
