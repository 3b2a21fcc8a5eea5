// Spatial algebra identities on random values, for several scalar types.
#include <catch2/catch.hpp>
#include <limits>
#include <random>

#include "support/random_model.hpp"

using namespace unidyn;

namespace {
template <typename S> S tol() { return std::is_same<S, float>::value ? S(2e-5) : S(1e-12); }
template <typename A, typename B>
bool near(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, typename A::Scalar t) {
  return (a - b).cwiseAbs().maxCoeff() <= t * std::max<typename A::Scalar>(1, b.cwiseAbs().maxCoeff());
}
}  // namespace

TEMPLATE_TEST_CASE("transform actions agree with their 6x6 forms", "[spatial]", double, long double, float) {
  using S = TestType;
  test::RandomTree<S> r(1);
  for (int n = 0; n < 50; ++n) {
    const Transform<S> X = r.transform(S(2));
    const Motion<S> V = r.motion();
    const Force<S> f = r.force();
    const Matrix6<S> M = X.toMatrix();
    CHECK(near(X.apply(V).data, Vector6<S>(M * V.data), tol<S>()));
    CHECK(near(X.applyInverse(V).data, Vector6<S>(M.inverse() * V.data), tol<S>() * 10));
    CHECK(near(X.applyForce(f).data, Vector6<S>(X.toForceMatrix() * f.data), tol<S>()));
    CHECK(near(X.applyTranspose(f).data, Vector6<S>(M.transpose() * f.data), tol<S>()));
    // X* = X^{-T}
    CHECK(near(X.toForceMatrix(), Matrix6<S>(M.inverse().transpose()), tol<S>() * 10));
    Matrix6X<S> cols(6, 3), out(6, 3);
    cols << V.data, r.motion().data, r.motion().data;
    X.applyColumns(cols, out);
    CHECK(near(out, Matrix6X<S>(M * cols), tol<S>()));
  }
}

TEMPLATE_TEST_CASE("composition and inverse round trips", "[spatial]", double, long double, float) {
  using S = TestType;
  test::RandomTree<S> r(2);
  for (int n = 0; n < 50; ++n) {
    const Transform<S> A = r.transform(S(2)), B = r.transform(S(2));
    CHECK(near((B * A).toMatrix(), Matrix6<S>(B.toMatrix() * A.toMatrix()), tol<S>()));
    const Transform<S> I = A * A.inverse();
    CHECK(near(I.toMatrix(), Matrix6<S>(Matrix6<S>::Identity()), tol<S>()));
    CHECK(near(A.inverse().toMatrix(), Matrix6<S>(A.toMatrix().inverse()), tol<S>() * 10));
    const Motion<S> V = r.motion();
    CHECK(near(A.applyInverse(A.apply(V)).data, V.data, tol<S>()));
    // pose view: fromPose(R, p) has axes R and origin p
    const Matrix3<S> R = r.rotation();
    const Vector3<S> p = r.vec();
    const Transform<S> P = Transform<S>::fromPose(R, p);
    CHECK(near(P.rotationMatrix(), R, tol<S>()));
    CHECK(near(P.position(), p, tol<S>()));
  }
}

TEMPLATE_TEST_CASE("power f.V is the same in every frame", "[spatial]", double, long double, float) {
  using S = TestType;
  test::RandomTree<S> r(3);
  for (int n = 0; n < 50; ++n) {
    const Transform<S> X = r.transform(S(2));
    const Motion<S> V = r.motion();
    const Force<S> f = r.force();
    const S p = f.dot(V);
    CHECK(std::abs(X.applyForce(f).dot(X.apply(V)) - p) <= tol<S>() * 10 * std::max<S>(1, std::abs(p)));
    // the transpose carries a force back: (X^T f_B) . V_A = f_B . (X V_A)
    const Force<S> fB = r.force();
    CHECK(std::abs(X.applyTranspose(fB).dot(V) - fB.dot(X.apply(V))) <= tol<S>() * 10);
  }
}

