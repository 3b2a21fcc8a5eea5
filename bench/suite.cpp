// unidyn's side of the suite, the collector and the report formats.

#include "suite.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <thread>
#include <random>
#include <sstream>
#include <stdexcept>

#include "median.hpp"
#include "unidyn/algorithm/aba.hpp"
#include "unidyn/algorithm/crba.hpp"
#include "unidyn/algorithm/ltdl.hpp"
#include "unidyn/algorithm/batch.hpp"
#include "unidyn/algorithm/reduced.hpp"
#include "unidyn/algorithm/rnea.hpp"
#include "unidyn/model/configuration.hpp"
#include "unidyn/reference/reduced.hpp"

namespace unidyn::bench {

const std::vector<Algorithm>& allAlgorithms() {
  static const std::vector<Algorithm> all{Algorithm::ABA,           Algorithm::RNEA,      Algorithm::CRBA,
                                          Algorithm::Schur,         Algorithm::SchurExplicit, Algorithm::FdReduced,
                                          Algorithm::FdCrba,        Algorithm::GenJacobian,   Algorithm::AbaBatch,
                                          Algorithm::RneaBatch,     Algorithm::CrbaBatch};
  return all;
}
const std::vector<Algorithm>& standardAlgorithms() {
  static const std::vector<Algorithm> standard{Algorithm::ABA, Algorithm::RNEA, Algorithm::CRBA};
  return standard;
}
const std::vector<Algorithm>& schurAlgorithms() {
  static const std::vector<Algorithm> schur{Algorithm::Schur,  Algorithm::SchurExplicit, Algorithm::FdReduced,
                                            Algorithm::FdCrba, Algorithm::ABA,           Algorithm::GenJacobian};
  return schur;
}
const std::vector<Algorithm>& batchAlgorithms() {
  static const std::vector<Algorithm> batch{Algorithm::ABA,      Algorithm::RNEA,      Algorithm::CRBA,
                                            Algorithm::AbaBatch, Algorithm::RneaBatch, Algorithm::CrbaBatch};
  return batch;
}

const char* toString(Algorithm a) {
  switch (a) {
    case Algorithm::ABA: return "ABA";
    case Algorithm::RNEA: return "RNEA";
    case Algorithm::CRBA: return "CRBA";
    case Algorithm::Schur: return "SCHUR";
    case Algorithm::SchurExplicit: return "SCHUR_EXPLICIT";
    case Algorithm::FdReduced: return "FD_REDUCED";
    case Algorithm::FdCrba: return "FD_CRBA";
    case Algorithm::GenJacobian: return "GJAC";
    case Algorithm::AbaBatch: return "ABA_BATCH";
    case Algorithm::RneaBatch: return "RNEA_BATCH";
    case Algorithm::CrbaBatch: return "CRBA_BATCH";
  }
  return "?";
}

namespace {
std::string lowerCase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}
}  // namespace

std::string algorithmNames() {
  std::string names;
  for (Algorithm a : allAlgorithms()) names += (names.empty() ? "" : ", ") + lowerCase(toString(a));
  return names;
}

Algorithm parseAlgorithm(const std::string& name) {
  for (Algorithm a : allAlgorithms())
    if (lowerCase(name) == lowerCase(toString(a))) return a;
  throw std::invalid_argument("unknown algorithm '" + name + "' (expected one of " + algorithmNames() + ")");
}

States randomStates(const Model<double>& model, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  States s;
  Data<double> data(model);
  for (int k = 0; k < count; ++k) {
    s.q.push_back(randomConfiguration(model, rng));
    s.v.push_back(VectorX<double>::NullaryExpr(model.nv(), [&] { return U(rng); }));
    s.qdd.push_back(VectorX<double>::NullaryExpr(model.nv(), [&] { return U(rng); }));
    s.tau.push_back(rnea(model, data, s.q.back(), s.v.back(), s.qdd.back()));
  }
  return s;
}

void configure(benchmark::internal::Benchmark* b, const Options& options) {
  b->Unit(benchmark::kNanosecond);
  if (options.min_time > 0) b->MinTime(options.min_time);
  if (options.repetitions > 0) b->Repetitions(options.repetitions)->ReportAggregatesOnly(true);
}

