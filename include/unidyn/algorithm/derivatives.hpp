#pragma once
/// Derivatives of the forward dynamics by forward-mode automatic differentiation through the scalar template: the
/// same aba (or forwardDynamics, or reducedForwardDynamics) run on a Model<AD> (Model::cast), with AD =
/// Eigen::AutoDiffScalar, each input carrying unit derivatives along a batch of directions.
///
///   abaDerivatives              ∂q̈/∂q, ∂q̈/∂v, ∂q̈/∂τ of aba (τ every generalized force, base wrench first)
///   forwardDynamicsDerivatives  the same with the model's force laws (forwardDynamics: springs, dampers, the
///                               flexible base's Kb, Db), τ = τ_cmd
///   reducedForwardDynamicsDerivatives  ∂q̈_a and ∂v̇_p of reducedForwardDynamics by q, v, T (= τ_a) and τ_p
///
/// ∂/∂q is in the tangent space: the derivative of f(q ⊕ δ) at δ = 0, with ⊕ the model's integrate
/// (configuration.hpp), so quaternion joints, free bases and unbounded angles are differentiated along their own
/// charts (nv columns, as ∂/∂v). A 6-DoF base's columns and rows are those of v: [ω; v] in base coordinates.
///
/// The 3 nv input directions are seeded in batches of the AD scalar's derivative size, kDerivativeBatch for the
/// default (one AD pass of the dynamics per batch: two for the dual-arm space robot's 60 directions). The size is
/// fixed at compile time, and must be: Eigen's AutoDiffScalar gives a constant (a model entry, a Matrix6::Zero())
/// an empty dynamic-size derivative vector and resizes it only where a plain operand meets another, so a sum of two
/// products in which one side is all constants meets a size mismatch (an assertion with assertions on, wrong
/// derivatives without; seen in aba). A fixed-size vector is never empty: constants carry zeros. So no AD scalar
/// allocates, and the Model<AD> is only read (it may be shared between threads); the Data<AD> and every seeded input
/// live in the workspace, made once.

#include "unidyn/algorithm/aba.hpp"
#include "unidyn/algorithm/dynamics.hpp"
#include "unidyn/model/configuration.hpp"
#include "unidyn/reduced/dynamics.hpp"

// after unidyn's own headers: Debian's unsupported/Eigen/AutoDiff does not include Eigen/Core itself
#include <unsupported/Eigen/AutoDiff>

namespace Eigen {
// isinf, isnan, isfinite of an AutoDiffScalar: its value's. Eigen's AutoDiff module has none, and Eigen's numext
// versions find these by argument-dependent lookup: SelfAdjointEigenSolver (through hypot) needs them.
template <typename D>
bool isinf(const AutoDiffScalar<D>& x) { return numext::isinf(x.value()); }
template <typename D>
bool isnan(const AutoDiffScalar<D>& x) { return numext::isnan(x.value()); }
template <typename D>
bool isfinite(const AutoDiffScalar<D>& x) { return numext::isfinite(x.value()); }
}  // namespace Eigen

namespace unidyn {

/// Directions per AD pass of the default AD scalar: its derivatives' fixed size.
inline constexpr int kDerivativeBatch = 32;
/// The default AD scalar: double values, kDerivativeBatch derivatives in a fixed-size vector (no heap allocation).
using AutoDiff = Eigen::AutoDiffScalar<Eigen::Matrix<double, kDerivativeBatch, 1>>;

namespace detail {
// x = value with derivative e_dir (dir in [0, width)) or zero (dir outside).
template <typename AD>
void seedScalar(AD& x, double value, Index width, Index dir) {
  x.value() = value;
  x.derivatives().setZero();
  if (dir >= 0 && dir < width) x.derivatives()[dir] = 1.0;
}

// The buffers every AD pass shares: the seeded q (q0 ⊕ δ), v, and the Data.
template <typename AD>
struct SeededState {
  static_assert(AD::DerType::SizeAtCompileTime != Eigen::Dynamic,
                "unidyn derivatives: the AD scalar's derivative vector must have a fixed size (see derivatives.hpp)");
  explicit SeededState(const Model<AD>& model)
      : width(AD::DerType::SizeAtCompileTime),
        data(model),
        q0(model.nq()),
        dq(model.nv()),
        q(model.nq()),
        v(model.nv()) {
    if (model.nv() == 0) throw ModelError("unidyn: derivatives: the model has no degrees of freedom");
  }
  Index width;
  Data<AD> data;
  VectorX<AD> q0, dq, q, v;  // nq: the point; nv: the tangent displacement δ = 0; nq: q0 ⊕ δ; nv: the velocity