TEMPLATE_TEST_CASE("inertia transform is consistent with transforming momentum", "[spatial]", double, long double, float) {
  using S = TestType;
  test::RandomTree<S> r(4);
  for (int n = 0; n < 50; ++n) {
    const RigidInertia<S> MA = r.inertia();
    const Transform<S> X = r.transform(S(2));
    const Motion<S> VA = r.motion();
    // momentum h_B = X* (M_A V_A) must equal M_B (X V_A)
    const RigidInertia<S> MB = MA.transformed(X);
    CHECK(near((MB * X.apply(VA)).data, X.applyForce(MA * VA).data, tol<S>() * 10));
    CHECK(near(MB.toMatrix(), Matrix6<S>(X.toForceMatrix() * MA.toMatrix() * X.toMatrix().inverse()), tol<S>() * 100));
    // and back: X^T M_B X = M_A
    CHECK(near(MB.transformedBack(X).toMatrix(), MA.toMatrix(), tol<S>() * 100));
    CHECK(near(MA.transformedBack(X).toMatrix(), Matrix6<S>(X.toMatrix().transpose() * MA.toMatrix() * X.toMatrix()), tol<S>() * 100));
    // kinetic energy is frame independent
    const S T = VA.data.dot((MA * VA).data);
    CHECK(std::abs(X.apply(VA).data.dot((MB * X.apply(VA)).data) - T) <= tol<S>() * 100 * std::max<S>(1, T));
  }
}

TEMPLATE_TEST_CASE("transformBackInto is X^T M X, also in place", "[spatial]", double, long double, float) {
  using S = TestType;
  const S t = std::is_same<S, float>::value ? tol<S>() : S(1e-13);
  test::RandomTree<S> r(6);
  for (int n = 0; n < 50; ++n) {
    const RigidInertia<S> MB = r.inertia();
    const Transform<S> X = r.transform(S(2));
    const Matrix6<S> expected = X.toMatrix().transpose() * MB.toMatrix() * X.toMatrix();
    RigidInertia<S> out;
    MB.transformBackInto(X, out);
    CHECK(near(out.toMatrix(), expected, t));
    CHECK(out.I == out.I.transpose());  // symmetric by construction, not to rounding
    RigidInertia<S> in_place = MB;
    in_place.transformBackInto(X, in_place);
    CHECK(near(in_place.toMatrix(), expected, t));
  }
}

TEMPLATE_TEST_CASE("inertia parameters, 6x6 form and the paper's block form", "[spatial]", double, long double, float) {
  using S = TestType;
  test::RandomTree<S> r(5);
  for (int n = 0; n < 20; ++n) {
    const S m = r.uniform(S(1), S(3));
    const Vector3<S> c = r.vec();
    const RigidInertia<S> Ib = r.inertia();
    const Matrix3<S> Ic = Ib.inertiaAboutCom();
    const RigidInertia<S> M = RigidInertia<S>::fromMassComInertia(m, c, Ic);
    const Matrix3<S> cx = skew<S>(c);
    Matrix6<S> paper;  // M = [Ī + m c̃ c̃^T, m c̃; m c̃^T, m 1]
    paper << Ic + m * cx * cx.transpose(), m * cx, m * cx.transpose(), m * Matrix3<S>::Identity();
    CHECK(near(M.toMatrix(), paper, tol<S>() * 10));
    CHECK(near(M.com(), c, tol<S>() * 10));
    CHECK(near(M.inertiaAboutCom(), Ic, tol<S>() * 100));
    const Motion<S> V = r.motion();
    CHECK(near((M * V).data, Vector6<S>(paper * V.data), tol<S>() * 10));
  }
}

TEMPLATE_TEST_CASE("cross products and the bias force", "[spatial]", double, long double, float) {
  using S = TestType;
  test::RandomTree<S> r(6);
  for (int n = 0; n < 50; ++n) {
    const Motion<S> V = r.motion(), W = r.motion();
    const Force<S> f = r.force();
    CHECK(near(V.cross(W).data, Vector6<S>(V.crossMatrix() * W.data), tol<S>()));
    // crf(V) = −crm(V)^T
    CHECK(near(V.crossForce(f).data, Vector6<S>(-V.crossMatrix().transpose() * f.data), tol<S>()));
    CHECK(V.cross(V).data.cwiseAbs().maxCoeff() <= tol<S>());
    // duality: (V ×* f) . W = −f . (V × W)
    CHECK(std::abs(V.crossForce(f).dot(W) + f.dot(V.cross(W))) <= tol<S>() * 10);
    // cross products commute with transforms: X (V × W) = (X V) × (X W)
    const Transform<S> X = r.transform();
    CHECK(near(X.apply(V.cross(W)).data, X.apply(V).cross(X.apply(W)).data, tol<S>() * 10));
    // bias force does no work on the body's own motion
    const RigidInertia<S> M = r.inertia();
    CHECK(std::abs(biasForce(M, V).dot(V)) <= tol<S>() * 100);
    // b = V ×* (M V) = crf(V) M V
    CHECK(near(biasForce(M, V).data, Vector6<S>(-V.crossMatrix().transpose() * M.toMatrix() * V.data), tol<S>() * 10));
  }
}

