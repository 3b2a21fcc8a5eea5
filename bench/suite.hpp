#pragma once
// The benchmark suite shared by `unidyn_benchmarks` (bench/main.cpp) and `unidyn bench` (src/bench.cpp): the
// models, the algorithms, their registration with Google Benchmark (unidyn and, when built with it, Pinocchio on
// the identical model in the same run) and a reporter that collects the medians into ratio rows.
//
// Split in translation units by dependency: models.cpp needs unidyn::urdf (Debian's urdfdom), pinocchio.cpp needs
// Pinocchio's headers (whose prefix also carries another urdfdom and console_bridge): they never meet in one file.

#include <benchmark/benchmark.h>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "unidyn/model/data.hpp"

namespace unidyn {
template <typename S>
class CooperativeSystem;  // cooperative/system.hpp (closed_chain.cpp, pinocchio.cpp)
}  // namespace unidyn

namespace unidyn::bench {

struct BenchModel {
  std::string name;    // "panda", "space_robot_2arms", or the URDF file's stem
  std::string source;  // "built-in" or the URDF path
  BaseMode base = BaseMode::Fixed;
  std::shared_ptr<const Model<double>> model;
};

/// Where example-robot-data's robots are: $UNIDYN_ROBOTS_DIR, else the Pinocchio prefix found at configure time
/// (empty when neither).
std::string robotsDirectory();

/// `what`: a built-in name (space_robot_1arm … space_robot_8arms, or space1 … space8), a robot of
/// example-robot-data (panda, ur5, kinova, baxter, talos: talos_reduced, talos_full: talos_full_v2), or a path
/// to a URDF file. Gravity (0, 0, −9.81) in world coordinates, for every model. Throws with a clear message when
/// the robot or its directory is missing.
BenchModel loadBenchModel(const std::string& what, BaseMode base);

/// The model set: Panda, UR5 and Kinova (continuous joints) fixed, the space robots with 1, 2, 4, 8 arms,
/// Baxter, Talos reduced and Talos full free-floating. Robots whose URDF is not found are left out and named in `missing`.
std::vector<BenchModel> standardModels(std::vector<std::string>* missing = nullptr);
/// The Schur-complement set: the space robots with 1 to 8 arms (7 to 56 active DoFs), Baxter, Talos reduced and
/// Talos full, all free-floating. Robots whose URDF is not found are left out and named in `missing`.
std::vector<BenchModel> schurModels(std::vector<std::string>* missing = nullptr);

/// What is timed. The dynamics: ABA (forward), RNEA (inverse), CRBA (generalized inertia). The Schur-complement
/// solve (algorithm/reduced.hpp, default partition: the base's DoFs passive):
///   SCHUR           form M = Ma − Map^T Mp^{-1} Map by the recursive path (schurComplement)
///                   [Pinocchio: its CRBA, then as its user writes it in Eigen (pinocchio_schur.hpp): the 6 × 6
///                   LLT of Mp, Y = L⁻¹ Map, M = Ma − Yᵀ Y]
///   SCHUR_EXPLICIT  form M by the explicit path, the paper's dense operator products (reference/reduced.hpp)
///   FD_REDUCED      forward dynamics by the reduced M and its Cholesky factor (Eqs. 28, 26)
///                   [Pinocchio: CRBA and nonlinear effects, then that reduction, an LLT of M and the solves]
///   FD_CRBA         forward dynamics by the full (6 + d) generalized inertia, nonlinear effects and its tree-sparse
///                   L^T D L (forwardDynamicsCrba, algorithm/ltdl.hpp)
///                   [Pinocchio: CRBA, nonlinear effects and its tree-sparse Cholesky, cholesky::decompose/solve]
///   GJAC            the generalized Jacobians of every end-effector, J = Jq − Jb JD (Eq. 41; generalizedJacobians)
///                   [Pinocchio: computeJointJacobians, the target's yardstick: J within 2× of its time]
// *Batch: the batch API (algorithm/batch.hpp), four states a call in the lanes of a Packet4; timed per state
enum class Algorithm { ABA, RNEA, CRBA, Schur, SchurExplicit, FdReduced, FdCrba, GenJacobian, AbaBatch, RneaBatch, CrbaBatch };
const std::vector<Algorithm>& allAlgorithms();
const std::vector<Algorithm>& standardAlgorithms();  // ABA, RNEA, CRBA
const std::vector<Algorithm>& schurAlgorithms();     // SCHUR, SCHUR_EXPLICIT, FD_REDUCED, FD_CRBA, ABA, GJAC
const std::vector<Algorithm>& batchAlgorithms();     // ABA, RNEA, CRBA and their *_BATCH
const char* toString(Algorithm a);                   // "ABA", …, "SCHUR_EXPLICIT", …
/// "aba", "rnea", "crba", "schur", "schur_explicit", "fd_reduced", "fd_crba", "gjac", "aba_batch", "rnea_batch",
/// "crba_batch" (any case); throws otherwise
Algorithm parseAlgorithm(const std::string& name);
std::string algorithmNames();  // that list, for messages

struct Options {
  std::vector<Algorithm> algorithms = standardAlgorithms();
  bool pinocchio = true;      // also Pinocchio, when built with it
  bool pinocchio_urdf = true; // also Pinocchio loaded by its own URDF parser (addPinocchioUrdf), when built
  int states = 100;           // random states cycled through (uniform within limits, velocities in [−1, 1])
  double min_time = 0.0;      // seconds per repetition; 0: Google Benchmark's default (or --benchmark_min_time)
  int repetitions = 0;        // 0: Google Benchmark's default (or --benchmark_repetitions)
  unsigned seed = 20261213u;
};

/// The states a benchmark cycles through: random q within limits, v and q̈ uniform in [−1, 1], τ = RNEA(q, v, q̈)
/// (so ABA sees consistent torques).
struct States {
  std::vector<VectorX<double>> q, v, qdd, tau;
};
States randomStates(const Model<double>& model, int count, unsigned seed);

/// Applies the options' time and repetition settings (and nanoseconds) to a registered benchmark.
void configure(benchmark::internal::Benchmark* b, const Options& options);

/// Registers one benchmark per (model, algorithm, library), named "ALGO/model/library". Pinocchio's CRBA and ABA
/// are registered in both of its conventions (library "pinocchio" = LOCAL, "pinocchio_world" = WORLD); ratios use
/// the faster of the two.
void registerBenchmarks(const std::vector<BenchModel>& models, const Options& options);

/// Pinocchio's side (pinocchio.cpp); false when the build has no Pinocchio.
bool pinocchioAvailable();
std::string pinocchioVersion();
void registerPinocchio(const BenchModel& model, const States& states, Algorithm a, const Options& options);

// ---- closed chains (cooperative/): `unidyn_benchmarks --closed` ---------------------------------------------------

/// The closed-chain set: the space robots with 2, 4 and 8 arms, free-floating.
std::vector<BenchModel> closedChainModels();

/// A closed-chain case: every end-effector of the model (model.endEffectors()) grasps one object (20 kg, COM at
/// its origin, 0.5 I kg m² about it): grasp 0 at a placement drawn from the seed, the others placed so that the
/// loops are closed at the first state, whose v is projected onto the velocity constraints (there both libraries
/// solve the same problem: Pinocchio's side is checked against unidyn's at it); the states of randomStates (τ as
/// there: the open chain's torques), and per state the object's pose (world → object) and body twist through
/// grasp 0, which Pinocchio's side gives its free-flyer. The other states are off the loops (the cost does not
/// depend on it: neither side branches on the closure error without Baumgarte gains).
struct ClosedChainCase {
  BenchModel model;
  std::shared_ptr<const CooperativeSystem<double>> system;
  States states;
  std::vector<Transform<double>> X_object;
  std::vector<Motion<double>> V_object;
};
/// Throws where the model has no end-effector.
std::shared_ptr<const ClosedChainCase> makeClosedChainCase(const BenchModel& bm, const Options& options);

/// Registers (closed_chain.cpp), per model, named "ALGO/model/library":
///   CLOSED_CHAIN/…/unidyn           closedChainForwardDynamics (open-chain forwardDynamics, H, the fe solve,
///                                   the wrench response)
///   GRASP_H/…/unidyn                graspInverseInertia alone (H = J M^{-1} J^T of the whole system, 6m × 6m)
///                                   after one aba at a fixed state: the share spent on H
///   ABA/…/unidyn                    the open chain's aba, for scale
///   CLOSED_CHAIN/…/pinocchio        constraintDynamics on the mirror with the object as a free-flyer and one
///                                   CONTACT_6D constraint per grasp (ProximalSettings mu = 0, one iteration: the
///                                   plain KKT Cholesky)
///   CLOSED_CHAIN/…/pinocchio_lcaba  lcaba, the loop-constrained ABA, after computeJointMinimalOrdering
///                                   (mu = 1e-4, at most 10 iterations, accuracy 1e-10)
/// Pinocchio's two are checked against unidyn at the first state (q̈ to 1e-6 relative; an error is reported in
/// place of a timing otherwise).
void registerClosedChainBenchmarks(const std::vector<BenchModel>& models, const Options& options);
void registerPinocchioClosedChain(const std::shared_ptr<const ClosedChainCase>& c, const Options& options);

/// The closed-chain rows: per model the medians (ns) of the five benchmarks above (−1 where not run), from the
/// collector.
struct ClosedChainRow {
  std::string model;
  Index nv = 0, grasps = 0;
  double unidyn_ns = -1, grasp_h_ns = -1, aba_ns = -1, pinocchio_ns = -1, lcaba_ns = -1;
};
std::string formatClosedChainTable(const std::vector<ClosedChainRow>& rows);

/// Heap allocations made by this process so far (malloc counted at the source, alloc_counter.cpp), or −1 when
/// the build cannot count them (sanitizers own malloc there).
std::int64_t allocationCount();

/// The timed loop of every benchmark: `call(k)` over the states, cycling; reports heap allocations per call and nv.
template <typename Call>
void timeLoop(benchmark::State& st, size_t states, Index nv, Call&& call) {
  size_t k = 0;
  const std::int64_t before = allocationCount();
  for (auto _ : st) {
    call(k);
    benchmark::ClobberMemory();
    if (++k == states) k = 0;
  }
  const std::int64_t after = allocationCount();
  st.counters["allocs"] = before < 0 ? -1.0 : static_cast<double>(after - before) / static_cast<double>(st.iterations());
  st.counters["nv"] = static_cast<double>(nv);
}

/// Bytes held by a Data: the struct and every buffer it owns.
std::size_t dataBytes(const Data<double>& data);

/// One line of the result table.
struct Row {
  std::string model, algorithm;
  Index nv = 0;
  Index active_dofs = -1;  // d: the default partition's active DoFs (−1 where it has none)
  std::size_t data_bytes = 0;
  double unidyn_ns = -1, pinocchio_ns = -1;   // medians (or means when a single repetition ran); −1 = not run
  std::string pinocchio_variant;              // which Pinocchio convention gave pinocchio_ns
  double unidyn_allocs = -1, pinocchio_allocs = -1;  // heap allocations per call
  // Pinocchio on the robot its own URDF parser loaded (addPinocchioUrdf), the faster convention; −1 = not run
  double pinocchio_urdf_ns = -1;
  std::string pinocchio_urdf_variant;
  // Alternated rounds (timeModelByModel): each round one repetition of ours and the mirror's, then of the URDF
  // side; the times above are then the medians over the rounds, held here round by round (−1 = not run)
  struct Round {
    double unidyn_ns = -1, pinocchio_ns = -1, pinocchio_urdf_ns = -1;
  };
  std::vector<Round> rounds;
  /// unidyn / Pinocchio: with rounds, the median of each round's ratio (the two halves of a round see the same
  /// minute of a shared machine's load), else the ratio of the two times; −1 when either is missing.
  double ratio() const;
  double urdfRatio() const;
};

/// Collects every run (forwarding to another reporter, or to none) and makes the rows.
class Collector : public benchmark::BenchmarkReporter {
 public:
  explicit Collector(benchmark::BenchmarkReporter* forward = nullptr) : forward_(forward) {}
  bool ReportContext(const Context& context) override;
  void ReportRuns(const std::vector<Run>& runs) override;
  void Finalize() override;
  std::vector<Row> rows(const std::vector<BenchModel>& models) const;
  std::vector<ClosedChainRow> closedChainRows(const std::vector<BenchModel>& models) const;