namespace {

// The default partition's split of a generalized force: the base's part (τp = fb) and the joints' (T).
struct SplitForces {
  std::vector<VectorX<double>> tau_p, tau_a;
};

// FD_CRBA's factor and solve on their own, beside it (console and JSON only: the table's rows are the Algorithm
// set). The factor is timed on the first state's M, formed once outside the loop: it copies data.M into data.LD
// each call, so every call does the whole work (the flop count does not depend on q).
void registerLtdlParts(const BenchModel& bm, const std::shared_ptr<const States>& states, const Options& options) {
  const auto model = bm.model;
  for (const char* part : {"LTDL_FACTOR", "LTDL_SOLVE"}) {
    const bool factor = std::string(part) == "LTDL_FACTOR";
    const std::string name = std::string(part) + "/" + bm.name + "/unidyn";
    benchmark::internal::Benchmark* b =
        benchmark::RegisterBenchmark(name.c_str(), [model, states, factor](benchmark::State& st) {
          const Model<double>& m = *model;
          Data<double> data(m);
          const States& s = *states;
          crba(m, data, s.q.front());
          ltdlFactor(m, data);
          if (factor)
            timeLoop(st, s.q.size(), m.nv(), [&](size_t) {
              ltdlFactor(m, data);
              benchmark::DoNotOptimize(data.LD.data());
            });
          else
            timeLoop(st, s.q.size(), m.nv(), [&](size_t k) {
              data.qdd_crba = s.tau[k];
              ltdlSolveInPlace(m, data, data.qdd_crba);
              benchmark::DoNotOptimize(data.qdd_crba.data());
            });
        });
    configure(b, options);
  }
}

void registerUnidyn(const BenchModel& bm, const std::shared_ptr<const States>& states, Algorithm a,
                    const Options& options) {
  const std::string name = std::string(toString(a)) + "/" + bm.name + "/unidyn";
  const auto model = bm.model;
  benchmark::internal::Benchmark* b = benchmark::RegisterBenchmark(name.c_str(), [model, states, a](benchmark::State& st) {
    const Model<double>& m = *model;
    Data<double> data(m);
    const States& s = *states;
    const auto reduced = [&]() -> std::unique_ptr<ReducedWorkspace<double>> {
      try {
        return std::make_unique<ReducedWorkspace<double>>(m, Partition<double>(m));
      } catch (const std::exception& e) {
        st.SkipWithError(e.what());  // no active DoF (nv = 0, or a free base without joints): nothing to reduce onto
        return nullptr;
      }
    };
    switch (a) {
      case Algorithm::ABA:
        timeLoop(st, s.q.size(), m.nv(), [&](size_t k) {
          benchmark::DoNotOptimize(aba(m, data, s.q[k], s.v[k], s.tau[k]).data());
        });
        break;
      case Algorithm::RNEA:
        timeLoop(st, s.q.size(), m.nv(), [&](size_t k) {
          benchmark::DoNotOptimize(rnea(m, data, s.q[k], s.v[k], s.qdd[k]).data());
        });
        break;
      case Algorithm::CRBA:
        timeLoop(st, s.q.size(), m.nv(), [&](size_t k) { benchmark::DoNotOptimize(crba(m, data, s.q[k]).data()); });
        break;
      case Algorithm::Schur: {
        const auto ws = reduced();
        if (!ws) break;
        timeLoop(st, s.q.size(), m.nv(), [&](size_t k) {
          schurComplement(m, data, *ws, s.q[k]);
          benchmark::DoNotOptimize(ws->M.data());
        });
        break;
      }
      case Algorithm::SchurExplicit:
        if (!reduced()) break;
        timeLoop(st, s.q.size(), m.nv(), [&](size_t k) {
          const MatrixX<double> M = reference::denseSchurComplement(m, s.q[k]);
          benchmark::DoNotOptimize(M.data());
        });
        break;
      case Algorithm::FdReduced: {
        const auto ws = reduced();
        if (!ws) break;
        SplitForces f;
        for (const VectorX<double>& tau : s.tau) {
          f.tau_p.emplace_back(ws->np);
          f.tau_a.emplace_back(ws->na);
          ws->partition.split(tau, f.tau_p.back(), f.tau_a.back());
        }
        timeLoop(st, s.q.size(), m.nv(), [&](size_t k) {
          schurComplement(m, data, *ws, s.q[k]);
          factorReducedInertia(*ws);
          reducedBias(m, data, *ws, s.q[k], s.v[k]);
          reducedForwardDynamics(*ws, f.tau_a[k], f.tau_p[k]);
          benchmark::DoNotOptimize(ws->qdd_a.data());
          benchmark::DoNotOptimize(ws->vdot_p.data());
        });
        break;
      }
      case Algorithm::FdCrba:
        // crba, nonLinearEffects, the tree-sparse L^T D L of the whole (6 + d) system and its solve
        timeLoop(st, s.q.size(), m.nv(), [&](size_t k) {
          benchmark::DoNotOptimize(forwardDynamicsCrba(m, data, s.q[k], s.v[k], s.tau[k]).data());
        });
        break;
      case Algorithm::GenJacobian: {
        const auto ws = reduced();
        if (!ws) break;
        timeLoop(st, s.q.size(), m.nv(), [&](size_t k) {
          generalizedJacobians(m, data, *ws, s.q[k], ReferenceFrame::Local);
          benchmark::DoNotOptimize(ws->J.data());
        });
        st.counters["frames"] = static_cast<double>(ws->m);
        break;
      }
      case Algorithm::AbaBatch:
      case Algorithm::RneaBatch:
      case Algorithm::CrbaBatch: {
        // the states as columns, a call per group of four (one Packet4): the time per call over four is per state
        const Index n = static_cast<Index>(s.q.size()), lanes = Packet4::kLanes;
        const Index groups = (n + lanes - 1) / lanes;
        MatrixX<double> Q(m.nq(), n), V(m.nv(), n), U(m.nv(), n);
        for (Index k = 0; k < n; ++k) {
          Q.col(k) = s.q[static_cast<size_t>(k)];
          V.col(k) = s.v[static_cast<size_t>(k)];
          U.col(k) = a == Algorithm::AbaBatch ? s.tau[static_cast<size_t>(k)] : s.qdd[static_cast<size_t>(k)];
        }
        BatchWorkspace ws(m);
        // outputs sized once: one set for the full groups, one for a last, shorter group (resizing one set between
        // the two would allocate)
        const Index last = n - (groups - 1) * lanes;
        MatrixX<double> out_full(m.nv(), lanes), out_last(m.nv(), last);
        std::vector<MatrixX<double>> M_full(static_cast<size_t>(lanes), MatrixX<double>(m.nv(), m.nv())),
            M_last(static_cast<size_t>(last), MatrixX<double>(m.nv(), m.nv()));
        timeLoop(st, static_cast<size_t>(groups), m.nv(), [&](size_t g) {
          const Index c0 = static_cast<Index>(g) * lanes, w = std::min(lanes, n - c0);
          MatrixX<double>& out = w == lanes ? out_full : out_last;
          std::vector<MatrixX<double>>& M = w == lanes ? M_full : M_last;
          if (a == Algorithm::AbaBatch) abaBatch(ws, Q.middleCols(c0, w), V.middleCols(c0, w), U.middleCols(c0, w), out);
          else if (a == Algorithm::RneaBatch) rneaBatch(ws, Q.middleCols(c0, w), V.middleCols(c0, w), U.middleCols(c0, w), out);
          else crbaBatch(ws, Q.middleCols(c0, w), M);
          benchmark::DoNotOptimize(out.data());
          benchmark::DoNotOptimize(M.data());
        });
        st.counters["states_per_call"] = static_cast<double>(lanes);
        break;
      }
    }
    st.counters["data_bytes"] = static_cast<double>(data.bytes());
  });
  configure(b, options);
  if (a == Algorithm::FdCrba) registerLtdlParts(bm, states, options);
}

}  // namespace

