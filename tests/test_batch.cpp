// The batch API (algorithm/batch.hpp): ABA, RNEA and CRBA over many states in the lanes of a Packet4, against the
// single-state algorithms in double state by state — random trees of every joint type on every base mode (the
// spherical, planar and free joints' d × d inverse, a general joint's exponential lane by lane), the space robot —
// for batches that fill their last group and batches that do not; the Packet4 scalar itself; sizes checked.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "support/random_model.hpp"
#include "unidyn/algorithm/batch.hpp"
#include "unidyn/models/space_robot.hpp"

using namespace unidyn;
using Catch::Matchers::Contains;

namespace {

struct Batch {
  MatrixX<double> Q, V, T, A;
};

Batch randomBatch(const Model<double>& model, Index n, unsigned seed) {
  test::RandomTree<double> r(seed);
  Batch b{MatrixX<double>(model.nq(), n), MatrixX<double>(model.nv(), n), MatrixX<double>(model.nv(), n),
          MatrixX<double>(model.nv(), n)};
  for (Index k = 0; k < n; ++k) {
    b.Q.col(k) = r.config(model);
    b.V.col(k) = r.velocity(model);
    b.T.col(k) = 10.0 * r.velocity(model);
    b.A.col(k) = r.velocity(model);
  }
  return b;
}

std::vector<std::pair<std::string, Model<double>>> testModels() {
  std::vector<std::pair<std::string, Model<double>>> out;
  unsigned seed = 3;
  for (BaseMode mode : test::kBaseModes) {
    test::RandomTree<double> r(seed++);
    out.emplace_back(std::string("random tree, ") + toString(mode), r.tree(mode, 12, 3, true));
  }
  out.emplace_back("space robot, 2 arms", models::spaceRobot<double>({2}));
  return out;
}

}  // namespace

TEST_CASE("Packet4: lane-wise arithmetic, sin and cos, sqrt", "[batch]") {
  Packet4 a, b;
  const double x[4] = {0.5, -1.25, 3.0, 1e6}, y[4] = {2.0, 0.75, -4.0, 3.5};
  for (int l = 0; l < 4; ++l) a.lane(l) = x[l], b.lane(l) = y[l];
  const Packet4 r = (a * b + a / b - 2.0 * a) - (-b) + 1.0;
  Packet4 s, c;
  sinCos(a, s, c);
  const Packet4 root = sqrt(b * b);
  for (int l = 0; l < 4; ++l) {
    CHECK(r[l] == (x[l] * y[l] + x[l] / y[l] - 2.0 * x[l]) - (-y[l]) + 1.0);
    double sl, cl;
    sinCos(x[l], sl, cl);  // the double kernel, lane by lane (libm for 1e6)
    CHECK(s[l] == sl);
    CHECK(c[l] == cl);
    CHECK(root[l] == std::abs(y[l]));
  }
  Packet4 many[3], cos_many[3];
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 4; ++l) many[k].lane(l) = 0.3 * (4 * k + l) - 1.7;
  sinCosInPlace(many, cos_many, 3);
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 4; ++l) {
      double sl, cl;
      sinCos(0.3 * (4 * k + l) - 1.7, sl, cl);
      CHECK(many[k][l] == sl);
      CHECK(cos_many[k][l] == cl);
    }
  CHECK(isfinite(a));
  a.lane(2) = std::nan("");
  CHECK(!isfinite(a));
}

TEST_CASE("abaBatch, rneaBatch, crbaBatch: every state as the single-state algorithm gives it", "[batch]") {
  double worst = 0.0;
  for (const auto& [name, model] : testModels()) {
    INFO(name);
    BatchWorkspace ws(model);
    Data<double> data(model);
    for (const Index n : {Index(1), Index(4), Index(9)}) {  // a part group, one full group, two and a part
      INFO("n = " << n);
      const Batch b = randomBatch(model, n, 17 + static_cast<unsigned>(n));
      MatrixX<double> qdd, tau;
      std::vector<MatrixX<double>> M;
      abaBatch(ws, b.Q, b.V, b.T, qdd);
      rneaBatch(ws, b.Q, b.V, b.A, tau);
      crbaBatch(ws, b.Q, M);
      REQUIRE(qdd.rows() == model.nv());
      REQUIRE(qdd.cols() == n);
      REQUIRE(tau.cols() == n);
      REQUIRE(M.size() == static_cast<size_t>(n));
      for (Index k = 0; k < n; ++k) {
        INFO("state " << k);
        const double e_aba = test::relErr(qdd.col(k), aba(model, data, b.Q.col(k), b.V.col(k), b.T.col(k)));
        const double e_rnea = test::relErr(tau.col(k), rnea(model, data, b.Q.col(k), b.V.col(k), b.A.col(k)));
        const double e_crba = test::relErr(M[static_cast<size_t>(k)], crba(model, data, b.Q.col(k)));
        CHECK(e_aba < 1e-12);
        CHECK(e_rnea < 1e-12);
        CHECK(e_crba < 1e-12);
        worst = std::max({worst, e_aba, e_rnea, e_crba});
      }
      // the same outputs again, sized: the same values (the workspace carries nothing from call to call)
      MatrixX<double> qdd2 = qdd;
      abaBatch(ws, b.Q, b.V, b.T, qdd2);
      CHECK(qdd2 == qdd);
    }
  }
  std::printf("  max relative difference batch - single state  %.3e\n", worst);
}

TEST_CASE("abaBatch and friends: sizes are checked and named", "[batch]") {
  const Model<double> model = models::spaceRobot<double>({2});
  BatchWorkspace ws(model);
  const Batch b = randomBatch(model, 5, 1);
  MatrixX<double> out;
  std::vector<MatrixX<double>> M;
  CHECK_THROWS_WITH(abaBatch(ws, b.Q.topRows(model.nq() - 1), b.V, b.T, out),
                    Contains("abaBatch: Q is " + std::to_string(model.nq() - 1) + " × 5, expected " +
                             std::to_string(model.nq()) + " × 5 (one column per state)"));
  CHECK_THROWS_WITH(abaBatch(ws, b.Q, b.V.leftCols(4), b.T, out), Contains("abaBatch: V is"));
  CHECK_THROWS_WITH(abaBatch(ws, b.Q, b.V, b.T.leftCols(3), out), Contains("abaBatch: T is"));
  CHECK_THROWS_WITH(rneaBatch(ws, b.Q, b.V, b.A.topRows(2), out), Contains("rneaBatch: Qdd is 2 × 5"));
  CHECK_THROWS_WITH(crbaBatch(ws, b.Q.topRows(3), M), Contains("crbaBatch: Q is 3 × 5"));
  const Model<double> other = models::spaceRobot<double>({1});
  CHECK_THROWS_WITH(abaBatch(ws, randomBatch(other, 2, 1).Q, b.V.leftCols(2), b.T.leftCols(2), out),
                    Contains("abaBatch: Q is"));
}