  // Seeds batch [c0, c0 + width) of the directions (δ: 0..nv−1, v: nv..2nv−1, then the caller's 2nv..3nv−1) and forms
  // q = q0 ⊕ δ. The caller seeds its own inputs with direction k − c0 for its k-th.
  template <typename Q, typename V>
  void seed(const Model<AD>& model, const Eigen::MatrixBase<Q>& q_in, const Eigen::MatrixBase<V>& v_in, Index c0) {
    const Index nv = model.nv();
    for (Index k = 0; k < model.nq(); ++k) seedScalar(q0[k], double(q_in[k]), width, -1);
    for (Index k = 0; k < nv; ++k) {
      seedScalar(dq[k], 0.0, width, k - c0);
      seedScalar(v[k], double(v_in[k]), width, nv + k - c0);
    }
    integrate(model, q0, dq, q);
  }
};

// The columns of out (n_in inputs, directions offset + k) that batch c0 holds, from y's derivatives.
template <typename AD, typename Out>
void scatterDerivatives(const VectorX<AD>& y, Index width, Index c0, Index n_in, Index offset, Out& out) {
  for (Index k = 0; k < n_in; ++k) {
    const Index d = offset + k - c0;
    if (d < 0 || d >= width) continue;
    for (Index r = 0; r < y.size(); ++r) {
      out(r, k) = y[r].derivatives()[d];
    }
  }
}

template <typename AD, typename Q, typename V, typename T, typename Dq, typename Dv, typename Dt>
void dynamicsDerivatives(const Model<AD>& model, SeededState<AD>& st, VectorX<AD>& tau_ad, bool force_laws,
                         const Eigen::MatrixBase<Q>& q, const Eigen::MatrixBase<V>& v, const Eigen::MatrixBase<T>& tau,
                         const Eigen::MatrixBase<Dq>& dq_, const Eigen::MatrixBase<Dv>& dv_,
                         const Eigen::MatrixBase<Dt>& dt_, VectorX<double>* qdd) {
  auto& dqdd_dq = const_cast<Eigen::MatrixBase<Dq>&>(dq_);
  auto& dqdd_dv = const_cast<Eigen::MatrixBase<Dv>&>(dv_);
  auto& dqdd_dtau = const_cast<Eigen::MatrixBase<Dt>&>(dt_);
  const Index nv = model.nv();
  if (q.size() != model.nq() || v.size() != nv || tau.size() != nv)
    throw ModelError("unidyn: derivatives: q, v, tau have " + std::to_string(q.size()) + ", " +
                     std::to_string(v.size()) + ", " + std::to_string(tau.size()) + " entries, the model needs nq = " +
                     std::to_string(model.nq()) + ", nv = " + std::to_string(nv));
  if (dqdd_dq.rows() != nv || dqdd_dq.cols() != nv || dqdd_dv.rows() != nv || dqdd_dv.cols() != nv ||
      dqdd_dtau.rows() != nv || dqdd_dtau.cols() != nv)
    throw ModelError("unidyn: derivatives: the three outputs must be nv × nv = " + std::to_string(nv) + " × " +
                     std::to_string(nv));
  for (Index c0 = 0; c0 < 3 * nv; c0 += st.width) {
    st.seed(model, q, v, c0);
    for (Index k = 0; k < nv; ++k) seedScalar(tau_ad[k], double(tau[k]), st.width, 2 * nv + k - c0);
    const VectorX<AD>& y =
        force_laws ? forwardDynamics(model, st.data, st.q, st.v, tau_ad) : aba(model, st.data, st.q, st.v, tau_ad);
    scatterDerivatives(y, st.width, c0, nv, 0, dqdd_dq);
    scatterDerivatives(y, st.width, c0, nv, nv, dqdd_dv);
    scatterDerivatives(y, st.width, c0, nv, 2 * nv, dqdd_dtau);
    if (qdd && c0 == 0)
      for (Index r = 0; r < nv; ++r) (*qdd)[r] = y[r].value();
  }
}
}  // namespace detail

/// Everything abaDerivatives and forwardDynamicsDerivatives need for one Model<AD>: made once (this allocates), no
/// allocation per call with the default AD scalar.
template <typename AD = AutoDiff>
struct DynamicsDerivativesWorkspace {
  explicit DynamicsDerivativesWorkspace(const Model<AD>& model)
      : state(model), tau(model.nv()), qdd(VectorX<double>::Zero(model.nv())) {}
  detail::SeededState<AD> state;
  VectorX<AD> tau;      // nv, the seeded τ
  VectorX<double> qdd;  // nv, q̈ itself at (q, v, τ)
};

/// ∂q̈/∂q (tangent space), ∂q̈/∂v, ∂q̈/∂τ (= M⁻¹) of aba at (q, v, τ), each nv × nv, and q̈ into ws.qdd. model: the
/// Model<double> cast to AD (Model::cast); q: nq, v, tau: nv (double). Throws ModelError for wrong sizes.
template <typename AD, typename Q, typename V, typename T, typename Dq, typename Dv, typename Dt>
void abaDerivatives(const Model<AD>& model, DynamicsDerivativesWorkspace<AD>& ws, const Eigen::MatrixBase<Q>& q,
                    const Eigen::MatrixBase<V>& v, const Eigen::MatrixBase<T>& tau, const Eigen::MatrixBase<Dq>& dqdd_dq,
                    const Eigen::MatrixBase<Dv>& dqdd_dv, const Eigen::MatrixBase<Dt>& dqdd_dtau) {
  detail::dynamicsDerivatives(model, ws.state, ws.tau, false, q, v, tau, dqdd_dq, dqdd_dv, dqdd_dtau, &ws.qdd);
}

/// The same for forwardDynamics: τ_cmd with the model's force laws (spring–damper joints, the flexible base's
/// −Db Vb − Kb Δxb term), so ∂/∂q and ∂/∂v include the springs' and dampers' and ∂q̈/∂τ_cmd is still M⁻¹.
template <typename AD, typename Q, typename V, typename T, typename Dq, typename Dv, typename Dt>
void forwardDynamicsDerivatives(const Model<AD>& model, DynamicsDerivativesWorkspace<AD>& ws,
                                const Eigen::MatrixBase<Q>& q, const Eigen::MatrixBase<V>& v,
                                const Eigen::MatrixBase<T>& tau_cmd, const Eigen::MatrixBase<Dq>& dqdd_dq,
                                const Eigen::MatrixBase<Dv>& dqdd_dv, const Eigen::MatrixBase<Dt>& dqdd_dtau) {
  detail::dynamicsDerivatives(model, ws.state, ws.tau, true, q, v, tau_cmd, dqdd_dq, dqdd_dv, dqdd_dtau, &ws.qdd);
}

/// Everything reducedForwardDynamicsDerivatives needs for one Model<AD> and partition, and its results (the
/// partition's order: a rows for q̈_a, p rows for v̇_p; columns: nv for q and v, na for T, np for τp).
template <typename AD = AutoDiff>
struct ReducedDerivativesWorkspace {
  ReducedDerivativesWorkspace(const Model<AD>& model, const Partition<AD>& partition)
      : state(model),
        reduced(model, partition),
        tau_a(partition.na()),
        tau_p(partition.np()),
        qdd_a(VectorX<double>::Zero(partition.na())),
        vdot_p(VectorX<double>::Zero(partition.np())),
        dqdd_a_dq(MatrixX<double>::Zero(partition.na(), model.nv())),
        dqdd_a_dv(MatrixX<double>::Zero(partition.na(), model.nv())),
        dqdd_a_dtau_a(MatrixX<double>::Zero(partition.na(), partition.na())),
        dqdd_a_dtau_p(MatrixX<double>::Zero(partition.na(), partition.np())),
        dvdot_p_dq(MatrixX<double>::Zero(partition.np(), model.nv())),
        dvdot_p_dv(MatrixX<double>::Zero(partition.np(), model.nv())),
        dvdot_p_dtau_a(MatrixX<double>::Zero(partition.np(), partition.na())),
        dvdot_p_dtau_p(MatrixX<double>::Zero(partition.np(), partition.np())) {}
  detail::SeededState<AD> state;
  ReducedWorkspace<AD> reduced;
  VectorX<AD> tau_a, tau_p;                                       // na, np: the seeded T and τp
  VectorX<double> qdd_a, vdot_p;                                  // the values at (q, v, T, τp)
  MatrixX<double> dqdd_a_dq, dqdd_a_dv, dqdd_a_dtau_a, dqdd_a_dtau_p;  // na × (nv, nv, na, np)
  MatrixX<double> dvdot_p_dq, dvdot_p_dv, dvdot_p_dtau_a, dvdot_p_dtau_p;  // np × (nv, nv, na, np)
};

/// The derivatives of the reduced forward dynamics (reduced/dynamics.hpp: reducedOperators at (q, v), then
/// reducedForwardDynamics(T, τp) without frame wrenches) by q (tangent space), v, T and τp, into ws's matrices; the
/// values into ws.qdd_a and ws.vdot_p. q: nq; v: nv; tau_a: na; tau_p: np (double). Throws ModelError for wrong sizes
/// and where the reduced operators do (Mp or M not positive definite).
template <typename AD, typename Q, typename V, typename Ta, typename Tp>
void reducedForwardDynamicsDerivatives(const Model<AD>& model, ReducedDerivativesWorkspace<AD>& ws,
                                       const Eigen::MatrixBase<Q>& q, const Eigen::MatrixBase<V>& v,
                                       const Eigen::MatrixBase<Ta>& tau_a, const Eigen::MatrixBase<Tp>& tau_p) {
  const Index nv = model.nv(), na = ws.reduced.na, np = ws.reduced.np;
  if (q.size() != model.nq() || v.size() != nv || tau_a.size() != na || tau_p.size() != np)
    throw ModelError("unidyn: reduced derivatives: q, v, tau_a, tau_p have " + std::to_string(q.size()) + ", " +
                     std::to_string(v.size()) + ", " + std::to_string(tau_a.size()) + ", " +
                     std::to_string(tau_p.size()) + " entries, expected nq = " + std::to_string(model.nq()) +
                     ", nv = " + std::to_string(nv) + ", na = " + std::to_string(na) + ", np = " + std::to_string(np));
  detail::SeededState<AD>& st = ws.state;
  for (Index c0 = 0; c0 < 3 * nv; c0 += st.width) {
    st.seed(model, q, v, c0);
    for (Index k = 0; k < na; ++k) detail::seedScalar(ws.tau_a[k], double(tau_a[k]), st.width, 2 * nv + k - c0);
    for (Index k = 0; k < np; ++k) detail::seedScalar(ws.tau_p[k], double(tau_p[k]), st.width, 2 * nv + na + k - c0);
    reducedOperators(model, st.data, ws.reduced, st.q, st.v);
    reducedForwardDynamics(ws.reduced, ws.tau_a, ws.tau_p);
    const VectorX<AD>& a = ws.reduced.qdd_a;
    const VectorX<AD>& p = ws.reduced.vdot_p;
    detail::scatterDerivatives(a, st.width, c0, nv, 0, ws.dqdd_a_dq);
    detail::scatterDerivatives(a, st.width, c0, nv, nv, ws.dqdd_a_dv);
    detail::scatterDerivatives(a, st.width, c0, na, 2 * nv, ws.dqdd_a_dtau_a);
    detail::scatterDerivatives(a, st.width, c0, np, 2 * nv + na, ws.dqdd_a_dtau_p);
    detail::scatterDerivatives(p, st.width, c0, nv, 0, ws.dvdot_p_dq);
    detail::scatterDerivatives(p, st.width, c0, nv, nv, ws.dvdot_p_dv);
    detail::scatterDerivatives(p, st.width, c0, na, 2 * nv, ws.dvdot_p_dtau_a);
    detail::scatterDerivatives(p, st.width, c0, np, 2 * nv + na, ws.dvdot_p_dtau_p);
    if (c0 == 0) {
      for (Index r = 0; r < na; ++r) ws.qdd_a[r] = a[r].value();
      for (Index r = 0; r < np; ++r) ws.vdot_p[r] = p[r].value();
    }
  }
}

}  // namespace unidyn