void registerBenchmarks(const std::vector<BenchModel>& models, const Options& options) {
  const bool with_pinocchio = options.pinocchio && pinocchioAvailable();
  for (const BenchModel& bm : models) {
    const auto states = std::make_shared<const States>(randomStates(*bm.model, options.states, options.seed));
    for (Algorithm a : options.algorithms) {
      // side by side, so both see the same moment of a noisy machine
      registerUnidyn(bm, states, a, options);
      if (with_pinocchio) registerPinocchio(bm, *states, a, options);
    }
  }
}

namespace {

// The median of the positive entries of xs (the middle two's mean for an even count); −1 when there is none.
double medianOfPositive(std::vector<double> xs) {
  xs.erase(std::remove_if(xs.begin(), xs.end(), [](double x) { return !(x > 0); }), xs.end());
  if (xs.empty()) return -1;
  std::sort(xs.begin(), xs.end());
  const size_t n = xs.size();
  return n % 2 ? xs[n / 2] : 0.5 * (xs[n / 2 - 1] + xs[n / 2]);
}

// One model's rounds as one row per algorithm: the rounds held, the median of each time, Pinocchio's convention
// (and allocations) of the round closest to its median; unidyn's allocations the most any round made.
std::vector<Row> mergeRounds(const std::vector<std::vector<Row>>& rounds) {
  std::vector<Row> out;
  for (const Row& first : rounds.front()) {
    Row row = first;
    std::vector<const Row*> same;
    for (const std::vector<Row>& round : rounds)
      for (const Row& r : round)
        if (r.algorithm == first.algorithm) same.push_back(&r);
    for (const Row* r : same) row.rounds.push_back({r->unidyn_ns, r->pinocchio_ns, r->pinocchio_urdf_ns});
    const auto median = [&](double Row::Round::*field) {
      std::vector<double> xs;
      for (const Row::Round& r : row.rounds) xs.push_back(r.*field);
      return medianOfPositive(xs);
    };
    const auto closest = [&](double Row::*field, double m) {
      const Row* best = nullptr;
      for (const Row* r : same)
        if (r->*field > 0 && (!best || std::abs(r->*field - m) < std::abs(best->*field - m))) best = r;
      return best;
    };
    for (const Row* r : same) row.unidyn_allocs = std::max(row.unidyn_allocs, r->unidyn_allocs);
    row.unidyn_ns = median(&Row::Round::unidyn_ns);
    row.pinocchio_ns = median(&Row::Round::pinocchio_ns);
    row.pinocchio_urdf_ns = median(&Row::Round::pinocchio_urdf_ns);
    if (const Row* r = closest(&Row::pinocchio_ns, row.pinocchio_ns))
      row.pinocchio_variant = r->pinocchio_variant, row.pinocchio_allocs = r->pinocchio_allocs;
    if (const Row* r = closest(&Row::pinocchio_urdf_ns, row.pinocchio_urdf_ns))
      row.pinocchio_urdf_variant = r->pinocchio_urdf_variant;
    out.push_back(std::move(row));
  }
  return out;
}

double roundsRatio(const std::vector<Row::Round>& rounds, double Row::Round::*other) {
  std::vector<double> xs;
  for (const Row::Round& r : rounds)
    xs.push_back(r.unidyn_ns > 0 && r.*other > 0 ? r.unidyn_ns / r.*other : -1);
  return medianOfPositive(xs);
}

}  // namespace