 private:
  struct Sample {
    double ns = -1;
    double allocs = -1;
    bool median = false;
  };
  benchmark::BenchmarkReporter* forward_;
  std::map<std::string, Sample> samples_;  // by benchmark name (without the aggregate suffix)
};

/// Pinocchio loaded by its own URDF parser, what a Pinocchio user times: the program unidyn_bench_pinocchio_urdf
/// (pinocchio_urdf.cpp; a process of its own, as the wheel's urdfdom and Debian's must not meet), beside the running
/// executable or where the build made it. Empty when this build has none.
std::string pinocchioUrdfProgram();
/// Runs it once on every model of `rows` (a model's URDF is the file it was loaded from; a built-in model is written
/// out by urdf::toUrdf first, models.cpp) with the options' states, time and repetitions, checks that it loaded the
/// same robot (nv, and tr M and |g| at the neutral configuration to 1e-9 relative: invariants of the coordinates'
/// order, signs and halves) and fills pinocchio_urdf_ns. Returns what it could not time, and why, one line each.
std::vector<std::string> addPinocchioUrdf(std::vector<Row>& rows, const std::vector<BenchModel>& models,
                                          const Options& options);
/// Times `models` one at a time (registerBenchmarks, then Google Benchmark's run with its command-line flags), each
/// model's Pinocchio-by-URDF run (addPinocchioUrdf, when the options ask for it and the build has it) straight after
/// our timings of it: on a shared machine the two halves of a ratio then see the same minute of load, where one run
/// after all of ours came minutes later. With Pinocchio and options.repetitions > 1 the repetitions are alternated
/// rounds: per model, `repetitions` times one repetition of ours and the mirror's (Google Benchmark), then one of
/// the URDF side; the rows hold the rounds (Row::rounds), their median times and the medians of their ratios.
/// display: also shown there (null: nothing printed); what could not be compared goes to notes, each note once.
std::vector<Row> timeModelByModel(const std::vector<BenchModel>& models, const Options& options,
                                  benchmark::BenchmarkReporter* display, std::vector<std::string>& notes);
/// Whether timeModelByModel alternates the repetitions with Pinocchio's (the build has it, the options ask for it,
/// more than one repetition).
bool alternatesRounds(const Options& options);

/// The URDF file Pinocchio's parser is to load for `model`, and the base it is to give it ("fixed",
/// "free-floating"); throws where it has no counterpart (another base mode). Built-in models are written to a
/// temporary file, removed at exit.
std::pair<std::string, std::string> urdfForPinocchio(const BenchModel& model);

/// The rows as a fixed-width text table, and as a JSON document (for scripts).
std::string formatTable(const std::vector<Row>& rows);
std::string formatJson(const std::vector<Row>& rows, const std::string& flags);

/// The CPU's model name from /proc/cpuinfo and the logical CPU count, for reports ("unknown CPU" elsewhere).
std::string cpuName();

/// The compiler flags the suite was built with ("-O3 -march=native …"), for reports.
std::string buildFlags();

}  // namespace unidyn::bench
