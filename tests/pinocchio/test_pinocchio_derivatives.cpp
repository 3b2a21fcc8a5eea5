// The forward dynamics' derivatives by forward-mode AD through unidyn's scalar template (algorithm/derivatives.hpp:
// abaDerivatives on a Model<AutoDiff>) against Pinocchio's analytical computeABADerivatives (header-only, built with
// our flags), on the Pinocchio mirror (support/pinocchio/mirror.hpp) of programmatic models: random trees of every
// joint type (tests/support/random_model.hpp; fixed, mobile (planar) and free-floating bases) and the space robots
// (1 and 2 arms, fixed and free-floating), gravity zero and (0, 0, −9.81), at kSamples random states (q, v, τ):
//   q̈          aba's value                         data.ddq
//   ∂q̈/∂q      tangent space, q ⊕ δ at δ = 0       data.ddq_dq
//   ∂q̈/∂v                                          data.ddq_dv
//   ∂q̈/∂τ      M⁻¹                                 data.Minv (upper triangle, symmetrised)
// to 1e-9 relative (max |ours − Pinocchio| / max(1, max |Pinocchio|)). Both libraries' tangents agree up to the order
// of the free joints' halves: the same exponential charts (SE(3) for a free joint, SE(2) for a planar one, SO(3) for
// a spherical one, all in the child frame), [ω; v] in unidyn and [v; ω] in Pinocchio; so every matrix converts by the
// mirror's velocity permutation on rows and columns (fromPinM). This file includes only aba-derivatives of
// Pinocchio's algorithms: a Pinocchio translation unit is minutes of compile time.

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba-derivatives.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <string>

#include "support/pinocchio/mirror.hpp"
#include "support/random_model.hpp"
#include "unidyn/algorithm/derivatives.hpp"
#include "unidyn/models/space_robot.hpp"

using namespace unidyn;

namespace {

constexpr double kTol = 1e-9;
constexpr int kSamples = 10;

struct Worst {
  double qdd = 0, dq = 0, dv = 0, dtau = 0;
};

void compareDerivatives(const Model<double>& um, const std::string& name, unsigned seed, Worst& worst) {
  INFO(name);
  const pin::Mirror mir = pin::mirror(um);
  pinocchio::Data pd(mir.model);
  const Model<AutoDiff> ad = um.cast<AutoDiff>();
  DynamicsDerivativesWorkspace<AutoDiff> ws(ad);
  const Index nv = um.nv();
  MatrixX<double> Dq(nv, nv), Dv(nv, nv), Dt(nv, nv);
  test::RandomTree<double> rnd(seed);
  for (int s = 0; s < kSamples; ++s) {
    INFO("sample " << s);
    const VectorX<double> q = rnd.config(um), v = rnd.velocity(um), tau = rnd.velocity(um) * 10.0;
    abaDerivatives(ad, ws, q, v, tau, Dq, Dv, Dt);
    pinocchio::computeABADerivatives(mir.model, pd, pin::toPinQ(um, mir, q), pin::toPinV(mir, v),
                                     pin::toPinV(mir, tau));
    MatrixX<double> Minv = pd.Minv;
    Minv.triangularView<Eigen::StrictlyLower>() = Minv.transpose();
    const double e_qdd = test::relErr(ws.qdd, pin::fromPinV(mir, pd.ddq));
    const double e_dq = test::relErr(Dq, pin::fromPinM(mir, pd.ddq_dq));
    const double e_dv = test::relErr(Dv, pin::fromPinM(mir, pd.ddq_dv));
    const double e_dt = test::relErr(Dt, pin::fromPinM(mir, Minv));
    CHECK(e_qdd < kTol);
    CHECK(e_dq < kTol);
    CHECK(e_dv < kTol);
    CHECK(e_dt < kTol);
    worst.qdd = std::max(worst.qdd, e_qdd);
    worst.dq = std::max(worst.dq, e_dq);
    worst.dv = std::max(worst.dv, e_dv);
    worst.dtau = std::max(worst.dtau, e_dt);
  }
}

void report(const char* what, const Worst& w) {
  std::printf("  %-40s max error  qdd %.2e  dqdd/dq %.2e  dqdd/dv %.2e  dqdd/dtau %.2e\n", what, w.qdd, w.dq, w.dv,
              w.dtau);
}

}  // namespace

TEST_CASE("abaDerivatives match Pinocchio's computeABADerivatives: random trees", "[pinocchio][derivatives]") {
  Worst worst;
  unsigned seed = 401;
  for (BaseMode mode : {BaseMode::Fixed, BaseMode::Mobile, BaseMode::FreeFloating})
    for (bool gravity : {false, true}) {
      test::RandomTree<double> r(seed++);
      const Model<double> um = r.tree(mode, 9, 2, gravity);
      compareDerivatives(um, std::string(toString(mode)) + (gravity ? " tree, gravity" : " tree"), seed * 7u, worst);
    }
  report("random trees", worst);
}

TEST_CASE("abaDerivatives match Pinocchio's computeABADerivatives: the space robots", "[pinocchio][derivatives]") {
  Worst worst;
  for (int arms : {1, 2})
    for (BaseMode mode : {BaseMode::Fixed, BaseMode::FreeFloating}) {
      models::SpaceRobotOptions o;
      o.arms = arms;
      o.base = mode;
      o.gravity = mode == BaseMode::Fixed ? Vector3<double>(0, 0, -9.81) : Vector3<double>::Zero();
      compareDerivatives(models::spaceRobot<double>(o), models::spaceRobotName(arms) + ", " + toString(mode),
                         900u + static_cast<unsigned>(arms), worst);
    }
  report("space robots", worst);
}