double Row::ratio() const {
  if (rounds.size() > 1) return roundsRatio(rounds, &Round::pinocchio_ns);
  return unidyn_ns > 0 && pinocchio_ns > 0 ? unidyn_ns / pinocchio_ns : -1;
}

double Row::urdfRatio() const {
  if (rounds.size() > 1) return roundsRatio(rounds, &Round::pinocchio_urdf_ns);
  return unidyn_ns > 0 && pinocchio_urdf_ns > 0 ? unidyn_ns / pinocchio_urdf_ns : -1;
}

bool alternatesRounds(const Options& options) {
  return options.pinocchio && pinocchioAvailable() && options.repetitions > 1;
}

std::vector<Row> timeModelByModel(const std::vector<BenchModel>& models, const Options& options,
                                  benchmark::BenchmarkReporter* display, std::vector<std::string>& notes) {
  const bool with_pinocchio = options.pinocchio && pinocchioAvailable();
  const bool alternate = alternatesRounds(options);
  Options once = options;
  if (alternate) once.repetitions = 1;
  const auto note = [&](std::string n) {
    if (std::find(notes.begin(), notes.end(), n) == notes.end()) notes.push_back(std::move(n));
  };
  std::vector<Row> rows;
  for (const BenchModel& model : models) {
    const std::vector<BenchModel> one{model};
    std::vector<std::vector<Row>> rounds;
    for (int k = 0; k < (alternate ? options.repetitions : 1); ++k) {
      registerBenchmarks(one, once);
      Collector collector(display);
      benchmark::RunSpecifiedBenchmarks(&collector);
      benchmark::ClearRegisteredBenchmarks();
      std::vector<Row> model_rows = collector.rows(one);
      if (model_rows.empty()) break;
      if (with_pinocchio && options.pinocchio_urdf)
        for (std::string& n : addPinocchioUrdf(model_rows, one, once)) note(std::move(n));
      rounds.push_back(std::move(model_rows));
    }
    if (rounds.empty()) continue;
    const std::vector<Row> model_rows = alternate ? mergeRounds(rounds) : rounds.front();
    rows.insert(rows.end(), model_rows.begin(), model_rows.end());
  }
  return rows;
}

