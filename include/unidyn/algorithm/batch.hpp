#pragma once
/// Many states per call, for Monte-Carlo runs and MPC rollouts: ABA, RNEA and CRBA over a batch of states, four at a
/// time in the lanes of a Packet4 (spatial/packet.hpp) through the same templates as one state in double — the
/// model cast once to Packet4 (Model::cast), the states' columns packed lane by lane, the results unpacked. A last
/// group of fewer than four states fills its spare lanes with its last state (computed, not returned).
///
/// States are columns: Q is nq × n, V, T, Qdd nv × n; the result (nv × n, or n matrices nv × nv for CRBA) is
/// resized only when its size differs, so a call with sized outputs allocates nothing. The results are the
/// single-state algorithms' to rounding (the lanes run the same operations; the compiler may contract a product and
/// a sum differently in the two), checked in tests/test_batch.cpp.

#include <algorithm>
#include <string>
#include <vector>

#include "unidyn/algorithm/aba.hpp"
#include "unidyn/algorithm/crba.hpp"
#include "unidyn/algorithm/rnea.hpp"
#include "unidyn/spatial/packet.hpp"

namespace unidyn {

/// The model in Packet4 and its buffers: built once per model (a Model<double>::cast and a Data), then read by
/// every batch call.
struct BatchWorkspace {
  explicit BatchWorkspace(const Model<double>& m)
      : model(m.cast<Packet4>()), data(model), q(m.nq()), v(m.nv()), u(m.nv()) {}
  Model<Packet4> model;
  Data<Packet4> data;
  VectorX<Packet4> q, v, u;  // one group's states, packed: q (nq), v and the third argument (τ or q̈) (nv)
};

namespace detail {
template <typename D>
void checkBatchInput(const char* who, const char* what, const Eigen::MatrixBase<D>& X, Index rows, Index n) {
  if (X.rows() != rows || X.cols() != n)
    throw ModelError(std::string("unidyn: ") + who + ": " + what + " is " + std::to_string(X.rows()) + " × " +
                     std::to_string(X.cols()) + ", expected " + std::to_string(rows) + " × " + std::to_string(n) +
                     " (one column per state)");
}

// Columns c0 .. c0 + 3 of X into the lanes of out (columns past X's last repeat it).
template <typename D>
void packLanes(const Eigen::MatrixBase<D>& X, Index c0, VectorX<Packet4>& out) {
  const Index n = X.cols();
  for (int l = 0; l < Packet4::kLanes; ++l) {
    const Index c = std::min<Index>(c0 + l, n - 1);
    for (Index r = 0; r < X.rows(); ++r) out[r].lane(l) = X(r, c);
  }
}

// The lanes of x into columns c0 .. of out, as many as out has.
template <typename D>
void unpackLanes(const VectorX<Packet4>& x, Index c0, Eigen::MatrixBase<D>& out) {
  const Index lanes = std::min<Index>(Packet4::kLanes, out.cols() - c0);
  for (int l = 0; l < lanes; ++l)
    for (Index r = 0; r < x.size(); ++r) out(r, c0 + l) = x[r][l];
}

template <typename Q, typename V, typename U>
Index checkBatch(const char* who, const char* third, const BatchWorkspace& ws, const Eigen::MatrixBase<Q>& Qs,
                 const Eigen::MatrixBase<V>* Vs, const Eigen::MatrixBase<U>* Us) {
  const Index n = Qs.cols();
  checkBatchInput(who, "Q", Qs, ws.model.nq(), n);
  if (Vs) checkBatchInput(who, "V", *Vs, ws.model.nv(), n);
  if (Us) checkBatchInput(who, third, *Us, ws.model.nv(), n);
  return n;
}

// A vector-valued algorithm (ABA, RNEA) over the columns: group by group, packed, run, unpacked into Out (nv × n).
template <typename Q, typename V, typename U, typename Run>
const MatrixX<double>& vectorBatch(const char* who, const char* third, BatchWorkspace& ws, const Eigen::MatrixBase<Q>& Qs,
                                   const Eigen::MatrixBase<V>& Vs, const Eigen::MatrixBase<U>& Us, MatrixX<double>& Out,
                                   Run run) {
  const Index n = checkBatch(who, third, ws, Qs, &Vs, &Us);
  if (Out.rows() != ws.model.nv() || Out.cols() != n) Out.resize(ws.model.nv(), n);
  for (Index c0 = 0; c0 < n; c0 += Packet4::kLanes) {
    packLanes(Qs, c0, ws.q);
    packLanes(Vs, c0, ws.v);
    packLanes(Us, c0, ws.u);
    unpackLanes(run(), c0, Out);
  }
  return Out;
}
}  // namespace detail

/// q̈ of every state (column) by ABA, into Qdd (nv × n): Q nq × n, V and T nv × n.
template <typename Q, typename V, typename T>
const MatrixX<double>& abaBatch(BatchWorkspace& ws, const Eigen::MatrixBase<Q>& Qs, const Eigen::MatrixBase<V>& Vs,
                                const Eigen::MatrixBase<T>& Ts, MatrixX<double>& Qdd) {
  return detail::vectorBatch("abaBatch", "T", ws, Qs, Vs, Ts, Qdd,
                             [&ws]() -> const VectorX<Packet4>& { return aba(ws.model, ws.data, ws.q, ws.v, ws.u); });
}

/// τ of every state (column) by RNEA, into Tau (nv × n): Q nq × n, V and Qdd nv × n.
template <typename Q, typename V, typename A>
const MatrixX<double>& rneaBatch(BatchWorkspace& ws, const Eigen::MatrixBase<Q>& Qs, const Eigen::MatrixBase<V>& Vs,
                                 const Eigen::MatrixBase<A>& As, MatrixX<double>& Tau) {
  return detail::vectorBatch("rneaBatch", "Qdd", ws, Qs, Vs, As, Tau,
                             [&ws]() -> const VectorX<Packet4>& { return rnea(ws.model, ws.data, ws.q, ws.v, ws.u); });
}

/// M(q) of every state (column of Q, nq × n) by CRBA, into M[k] (nv × nv, both triangles).
template <typename Q>
const std::vector<MatrixX<double>>& crbaBatch(BatchWorkspace& ws, const Eigen::MatrixBase<Q>& Qs,
                                              std::vector<MatrixX<double>>& M) {
  const Index n = detail::checkBatch<Q, Q, Q>("crbaBatch", "", ws, Qs, nullptr, nullptr);
  const Index nv = ws.model.nv();
  if (M.size() != static_cast<size_t>(n)) M.resize(static_cast<size_t>(n));
  for (MatrixX<double>& Mk : M)
    if (Mk.rows() != nv || Mk.cols() != nv) Mk.resize(nv, nv);
  for (Index c0 = 0; c0 < n; c0 += Packet4::kLanes) {
    detail::packLanes(Qs, c0, ws.q);
    const MatrixX<Packet4>& Mp = crba(ws.model, ws.data, ws.q);
    // each entry read once, into the group's matrices (a lane at a time read the 32-byte entries four times over)
    const int lanes = static_cast<int>(std::min<Index>(Packet4::kLanes, n - c0));
    double* out[Packet4::kLanes];
    for (int l = 0; l < lanes; ++l) out[l] = M[static_cast<size_t>(c0 + l)].data();
    for (Index e = 0; e < nv * nv; ++e) {
      const Packet4& x = Mp.data()[e];
      for (int l = 0; l < lanes; ++l) out[l][e] = x[l];
    }
  }
  return M;
}

}  // namespace unidyn