TEMPLATE_TEST_CASE("exp and log of SO(3) and SE(3)", "[spatial]", double, long double) {
  using S = TestType;
  test::RandomTree<S> r(7);
  for (int n = 0; n < 100; ++n) {
    Vector6<S> xi;
    const S scale = n < 30 ? S(1e-6) : S(2);  // small and large angles
    xi << r.vec() * scale, r.vec();
    const Transform<S> X = expSE3<S>(xi);
    CHECK(near(logSE3<S>(X), xi, tol<S>() * 100));
    // exp of a pure rotation agrees with Eigen's angle-axis
    const Vector3<S> w = xi.template head<3>();
    if (w.norm() > S(1e-3))
      CHECK(near(expSO3<S>(w), Matrix3<S>(Eigen::AngleAxis<S>(w.norm(), w.normalized()).toRotationMatrix()), tol<S>() * 10));
    CHECK(near(logSO3<S>(expSO3<S>(w)), w, tol<S>() * 100));
  }
  // near π the rotation vector keeps its magnitude
  const Vector3<S> axis = Vector3<S>(1, 2, 3).normalized();
  const Vector3<S> w = axis * (S(M_PI) - S(1e-9));
  CHECK(std::abs(logSO3<S>(expSO3<S>(w)).norm() - w.norm()) <= S(1e-9));
}

TEST_CASE("transformInertiaBack is X^T I X for a general symmetric 6x6", "[spatial]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-2.0, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Transform<double> X(expSO3<double>(Vector3<double>(U(rng), U(rng), U(rng))), Vector3<double>(U(rng), U(rng), U(rng)));
    Matrix6<double> A = Matrix6<double>::NullaryExpr([&] { return U(rng); });
    const Matrix6<double> I = A * A.transpose();
    const Matrix6<double> ref = X.toMatrix().transpose() * I * X.toMatrix();
    const Matrix6<double> out = transformInertiaBack(X, I);
    CHECK((out - ref).norm() < 1e-12 * ref.norm());
    CHECK((out - out.transpose()).norm() <= 1e-14 * out.norm());  // symmetric up to rounding
    // the accumulating element-by-element form (aba's)
    const Matrix6<double> B = Matrix6<double>::NullaryExpr([&] { return U(rng); });
    Matrix6<double> acc = B + B.transpose();
    const Matrix6<double> acc0 = acc;
    addTransformedInertiaBack(X, I, acc);
    CHECK((acc - acc0 - ref).norm() < 1e-12 * ref.norm());
    CHECK((acc - acc.transpose()).norm() == 0.0);  // both triangles from the same numbers
  }
}

namespace {
// J_r(ξ) of SE(3) from its definition, Σ_k (−ad_ξ)^k / (k + 1)!, in long double: the reference for the closed forms.
Matrix6<long double> rightJacobianSeries(const Vector6<double>& xi) {
  using LD = long double;
  const Vector6<LD> x = xi.cast<LD>();
  Matrix6<LD> ad = Matrix6<LD>::Zero();
  ad.topLeftCorner<3, 3>() = ad.bottomRightCorner<3, 3>() = skew<LD>(Vector3<LD>(x.head<3>()));
  ad.bottomLeftCorner<3, 3>() = skew<LD>(Vector3<LD>(x.tail<3>()));
  Matrix6<LD> term = Matrix6<LD>::Identity(), sum = Matrix6<LD>::Zero();
  for (int k = 0; k < 80; ++k) {
    sum += term / LD(k + 1);
    term = (-ad * term) / LD(k + 1);
  }
  return sum;
}
double maxAbs(const Matrix6<long double>& A) { return double(A.cwiseAbs().maxCoeff()); }
}  // namespace