std::size_t dataBytes(const Data<double>& data) { return data.bytes(); }

// ---- collecting ------------------------------------------------------------------------------------------------

bool Collector::ReportContext(const Context& context) { return forward_ ? forward_->ReportContext(context) : true; }

void Collector::ReportRuns(const std::vector<Run>& runs) {
  for (const Run& r : runs) {
    const auto held = samples_.find(r.run_name.function_name);
    if (!replacesHeld(r, held != samples_.end() && held->second.median)) continue;
    Sample& s = samples_[r.run_name.function_name];
    s.median = isMedian(r);
    s.ns = r.GetAdjustedCPUTime();  // ns (configure() sets the unit); CPU time: preemption by other jobs left out
    const auto per = r.counters.find("states_per_call");  // a batch call: its time per state
    if (per != r.counters.end() && per->second.value > 0) s.ns /= per->second.value;
    const auto it = r.counters.find("allocs");
    s.allocs = it == r.counters.end() ? -1.0 : it->second.value;
  }
  if (forward_) forward_->ReportRuns(runs);
}

void Collector::Finalize() {
  if (forward_) forward_->Finalize();
}

std::vector<Row> Collector::rows(const std::vector<BenchModel>& models) const {
  std::vector<Row> out;
  for (const BenchModel& bm : models) {
    const Data<double> data(*bm.model);
    Index active = -1;
    try {
      active = Partition<double>(*bm.model).na();
    } catch (const std::exception&) {  // no active DoF: left at −1
    }
    for (Algorithm a : allAlgorithms()) {
      const std::string prefix = std::string(toString(a)) + "/" + bm.name + "/";
      const auto u = samples_.find(prefix + "unidyn");
      if (u == samples_.end()) continue;
      Row row;
      row.model = bm.name;
      row.algorithm = toString(a);
      row.nv = bm.model->nv();
      row.active_dofs = active;
      row.data_bytes = data.bytes();
      row.unidyn_ns = u->second.ns;
      row.unidyn_allocs = u->second.allocs;
      for (const char* variant : {"pinocchio", "pinocchio_world"}) {
        const auto p = samples_.find(prefix + variant);
        if (p == samples_.end()) continue;
        if (row.pinocchio_ns < 0 || p->second.ns < row.pinocchio_ns) {
          row.pinocchio_ns = p->second.ns;
          row.pinocchio_allocs = p->second.allocs;
          row.pinocchio_variant = std::string(variant) == "pinocchio" ? "LOCAL" : "WORLD";
        }
      }
      out.push_back(row);
    }
  }
  return out;
}

std::vector<ClosedChainRow> Collector::closedChainRows(const std::vector<BenchModel>& models) const {
  std::vector<ClosedChainRow> out;
  const auto median = [this](const std::string& name) {
    const auto it = samples_.find(name);
    return it == samples_.end() ? -1.0 : it->second.ns;
  };
  for (const BenchModel& bm : models) {
    ClosedChainRow r;
    r.model = bm.name;
    r.nv = bm.model->nv();
    r.grasps = static_cast<Index>(bm.model->endEffectors().size());
    r.unidyn_ns = median("CLOSED_CHAIN/" + bm.name + "/unidyn");
    r.grasp_h_ns = median("GRASP_H/" + bm.name + "/unidyn");
    r.aba_ns = median("ABA/" + bm.name + "/unidyn");
    r.pinocchio_ns = median("CLOSED_CHAIN/" + bm.name + "/pinocchio");
    r.lcaba_ns = median("CLOSED_CHAIN/" + bm.name + "/pinocchio_lcaba");
    out.push_back(r);
  }
  return out;
}

// ---- formats ---------------------------------------------------------------------------------------------------

