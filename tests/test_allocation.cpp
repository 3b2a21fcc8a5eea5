// No algorithm call allocates on the heap. Counts every global operator new, and every Eigen heap allocation
// (Eigen allocates with malloc, so it is caught through EIGEN_RUNTIME_NO_MALLOC and a counting eigen_assert).
#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_news{0};
std::atomic<long> g_eigen_mallocs{0};
}  // namespace

// Eigen reports forbidden mallocs through eigen_assert; count them instead of aborting (also under NDEBUG).
#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x)                                  \
  do {                                                   \
    if (!static_cast<bool>(x)) ++g_eigen_mallocs; \
  } while (false)

#include <catch2/catch.hpp>

#include "support/random_model.hpp"
#include "unidyn/algorithm/cooperative.hpp"
#include "unidyn/algorithm/derivatives.hpp"
#include "unidyn/models/space_robot.hpp"

// These replace the global allocation functions; pairing malloc with free inside them is the point.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  ++g_news;
  const std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++g_news;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  ++g_news;
  const std::size_t al = static_cast<std::size_t>(a);
  return std::aligned_alloc(al, (n + al - 1) / al * al);
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t& t) noexcept { return operator new(n, a, t); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

using namespace unidyn;
using S = double;

namespace {
// Runs f with allocation counting on; returns the number of heap allocations it made.
template <typename F>
long allocations(F&& f) {
  const long n0 = g_news, e0 = g_eigen_mallocs;
  Eigen::internal::set_is_malloc_allowed(false);
  f();
  Eigen::internal::set_is_malloc_allowed(true);
  return (g_news - n0) + (g_eigen_mallocs - e0);
}
}  // namespace

TEST_CASE("the counter sees allocations", "[allocation]") {
  CHECK(allocations([] { VectorX<S> x(100); x.setZero(); }) > 0);
  static int* volatile sink = nullptr;  // volatile: the compiler may not elide the pair
  CHECK(allocations([] { sink = new int(3); delete sink; }) > 0);
  CHECK(allocations([] {}) == 0);
}

TEST_CASE("kinematics calls do not allocate", "[allocation]") {
  for (BaseMode mode : {BaseMode::Fixed, BaseMode::Mobile, BaseMode::FreeFloating, BaseMode::Flexible}) {
    test::RandomTree<S> r(800 + static_cast<int>(mode));
    const Model<S> m = r.tree(mode, 20, 4);
    Data<S> d(m);
    const VectorX<S> q = r.config(m), v = r.velocity(m), qdd = r.velocity(m);
    VectorX<S> q_out(m.nq()), v_out(m.nv());
    Matrix6X<S> J(6, m.nv());
    const Index f = m.endEffectors().front();
    INFO("base mode " << toString(mode));
    CHECK(allocations([&] { forwardKinematics(m, d, q); }) == 0);
    CHECK(allocations([&] { forwardKinematics(m, d, q, v); }) == 0);
    CHECK(allocations([&] { forwardKinematics(m, d, q, v, qdd); }) == 0);
    CHECK(allocations([&] { updateFramePlacements(m, d); }) == 0);
    CHECK(allocations([&] { frameJacobian(m, d, f, ReferenceFrame::Local, J); }) == 0);
    CHECK(allocations([&] { frameJacobian(m, d, f, ReferenceFrame::WorldAligned, d.J); }) == 0);
    CHECK(allocations([&] { endEffectorJacobians(m, d, ReferenceFrame::WorldAligned); }) == 0);
    CHECK(allocations([&] { (void)frameJacobianDrift(m, d, f, ReferenceFrame::WorldAligned); }) == 0);
    CHECK(allocations([&] { (void)frameAcceleration(m, d, f, ReferenceFrame::Local); }) == 0);
    CHECK(allocations([&] { centerOfMass(m, d); }) == 0);
    CHECK(allocations([&] { integrate(m, q, v, q_out); }) == 0);
    CHECK(allocations([&] { difference(m, q, q_out, v_out); }) == 0);
    CHECK(allocations([&] { neutral(m, q_out); }) == 0);
    CHECK(allocations([&] { randomConfiguration(m, r.rng, q_out); }) == 0);
    CHECK(allocations([&] { normalize(m, q_out); }) == 0);
  }
}

TEST_CASE("dynamics calls do not allocate", "[allocation]") {
  for (BaseMode mode : {BaseMode::Fixed, BaseMode::Mobile, BaseMode::FreeFloating, BaseMode::Flexible}) {
    test::RandomTree<S> r(900 + static_cast<int>(mode));
    const Model<S> m = r.tree(mode, 20, 4, /*gravity=*/true);
    Data<S> d(m);
    const VectorX<S> q = r.config(m), v = r.velocity(m), a = r.velocity(m), tau = r.velocity(m);
    std::vector<Force<S>> fext(m.bodies(), Force<S>::Zero());
    INFO("base mode " << toString(mode));
    CHECK(allocations([&] { rnea(m, d, q, v, a); }) == 0);
    CHECK(allocations([&] { rnea(m, d, q, v, a, &fext); }) == 0);
    CHECK(allocations([&] { jointReactions(m, d); }) == 0);
    CHECK(allocations([&] { nonLinearEffects(m, d, q, v); }) == 0);
    CHECK(allocations([&] { gravityVector(m, d, q); }) == 0);
    CHECK(allocations([&] { crba(m, d, q); }) == 0);
    CHECK(allocations([&] { aba(m, d, q, v, tau); }) == 0);
    CHECK(allocations([&] { aba(m, d, q, v, tau, &fext); }) == 0);
    CHECK(allocations([&] { passiveForces(m, d, q, v, tau); }) == 0);
    CHECK(allocations([&] { forwardDynamics(m, d, q, v, tau); }) == 0);
    CHECK(allocations([&] { forwardDynamics(m, d, q, v, tau, &fext); }) == 0);
    crba(m, d, q);
    CHECK(allocations([&] { ltdlFactor(m, d); }) == 0);
    CHECK(allocations([&] { ltdlSolveInPlace(m, d, d.qdd_crba); }) == 0);
    CHECK(allocations([&] { ltdlSolveInPlace(m, d, d.F_base.transpose()); }) == 0);  // a block of columns
    CHECK(allocations([&] { forwardDynamicsCrba(m, d, q, v, tau); }) == 0);
    CHECK(allocations([&] { forwardDynamicsCrba(m, d, q, v, tau, &fext); }) == 0);
    CHECK(allocations([&] { inverseDynamics(m, d, q, v, a); }) == 0);
    CHECK(allocations([&] { inverseDynamics(m, d, q, v, a, &fext); }) == 0);
    CHECK(allocations([&] {
            forwardKinematics(m, d, q, v);
            kineticEnergy(m, d);
            potentialEnergy(m, d);
            spatialMomentum(m, d);
            centerOfMass(m, d);
            (void)momentumAboutBase(d);
            (void)centroidalMomentum(d);
          }) == 0);
  }
}

TEST_CASE("an AutoDiffScalar aba call does not allocate (fixed-size derivatives)", "[allocation][scalar]") {
  test::RandomTree<S> r(970);
  const Model<S> md = r.tree(BaseMode::FreeFloating, 20, 4, /*gravity=*/true);
  const Model<AutoDiff> m = md.cast<AutoDiff>();
  const VectorX<AutoDiff> q = r.config(md).cast<AutoDiff>(), tau = r.velocity(md).cast<AutoDiff>();
  VectorX<AutoDiff> v = r.velocity(md).cast<AutoDiff>();
  for (Index k = 0; k < m.nv() && k < kDerivativeBatch; ++k) v[k].derivatives() = AutoDiff::DerType::Unit(k);
  Data<AutoDiff> d(m);
  CHECK(allocations([&] { aba(m, d, q, v, tau); }) == 0);
}

TEST_CASE("reduced-operator calls do not allocate", "[allocation][reduced]") {
  for (BaseMode mode : {BaseMode::Fixed, BaseMode::Mobile, BaseMode::FreeFloating, BaseMode::Flexible}) {
    test::RandomTree<S> r(950 + static_cast<int>(mode));
    const Model<S> m = r.tree(mode, 20, 4, /*gravity=*/true);
    // the default partition, and one with passive joint DoFs (Mp larger than the base's)
    std::vector<Index> passive;
    for (Index k = 0; k < m.baseDofs(); ++k) passive.push_back(k);
    for (Index k = m.baseDofs() + 1; k < m.nv(); k += 4) passive.push_back(k);
    for (const Partition<S>& P : {Partition<S>(m), Partition<S>(m, passive)}) {
      Data<S> d(m);
      ReducedWorkspace<S> ws(m, P);
      const VectorX<S> q = r.config(m), v = r.velocity(m);
      VectorX<S> ta(P.na()), tp(P.np()), fe(6 * ws.m), h(P.np());
      ta.setConstant(0.5);
      tp.setConstant(-0.2);
      fe.setConstant(0.1);
      h.setConstant(0.3);
      MatrixX<S> Jf(6, P.na());
      const Index f = m.endEffectors().front();
      INFO("base mode " << toString(mode) << ", np = " << P.np());
      CHECK(allocations([&] { reducedInertia(m, d, ws, q); }) == 0);
      CHECK(allocations([&] { reducedInertia(m, d, ws, q, ReferenceFrame::WorldAligned); }) == 0);
      CHECK(allocations([&] { disturbanceJacobian(m, d, ws, q); }) == 0);
      CHECK(allocations([&] { schurComplement(m, d, ws, q); }) == 0);
      CHECK(allocations([&] { factorReducedInertia(ws); }) == 0);
      CHECK(allocations([&] { generalizedJacobians(m, d, ws, q); }) == 0);
      CHECK(allocations([&] { reducedBias(m, d, ws, q, v); }) == 0);
      CHECK(allocations([&] { reducedOperators(m, d, ws, q, v); }) == 0);
      CHECK(allocations([&] { reducedForwardDynamics(ws, ta, tp, fe); }) == 0);
      CHECK(allocations([&] { reducedForwardDynamics(ws, ta, tp); }) == 0);
      CHECK(allocations([&] { reducedInverseDynamics(ws, ta, tp, fe); }) == 0);
      CHECK(allocations([&] { reducedInverseDynamics(ws, ta, tp); }) == 0);
      CHECK(allocations([&] { reducedPassiveForces(ws, tp, ta, fe); }) == 0);
      CHECK(allocations([&] { passiveVelocityFromMomentum(ws, ta, h); }) == 0);
      CHECK(allocations([&] { frameTwistsFromMomentum(ws, ta, h); }) == 0);
      CHECK(allocations([&] { generalizedJacobian(m, d, ws, f, ReferenceFrame::Local, Jf); }) == 0);
      CHECK(allocations([&] { (void)reactionNullSpace(ws); }) == 0);
      CHECK(allocations([&] { (void)inverseReducedInertia(ws); }) == 0);
      CHECK(allocations([&] { (void)inverseGeneralizedInertia(ws); }) == 0);
      CHECK(allocations([&] { (void)operationalSpaceInverseInertia(ws); }) == 0);
      // the stamp of the position stage: the same q again skips the composite-inertia pass, a new q or a crba in
      // between runs it; neither allocates
      const VectorX<S> q2 = r.config(m);
      CHECK(allocations([&] {
              schurComplement(m, d, ws, q2);
              generalizedJacobians(m, d, ws, q2, ReferenceFrame::WorldAligned);
              reducedInertia(m, d, ws, q2);
              reducedBias(m, d, ws, q2, v);
            }) == 0);
      CHECK(allocations([&] {
              (void)crba(m, d, q);
              reducedOperators(m, d, ws, q2, v);
            }) == 0);
    }
  }
}

TEST_CASE("closed-chain calls do not allocate", "[allocation][cooperative]") {
  for (BaseMode mode : {BaseMode::Fixed, BaseMode::Mobile, BaseMode::FreeFloating, BaseMode::Flexible}) {
    test::RandomTree<S> r(1000 + static_cast<int>(mode));
    models::SpaceRobotOptions o;
    o.arms = 2;
    o.base = mode;
    o.gravity = Vector3<S>(0, 0, -9.81);
    const Model<S> m = models::spaceRobot<S>(o);
    const std::vector<Grasp<S>> grasps{{m.frameId("arm1_ee"), r.transform()}, {m.frameId("arm2_ee"), r.transform()}};
    const RigidInertia<S> I = r.inertia(1, 10);
    const CooperativeSystem<S> sys(m, RigidObject<S>{I.mass, I.com(), I.inertiaAboutCom()}, grasps);
    Data<S> d(m);
    ClosedChainWorkspace<S> ws(sys);
    const VectorX<S> q = r.config(m), v = r.velocity(m), tau = r.velocity(m);
    INFO("base mode " << toString(mode));
    closedChainForwardDynamics(sys, d, ws, q, v, tau);
    // the singular fallback's eigendecomposition may allocate (said in workspace.hpp); the regular path may not
    REQUIRE_FALSE(ws.singular);
    CHECK(allocations([&] { closedChainForwardDynamics(sys, d, ws, q, v, tau); }) == 0);
    ws.settings.kp = 100;
    ws.settings.kd = 20;
    CHECK(allocations([&] { closedChainForwardDynamics(sys, d, ws, q, v, tau); }) == 0);
    CHECK(allocations([&] { graspInverseInertia(sys, d, ws); }) == 0);
    CHECK(allocations([&] { graspWrenchResponse(sys, d, ws, ws.fe); }) == 0);
    // cooperative inverse dynamics and the constraint projections (regular paths)
    CooperativeInverseWorkspace<S> iw(sys);
    const VectorX<S> f_int = sys.internalWrenchBasis() * VectorX<S>::Ones(6);
    const VectorX<S> tau_p = VectorX<S>::Zero(iw.np);
    const Motion<S> Vdot_o = r.motion();
    cooperativeInverseDynamics(sys, d, iw, q, v, Vdot_o, f_int, tau_p);
    REQUIRE_FALSE(iw.singular);
    CHECK(allocations([&] { cooperativeInverseDynamics(sys, d, iw, q, v, Vdot_o, f_int, tau_p); }) == 0);
    GraspConstraintWorkspace<S> cw(sys);
    VectorX<S> q_proj = q, v_proj = v;
    CHECK(allocations([&] { graspErrors(sys, d, cw, q, v); }) == 0);
    CHECK(allocations([&] { (void)projectConfiguration(sys, d, cw, q_proj); }) == 0);
    CHECK(allocations([&] { projectVelocity(sys, d, cw, q_proj, v_proj); }) == 0);
  }
}