TEST_CASE("SO(3) and SE(3) right Jacobians and their inverses: definition, finite differences, small angles", "[spatial]") {
  test::RandomTree<double> r(8);
  const Vector3<double> axis = Vector3<double>(0.3, -0.5, 0.8).normalized();
  // every angle branch: 0, deep in the Taylor series, near the switch at θ = 1, the closed forms up to π
  const double angles[] = {0.0, 1e-12, 1e-8, 1e-4, 1e-2, 0.5, 0.999999, 1.0, 1.000001, 2.0, 3.0, 3.14};  // 3.14: π − h still inside
  double e_def = 0, e_inv = 0, e_so3 = 0, e_fd = 0, e_fd_inv = 0;
  for (int n = 0; n < 60; ++n) {
    const bool fixed = n < 12;
    Vector6<double> xi;
    xi << (fixed ? Vector3<double>(angles[n] * axis) : Vector3<double>(r.vec() * 1.8)), r.vec(-2, 2);
    CAPTURE(xi.transpose());
    const Vector3<double> w = xi.head<3>();
    const Matrix6<double> J = rightJacobianSE3<double>(xi), Ji = rightJacobianInverseSE3<double>(xi);
    const Matrix6<long double> Jref = rightJacobianSeries(xi);
    // against the definition (long double), and inverse × Jacobian = 1: full double precision at every angle
    e_def = std::max(e_def, maxAbs(J.cast<long double>() - Jref) / maxAbs(Jref));
    e_inv = std::max(e_inv, maxAbs(Matrix6<long double>(Ji.cast<long double>() * Jref - Matrix6<long double>::Identity())));
    // the SO(3) ones are the SE(3) ones' rotation blocks
    const Matrix3<double> j = rightJacobianSO3<double>(w), ji = rightJacobianInverseSO3<double>(w);
    e_so3 = std::max({e_so3, (j - J.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(),
                      (ji - Ji.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(), (ji * j - Matrix3<double>::Identity()).cwiseAbs().maxCoeff()});
    CHECK(J.topRightCorner<3, 3>().isZero(0.0));
    CHECK(Ji.topRightCorner<3, 3>().isZero(0.0));
    // central differences of exp: J_r e_k = d log(exp(ξ)⁻¹ exp(ξ + h e_k))/dh, J_r⁻¹ e_k = d log(exp(ξ) exp(h e_k))/dh
    // (Transform products compose right to left: B * A is the pose A·B)
    const Transform<double> X = expSE3<double>(xi), Xinv = X.inverse();
    const double h = 1e-5;
    for (int k = 0; k < 6; ++k) {
      const Vector6<double> d = h * Vector6<double>::Unit(k);
      const Vector6<double> fd = (logSE3<double>(expSE3<double>(Vector6<double>(xi + d)) * Xinv) -
                                  logSE3<double>(expSE3<double>(Vector6<double>(xi - d)) * Xinv)) / (2 * h);
      const Vector6<double> fd_inv = (logSE3<double>(expSE3<double>(d) * X) - logSE3<double>(expSE3<double>(Vector6<double>(-d)) * X)) / (2 * h);
      e_fd = std::max(e_fd, (fd - J.col(k)).cwiseAbs().maxCoeff());
      e_fd_inv = std::max(e_fd_inv, (fd_inv - Ji.col(k)).cwiseAbs().maxCoeff());
      if (k < 3) {  // SO(3) alone
        const Vector3<double> d3 = d.head<3>();
        const Matrix3<double> Rt = expSO3<double>(w).transpose();
        const Vector3<double> fd3 = (logSO3<double>(Matrix3<double>(Rt * expSO3<double>(Vector3<double>(w + d3)))) -
                                     logSO3<double>(Matrix3<double>(Rt * expSO3<double>(Vector3<double>(w - d3))))) / (2 * h);
        e_fd = std::max(e_fd, (fd3 - j.col(k)).cwiseAbs().maxCoeff());
      }
    }
  }
  WARN("right Jacobians: vs definition " << e_def << " (relative), inverse × Jacobian − 1 " << e_inv << ", SO(3) vs SE(3) blocks "
                                       << e_so3 << ", vs central differences (h = 1e-5) " << e_fd << " and " << e_fd_inv);
  CHECK(e_def < 1e-15);
  CHECK(e_inv < 2e-15);
  CHECK(e_so3 < 1e-15);
  CHECK(e_fd < 1e-9);
  CHECK(e_fd_inv < 1e-9);
}

TEST_CASE("expSE3 and logSE3 keep full precision at small angles (regression: 3e-9 at θ = 1.01e-4)", "[spatial]") {
  const Vector3<double> axis = Vector3<double>(0.3, -0.5, 0.8).normalized();
  double e_exp = 0, e_log = 0;
  for (double t : {1e-8, 0.99e-4, 1.01e-4, 3e-4, 1e-3, 1e-2, 0.1, 0.999, 1.001}) {
    Vector6<double> xi;
    xi << t * axis, 0.4, -0.7, 0.2;
    const Transform<long double> Xl = expSE3<long double>(xi.cast<long double>());
    e_exp = std::max(e_exp, double((expSE3<double>(xi).r.cast<long double>() - Xl.r).cwiseAbs().maxCoeff()));
    e_log = std::max(e_log, double((logSE3<double>(Xl.cast<double>()).cast<long double>() - logSE3<long double>(Xl)).cwiseAbs().maxCoeff()));
  }
  WARN("expSE3 translation error " << e_exp << ", logSE3 error " << e_log << " (against long double)");
  CHECK(e_exp < 5e-16);
  CHECK(e_log < 5e-16);
}

TEST_CASE("sinCos: within 2.5 ulp of a long-double sin and cos, libm's beyond 1e5 and for non-finite x", "[spatial]") {
  // ulps of the exact value's magnitude (a long-double reference)
  const auto ulps = [](double got, long double exact) {
    const double e = static_cast<double>(exact);
    const double ulp = std::nextafter(std::abs(e), 1e300) - std::abs(e);
    return static_cast<double>(std::abs(static_cast<long double>(got) - exact)) / std::max(ulp, 1e-320);
  };
  std::mt19937_64 rng(20261218);
  std::uniform_real_distribution<double> joint(-10.0, 10.0), exponent(-20.0, 5.0);
  double worst_joint = 0, worst_wide = 0;
  const auto check = [&](double x, double& worst) {
    double s = 0, c = 0;
    unidyn::sinCos(x, s, c);
    worst = std::max({worst, ulps(s, std::sin(static_cast<long double>(x))), ulps(c, std::cos(static_cast<long double>(x)))});
  };
  for (int k = 0; k < 200000; ++k) check(joint(rng), worst_joint);
  for (int k = 0; k < 200000; ++k) check((k % 2 ? 1.0 : -1.0) * std::pow(10.0, exponent(rng)), worst_wide);
  for (int k = -2000; k <= 2000; ++k)  // next to the multiples of π/2, where the reduction cancels most
    for (const double d : {-2.0, -1.0, 0.0, 1.0, 2.0}) check(k * 1.5707963267948966 + d * 4e-16 * std::max(1, std::abs(k)), worst_wide);
  INFO("worst ulp: |x| <= 10: " << worst_joint << ", |x| <= 1e5: " << worst_wide);
  CHECK(worst_joint <= 1.6);
  CHECK(worst_wide <= 2.5);
  // outside the fast path: libm's values exactly
  for (const double x : {1e5 + 1.0, -3e7, 1e300, -1e300}) {
    double s = 0, c = 0;
    unidyn::sinCos(x, s, c);
    CHECK(s == std::sin(x));
    CHECK(c == std::cos(x));
  }
  double s = 0, c = 0;
  unidyn::sinCos(std::numeric_limits<double>::quiet_NaN(), s, c);
  CHECK((std::isnan(s) && std::isnan(c)));
  unidyn::sinCos(std::numeric_limits<double>::infinity(), s, c);
  CHECK((std::isnan(s) && std::isnan(c)));
  unidyn::sinCos(0.0, s, c);
  CHECK((s == 0.0 && c == 1.0));
  // other scalars take their own sin and cos
  long double sl = 0, cl = 0;
  unidyn::sinCos(0.5L, sl, cl);
  CHECK((sl == std::sin(0.5L) && cl == std::cos(0.5L)));
}