std::string formatTable(const std::vector<Row>& rows) {
  std::ostringstream os;
  char line[256];
  int w = 4;
  for (const Row& r : rows) w = std::max(w, static_cast<int>(r.algorithm.size()));
  // "Pin. URDF": Pinocchio loaded by its own URDF parser (another process); "Pin. mirror": built from unidyn's
  // model in this process, side by side
  std::snprintf(line, sizeof line, "%-20s %4s %-*s %9s %7s %10s %6s %11s %6s %6s %9s\n", "model", "nv", w, "algo",
                "unidyn ns", "ns/DoF", "Pin. URDF", "ratio", "Pin. mirror", "ratio", "allocs", "Data B");
  os << line;
  for (const Row& r : rows) {
    char pin[32] = "-", ratio[16] = "-", pin_urdf[32] = "-", urdf_ratio[16] = "-", allocs[16] = "n/a";
    if (r.pinocchio_ns > 0) std::snprintf(pin, sizeof pin, "%.0f", r.pinocchio_ns);
    if (r.ratio() > 0) std::snprintf(ratio, sizeof ratio, "%.2f", r.ratio());
    if (r.pinocchio_urdf_ns > 0) std::snprintf(pin_urdf, sizeof pin_urdf, "%.0f", r.pinocchio_urdf_ns);
    if (r.urdfRatio() > 0) std::snprintf(urdf_ratio, sizeof urdf_ratio, "%.2f", r.urdfRatio());
    if (r.unidyn_allocs >= 0) std::snprintf(allocs, sizeof allocs, "%.0f", r.unidyn_allocs);
    std::snprintf(line, sizeof line, "%-20s %4ld %-*s %9.0f %7.1f %10s %6s %11s %6s %6s %9zu\n", r.model.c_str(),
                  static_cast<long>(r.nv), w, r.algorithm.c_str(), r.unidyn_ns,
                  r.unidyn_ns / static_cast<double>(std::max<Index>(r.nv, 1)), pin_urdf, urdf_ratio, pin, ratio,
                  allocs, r.data_bytes);
    os << line;
  }
  return os.str();
}

std::string formatJson(const std::vector<Row>& rows, const std::string& flags) {
  nlohmann::json j;
  j["flags"] = flags;
  j["pinocchio"] = pinocchioAvailable() ? nlohmann::json(pinocchioVersion()) : nlohmann::json(nullptr);
  j["time"] = "median CPU time per call, ns";
  j["ratio"] = "unidyn / Pinocchio; where a row has rounds (repetitions alternated between the two), the median of "
               "each round's ratio";
  j["cpu"] = cpuName();
  nlohmann::json list = nlohmann::json::array();
  auto num = [](double x) { return x < 0 ? nlohmann::json(nullptr) : nlohmann::json(x); };
  for (const Row& r : rows) {
    list.push_back({{"model", r.model},
                    {"algorithm", r.algorithm},
                    {"nv", r.nv},
                    {"active_dofs", r.active_dofs < 0 ? nlohmann::json(nullptr) : nlohmann::json(r.active_dofs)},
                    {"data_bytes", r.data_bytes},
                    {"unidyn_ns", num(r.unidyn_ns)},
                    {"ns_per_dof", num(r.unidyn_ns / static_cast<double>(std::max<Index>(r.nv, 1)))},
                    {"pinocchio_ns", num(r.pinocchio_ns)},
                    {"pinocchio_convention", r.pinocchio_variant.empty() ? nlohmann::json(nullptr)
                                                                         : nlohmann::json(r.pinocchio_variant)},
                    {"ratio", num(r.ratio())},
                    {"pinocchio_urdf_ns", num(r.pinocchio_urdf_ns)},
                    {"pinocchio_urdf_convention", r.pinocchio_urdf_variant.empty()
                                                      ? nlohmann::json(nullptr)
                                                      : nlohmann::json(r.pinocchio_urdf_variant)},
                    {"urdf_ratio", num(r.urdfRatio())},
                    {"unidyn_allocs_per_call", num(r.unidyn_allocs)},
                    {"pinocchio_allocs_per_call", num(r.pinocchio_allocs)}});
    if (!r.rounds.empty()) {
      nlohmann::json rounds = nlohmann::json::array();
      for (const Row::Round& k : r.rounds)
        rounds.push_back({{"unidyn_ns", num(k.unidyn_ns)},
                          {"pinocchio_ns", num(k.pinocchio_ns)},
                          {"pinocchio_urdf_ns", num(k.pinocchio_urdf_ns)}});
      list.back()["rounds"] = rounds;
    }
  }
  j["results"] = list;
  return j.dump(2) + "\n";
}

std::string cpuName() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos) {
      std::string name = line.substr(line.find(':') + 1);
      name.erase(0, name.find_first_not_of(' '));
      return name + " (" + std::to_string(std::thread::hardware_concurrency()) + " logical CPUs)";
    }
  return "unknown CPU";
}

std::string buildFlags() {
#ifdef UNIDYN_BENCH_FLAGS
  return UNIDYN_BENCH_FLAGS;
#else
  return "";
#endif
}

}  // namespace unidyn::bench
