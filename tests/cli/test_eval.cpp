// `unidyn eval`, run as a separate process, on models/space_robot_2arms.urdf (free-floating and fixed) and — hidden,
// run by their own ctest entries when example-robot-data is found — on Panda, Baxter, Talos (reduced) and UR5:
//   - the output against the library called in this process on the same model and state (M, nle, qdd, tau,
//     momentum, centre of mass, kinetic energy, frame placements and Jacobians);
//   - the reduced operators against their dense definitions formed here from eval's own M and jacobian outputs
//     (partitioned by its active_dofs): M_reduced = Ma − Mpaᵀ Mp⁻¹ Mpa, disturbance_jacobian = Mp⁻¹ Mpa,
//     generalized_jacobian = Ja − Jp · disturbance_jacobian (1e-9 relative);
//   - invariants of the output alone: M exactly symmetric and positive definite, M qdd + nle = tau both ways
//     (1e-9 relative), T = ½ vᵀ M v, for a 6-DoF base the momentum from M's base rows, the linear momentum as
//     m × the centre of mass's velocity and each Jacobian column by central differences of the placements eval
//     prints at perturbed states (world-aligned, angular rows first);
//   - when Pinocchio's URDF reference tool is built (tests/pinocchio), eval's output against Pinocchio's (M, nle,
//     forward and inverse dynamics, momentum, com, kinetic energy, frame placements and Jacobians, and M_reduced,
//     disturbance_jacobian and generalized_jacobian against the same formed from Pinocchio's CRBA and Jacobians);
//   - every error case: exit status, nothing on stdout, and a message naming the key and the expected size.
// UNIDYN_VERBOSE=1 prints the largest error of each comparison.
//
// Compile definitions: UNIDYN_CLI, UNIDYN_SOURCE_DIR; UNIDYN_CLI_ROBOTS_DIR (example-robot-data's robots/) and
// UNIDYN_PIN_REFERENCE, UNIDYN_PIN_LIBRARY_PATH (the reference tool) when configured.

#include <catch2/catch.hpp>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "run.hpp"
#include "unidyn/algorithm/aba.hpp"
#include "unidyn/algorithm/crba.hpp"
#include "unidyn/algorithm/energy.hpp"
#include "unidyn/algorithm/jacobian.hpp"
#include "unidyn/algorithm/kinematics.hpp"
#include "unidyn/algorithm/rnea.hpp"
#include "unidyn/io/urdf.hpp"
#include "unidyn/model/configuration.hpp"
#include "unidyn/model/data.hpp"

using json = nlohmann::ordered_json;  // keys in eval's order
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using unidyn::Index;

namespace {

using namespace unidyn_cli_test;
using Model = unidyn::Model<double>;

const std::string kSpaceRobot = std::string(UNIDYN_SOURCE_DIR) + "/models/space_robot_2arms.urdf";
const Vector3d kEarth(0.0, 0.0, -9.81);

bool verbose() { return std::getenv("UNIDYN_VERBOSE") != nullptr; }

/// max |a − b| / max(1, max |b|)
template <typename A, typename B>
double relErr(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  if (b.size() == 0) return 0.0;
  return double((a - b).cwiseAbs().maxCoeff()) / std::max(1.0, double(b.cwiseAbs().maxCoeff()));
}

/// The largest error of each named comparison over a test case, printed with UNIDYN_VERBOSE.
struct Errors {
  std::map<std::string, double> max;
  void add(const std::string& what, double e) { max[what] = std::max(max[what], e); }
  ~Errors() {
    if (!verbose()) return;
    for (const auto& [what, e] : max) std::cout << "  max error " << what << ": " << e << "\n";
  }
};

// ---- JSON ↔ Eigen ------------------------------------------------------------------------------------------

VectorXd vec(const json& a) {
  REQUIRE(a.is_array());
  VectorXd x(static_cast<Index>(a.size()));
  for (size_t k = 0; k < a.size(); ++k) {
    REQUIRE(a[k].is_number());
    x[static_cast<Index>(k)] = a[k].get<double>();
  }
  return x;
}

MatrixXd mat(const json& rows, Index cols) {
  REQUIRE(rows.is_array());
  MatrixXd m(static_cast<Index>(rows.size()), cols);
  for (size_t r = 0; r < rows.size(); ++r) {
    REQUIRE(rows[r].size() == static_cast<size_t>(cols));
    m.row(static_cast<Index>(r)) = vec(rows[r]).transpose();
  }
  return m;
}

json arr(const VectorXd& x) {
  json a = json::array();
  for (Index k = 0; k < x.size(); ++k) a.push_back(x[k]);
  return a;
}

// ---- one evaluation --------------------------------------------------------------------------------------

struct Setup {
  std::string urdf;
  std::string base = "fixed";
  Vector3d gravity = Vector3d::Zero();
  std::vector<std::string> frames;

  std::vector<std::string> args(const std::string& state) const {
    std::vector<std::string> a{"eval", urdf, "--state", state, "--base", base, "--gravity"};
    for (int k = 0; k < 3; ++k) a.push_back(json(gravity[k]).dump());  // round-trips exactly
    if (!frames.empty()) {
      std::string list;
      for (const std::string& f : frames) list += (list.empty() ? "" : ",") + f;
      a.push_back("--frames");
      a.push_back(list);
    }
    return a;
  }
  Model load() const {
    unidyn::urdf::LoadOptions o;
    o.base = base == "fixed" ? unidyn::BaseMode::Fixed
             : base == "free-floating" ? unidyn::BaseMode::FreeFloating
             : base == "mobile" ? unidyn::BaseMode::Mobile
                                : throw std::logic_error("base " + base);
    o.gravity = gravity;
    o.warning = [](const std::string&) {};
    return unidyn::urdf::loadModel(urdf, o);
  }
};

struct State {
  VectorXd q, v;
  std::optional<VectorXd> tau, qdd;
  json toJson() const {
    json j{{"q", arr(q)}, {"v", arr(v)}};
    if (tau) j["tau"] = arr(*tau);
    if (qdd) j["qdd"] = arr(*qdd);
    return j;
  }
};

State randomState(const Model& model, std::mt19937& rng, bool with_tau, bool with_qdd) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto random = [&](Index n, double scale) {
    VectorXd x(n);
    for (Index k = 0; k < n; ++k) x[k] = scale * u(rng);
    return x;
  };
  State s;
  s.q = unidyn::randomConfiguration(model, rng);
  s.v = random(model.nv(), 1.0);
  if (with_tau) s.tau = random(model.nv(), 5.0);
  if (with_qdd) s.qdd = random(model.nv(), 2.0);
  return s;
}

/// q as eval uses it: each quaternion divided by its norm (the same arithmetic, so the same doubles).
VectorXd asEvalReads(const Model& model, VectorXd q) {
  for (Index i = 0; i < model.bodies(); ++i) {
    const unidyn::JointType t = model.joint(i).type;
    if (t != unidyn::JointType::Free && t != unidyn::JointType::Spherical) continue;
    const Index at = model.qIndex(i) + (t == unidyn::JointType::Free ? 3 : 0);
    const double n = q.segment<4>(at).norm();
    q.segment<4>(at) /= n;
  }
  return q;
}

/// eval on a state: status 0, one JSON object on stdout, at most the loader's warnings on stderr.
json evalJson(const Setup& setup, const json& state) {
  const TempDir tmp;
  const std::vector<std::string> args = setup.args(tmp.file("state.json", state.dump()));
  const Run r = runCli(args);
  INFO(show(args, r));
  REQUIRE(r.status == 0);
  std::istringstream err(r.err);
  for (std::string line; std::getline(err, line);) CHECK_THAT(line, StartsWith("unidyn eval: warning: "));
  json j;
  REQUIRE_NOTHROW(j = json::parse(r.out));
  REQUIRE(j.is_object());
  return j;
}

// ---- checks ------------------------------------------------------------------------------------------------

/// The output's keys and sizes.
void checkShape(const json& out, const Model& model, const State& s, const Setup& setup) {
  const Index nv = model.nv();
  CHECK(out.at("nq") == model.nq());
  CHECK(out.at("nv") == nv);
  CHECK(out.at("base") == setup.base);
  CHECK(vec(out.at("gravity")) == setup.gravity);
  CHECK(out.at("M").size() == static_cast<size_t>(nv));
  CHECK(out.at("nle").size() == static_cast<size_t>(nv));
  CHECK(out.contains("qdd") == s.tau.has_value());
  CHECK(out.contains("tau") == s.qdd.has_value());
  CHECK(out.at("momentum").size() == 6);
  CHECK(out.at("com").size() == 3);
  CHECK(out.at("kinetic_energy").is_number());
  const size_t na = out.at("active_dofs").size(), np = out.at("passive_dofs").size();
  CHECK(na + np == static_cast<size_t>(nv));
  CHECK(out.at("M_reduced").size() == na);
  CHECK(out.at("disturbance_jacobian").size() == np);
  const json& frames = out.at("frames");
  REQUIRE(frames.size() == setup.frames.size());
  size_t k = 0;
  for (const auto& item : frames.items()) {  // in the order requested
    CHECK(item.key() == setup.frames[k++]);
    CHECK(item.value().at("position").size() == 3);
    CHECK(item.value().at("rotation").size() == 3);
    CHECK(item.value().at("jacobian").size() == 6);
    CHECK(item.value().at("generalized_jacobian").size() == 6);
  }
}

/// Everything eval printed against the library called here on the same model and state.
void checkAgainstLibrary(const json& out, const Model& model, const State& state, const Setup& setup,
                         Errors& errors) {
  State s = state;
  s.q = asEvalReads(model, s.q);
  unidyn::Data<double> d(model);
  const Index nv = model.nv();
  const double tol = 1e-12;
  const auto check = [&](const std::string& what, double e) {
    INFO(what << ": error " << e);
    CHECK(e <= tol);
    errors.add("eval vs library, " + what, e);
  };
  check("M", relErr(mat(out.at("M"), nv), unidyn::crba(model, d, s.q)));
  check("nle", relErr(vec(out.at("nle")), unidyn::nonLinearEffects(model, d, s.q, s.v)));
  if (s.tau) check("qdd", relErr(vec(out.at("qdd")), unidyn::aba(model, d, s.q, s.v, *s.tau)));
  if (s.qdd) check("tau", relErr(vec(out.at("tau")), unidyn::rnea(model, d, s.q, s.v, *s.qdd)));
  unidyn::forwardKinematics(model, d, s.q, s.v);
  check("momentum", relErr(vec(out.at("momentum")), unidyn::spatialMomentum(model, d).data));
  check("com", relErr(vec(out.at("com")), unidyn::centerOfMass(model, d)));
  const double T = unidyn::kineticEnergy(model, d);
  check("kinetic_energy", std::abs(out.at("kinetic_energy").get<double>() - T) / std::max(1.0, std::abs(T)));
  MatrixXd J(6, nv);
  for (const std::string& name : setup.frames) {
    const Index f = model.frameId(name);
    const json& fo = out.at("frames").at(name);
    const unidyn::Transform<double> X = unidyn::framePlacement(model, d, f);
    check("frame position", relErr(vec(fo.at("position")), X.position()));
    check("frame rotation", relErr(mat(fo.at("rotation"), 3), X.rotationMatrix()));
    unidyn::frameJacobian(model, d, f, unidyn::ReferenceFrame::WorldAligned, J);
    check("frame jacobian", relErr(mat(fo.at("jacobian"), nv), J));
  }
}

/// What must hold between eval's own outputs, whatever computed them.
void checkInvariants(const json& out, const Model& model, const State& s, Errors& errors) {
  const Index nv = model.nv();
  const MatrixXd M = mat(out.at("M"), nv);
  const VectorXd nle = vec(out.at("nle"));
  CHECK(M == M.transpose());
  if (nv > 0) {
    CHECK(M.llt().info() == Eigen::Success);
    const double lambda_min = Eigen::SelfAdjointEigenSolver<MatrixXd>(M).eigenvalues().minCoeff();
    INFO("smallest eigenvalue of M " << lambda_min);
    CHECK(lambda_min > 0.0);
  }
  // M qdd + nle = tau, relative to the size of its terms
  const auto residual = [&](const VectorXd& qdd, const VectorXd& tau) {
    const double scale = std::max({1.0, (M * qdd).cwiseAbs().maxCoeff(), nle.cwiseAbs().maxCoeff(),
                                   tau.cwiseAbs().maxCoeff()});
    return nv == 0 ? 0.0 : (M * qdd + nle - tau).cwiseAbs().maxCoeff() / scale;
  };
  if (s.tau) {
    const double e = residual(vec(out.at("qdd")), *s.tau);
    INFO("forward dynamics: M qdd + nle - tau: " << e);
    CHECK(e <= 1e-9);
    errors.add("M qdd + nle = tau (qdd from eval)", e);
  }
  if (s.qdd) {
    const double e = residual(*s.qdd, vec(out.at("tau")));
    INFO("inverse dynamics: M qdd + nle - tau: " << e);
    CHECK(e <= 1e-9);
    errors.add("M qdd + nle = tau (tau from eval)", e);
  }
  const double T = out.at("kinetic_energy").get<double>(), vMv = 0.5 * s.v.dot(M * s.v);
  const double eT = std::abs(T - vMv) / std::max(1.0, std::abs(vMv));
  CHECK(eT <= 1e-12);
  errors.add("T = v^T M v / 2", eT);
  CHECK(T >= 0.0);
  // a 6-DoF base: M's base rows give the momentum in base coordinates about the base ([n; f] = Mp Vb + Map q̇)
  if (model.baseDofs() == 6) {
    const std::string base = model.bodyName(0);
    REQUIRE(out.at("frames").contains(base));
    const json& fo = out.at("frames").at(base);
    const Vector3d p = vec(fo.at("position"));
    const Eigen::Matrix3d R = mat(fo.at("rotation"), 3);
    const VectorXd hb = (M * s.v).head(6);
    const Vector3d f = R * hb.tail<3>(), n = R * hb.head<3>() + p.cross(f);
    Eigen::Matrix<double, 6, 1> h;
    h << n, f;
    const double e = relErr(vec(out.at("momentum")), h);
    CHECK(e <= 1e-12);
    errors.add("momentum from M's base rows", e);
  }
}

/// The reduced operators formed densely from a whole M (nv × nv): the Schur complement onto `active` (velocity
/// indices; the rest passive, both increasing) and the disturbance Jacobian Mp⁻¹ Mpa.
struct DenseReduced {
  std::vector<Index> passive, active;
  MatrixXd M, JD;
  /// Ja − Jp JD of a 6 × nv Jacobian.
  MatrixXd generalized(const MatrixXd& J) const {
    MatrixXd Ja(J.rows(), static_cast<Index>(active.size())), Jp(J.rows(), static_cast<Index>(passive.size()));
    for (size_t k = 0; k < active.size(); ++k) Ja.col(static_cast<Index>(k)) = J.col(active[k]);
    for (size_t k = 0; k < passive.size(); ++k) Jp.col(static_cast<Index>(k)) = J.col(passive[k]);
    return Ja - Jp * JD;
  }
};

DenseReduced denseReduced(const MatrixXd& M, const std::vector<Index>& active) {
  DenseReduced r;
  r.active = active;
  for (Index k = 0; k < M.rows(); ++k)
    if (std::find(active.begin(), active.end(), k) == active.end()) r.passive.push_back(k);
  const Index np = static_cast<Index>(r.passive.size()), na = static_cast<Index>(active.size());
  MatrixXd Mpp(np, np), Mpa(np, na), Maa(na, na);
  for (Index i = 0; i < np; ++i)
    for (Index j = 0; j < np; ++j) Mpp(i, j) = M(r.passive[i], r.passive[j]);
  for (Index i = 0; i < np; ++i)
    for (Index j = 0; j < na; ++j) Mpa(i, j) = M(r.passive[i], active[j]);
  for (Index i = 0; i < na; ++i)
    for (Index j = 0; j < na; ++j) Maa(i, j) = M(active[i], active[j]);
  r.JD = np > 0 ? MatrixXd(Mpp.llt().solve(Mpa)) : MatrixXd(0, na);
  r.M = Maa - Mpa.transpose() * r.JD;
  return r;
}

/// eval's reduced operators against their dense definitions from its own M and jacobian outputs; the index sets
/// against the default partition (the base's DoFs and every DoF whose force law is not active are passive).
void checkReduced(const json& out, const Model& model, const Setup& setup, Errors& errors) {
  const Index nv = model.nv();
  std::vector<Index> passive, active;
  for (Index k = 0; k < nv; ++k) (k < model.baseDofs() || !model.isActive(k) ? passive : active).push_back(k);
  CHECK(out.at("active_dofs").get<std::vector<Index>>() == active);
  CHECK(out.at("passive_dofs").get<std::vector<Index>>() == passive);
  const Index na = static_cast<Index>(active.size()), np = static_cast<Index>(passive.size());
  const DenseReduced d = denseReduced(mat(out.at("M"), nv), out.at("active_dofs").get<std::vector<Index>>());
  const double tol = 1e-9;
  const auto check = [&](const std::string& what, double e) {
    INFO(what << ": error " << e);
    CHECK(e <= tol);
    errors.add("reduced vs dense from eval's M, " + what, e);
  };
  const MatrixXd Mr = mat(out.at("M_reduced"), na);
  CHECK(Mr == Mr.transpose());
  check("M_reduced", relErr(Mr, d.M));
  const MatrixXd JD = mat(out.at("disturbance_jacobian"), na);
  REQUIRE(JD.rows() == np);
  check("disturbance_jacobian", relErr(JD, d.JD));
  if (np == 0) {  // nothing passive: M_reduced is M, no rows of disturbance_jacobian
    CHECK(out.at("disturbance_jacobian") == json::array());
    check("M_reduced = M (nothing passive)", relErr(Mr, mat(out.at("M"), nv)));
  }
  for (const std::string& name : setup.frames) {
    INFO("frame " << name);
    const json& fo = out.at("frames").at(name);
    const MatrixXd J = mat(fo.at("jacobian"), nv), G = mat(fo.at("generalized_jacobian"), na);
    check("generalized_jacobian", relErr(G, d.generalized(J)));
    // and with eval's own disturbance_jacobian
    DenseReduced own = d;
    own.JD = JD;
    check("generalized_jacobian (eval's JD)", relErr(G, own.generalized(J)));
  }
}

/// Jacobian columns and the linear momentum by central differences of eval's own outputs at q ⊕ ±ε eₖ (and at
/// q ⊕ ±ε v for the momentum).
void checkByFiniteDifferences(const json& out, const Model& model, const State& s, const Setup& setup,
                              Errors& errors) {
  const double eps = 1e-6, tol = 1e-7;
  const Index nv = model.nv();
  const auto at = [&](const VectorXd& dq) {
    State p;
    p.q = unidyn::integrate(model, s.q, dq);
    p.v = VectorXd::Zero(nv);
    return evalJson(setup, p.toJson());
  };
  const auto rotationVector = [](const Eigen::Matrix3d& A) -> Vector3d {  // small rotation: vee of its skew part
    return Vector3d(A(2, 1) - A(1, 2), A(0, 2) - A(2, 0), A(1, 0) - A(0, 1)) / 2.0;
  };
  std::map<std::string, MatrixXd> fd;
  for (const std::string& f : setup.frames) fd[f] = MatrixXd::Zero(6, nv);
  for (Index k = 0; k < nv; ++k) {
    const json plus = at(eps * VectorXd::Unit(nv, k)), minus = at(-eps * VectorXd::Unit(nv, k));
    for (const std::string& f : setup.frames) {
      const json &fp = plus.at("frames").at(f), &fm = minus.at("frames").at(f);
      const Eigen::Matrix3d Rp = mat(fp.at("rotation"), 3), Rm = mat(fm.at("rotation"), 3);
      fd[f].col(k).head<3>() = rotationVector(Rp * Rm.transpose()) / (2 * eps);
      fd[f].col(k).tail<3>() = (vec(fp.at("position")) - vec(fm.at("position"))) / (2 * eps);
    }
  }
  for (const std::string& f : setup.frames) {
    const double e = relErr(fd[f], mat(out.at("frames").at(f).at("jacobian"), nv));
    INFO("frame " << f << ": jacobian vs finite differences: " << e);
    CHECK(e <= tol);
    errors.add("jacobian vs finite differences", e);
  }
  if (model.totalMass() > 0) {
    const json plus = at(eps * s.v), minus = at(-eps * s.v);
    const Vector3d p = model.totalMass() * (vec(plus.at("com")) - vec(minus.at("com"))) / (2 * eps);
    const double e = relErr(p, VectorXd(vec(out.at("momentum")).tail<3>()));
    INFO("linear momentum vs m d(com)/dt: " << e);
    CHECK(e <= tol);
    errors.add("linear momentum vs m d(com)/dt", e);
  }
}

/// `samples` random states (tau and qdd both given): shape, library, invariants; finite differences on the first.
void checkModel(const Setup& setup, int samples, unsigned seed = 1) {
  const Model model = setup.load();
  std::mt19937 rng(seed);
  Errors errors;
  if (verbose()) std::cout << setup.urdf << " --base " << setup.base << "\n";
  for (int n = 0; n < samples; ++n) {
    INFO("sample " << n);
    const State s = randomState(model, rng, n % 3 != 1, n % 3 != 2);  // tau and qdd, tau only, qdd only
    INFO("state " << s.toJson().dump());
    const json out = evalJson(setup, s.toJson());
    checkShape(out, model, s, setup);
    checkAgainstLibrary(out, model, s, setup, errors);
    checkInvariants(out, model, s, errors);
    checkReduced(out, model, setup, errors);
    if (n == 0) checkByFiniteDifferences(out, model, s, setup, errors);
  }
}

// ---- Pinocchio (its URDF reference tool, another process) --------------------------------------------------

#ifdef UNIDYN_PIN_REFERENCE
json callPinocchio(const json& request) {
  const TempDir tmp;
  const std::string req = tmp.file("request.json", request.dump()), reply = tmp.path() + "/reply.json";
  const std::string cmd = "LD_LIBRARY_PATH=" + shellQuote(UNIDYN_PIN_LIBRARY_PATH) +
                          "${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH} " + shellQuote(UNIDYN_PIN_REFERENCE) + " " +
                          shellQuote(req) + " " + shellQuote(reply);
  INFO("command: " << cmd);
  REQUIRE(std::system(cmd.c_str()) == 0);
  return json::parse(readFile(reply));
}

/// eval against Pinocchio at `samples` random states, gravity on. Pinocchio orders a free-flyer's velocity [v; ω]
/// (unidyn [ω; v]) and spatial vectors linear first; joints are matched by name.
void checkAgainstPinocchio(Setup setup, int samples) {
  setup.gravity = kEarth;
  const Model model = setup.load();
  const Index nv = model.nv();
  std::mt19937 rng(7);
  std::vector<State> states;
  json request{{"urdf", setup.urdf},
               {"base", setup.base},
               {"gravity", arr(setup.gravity)},
               {"quantities", {"placements", "jacobians", "com", "crba", "nle", "rnea", "aba", "momentum",
                               "kinetic_energy"}},
               {"samples", json::array()}};
  for (int n = 0; n < samples; ++n) {
    states.push_back(randomState(model, rng, true, true));
    const State& s = states.back();
    request["samples"].push_back({{"q", arr(s.q)}, {"v", json()}, {"a", json()}, {"tau", json()}});
  }
  // Pinocchio's velocity index of each of ours: P maps unidyn vectors to Pinocchio's (x_pin = P x)
  const json first = callPinocchio(json{{"urdf", setup.urdf}, {"base", setup.base}});
  Eigen::PermutationMatrix<Eigen::Dynamic> perm(nv);
  std::vector<bool> seen(static_cast<size_t>(nv), false);
  for (const json& jt : first.at("model").at("joints")) {
    if (jt.at("id") == 0) continue;
    const Index i = model.jointId(jt.at("name").get<std::string>());
    const int jnv = model.joint(i).nv;
    REQUIRE(jt.at("nv") == jnv);
    REQUIRE(jt.at("nq") == model.joint(i).nq);  // no continuous joints in these robots
    const Index pin_v = jt.at("idx_v"), our_v = model.vIndex(i);
    for (int k = 0; k < jnv; ++k) {
      const int pk = jnv == 6 ? (k + 3) % 6 : k;  // free joint: [ω; v] → [v; ω]
      perm.indices()[our_v + k] = static_cast<int>(pin_v + pk);
      seen[static_cast<size_t>(our_v + k)] = true;
    }
  }
  REQUIRE(std::all_of(seen.begin(), seen.end(), [](bool b) { return b; }));
  const auto toPin = [&](const VectorXd& x) { return VectorXd(perm * x); };
  const auto fromPin = [&](const VectorXd& x) { return VectorXd(perm.transpose() * x); };
  const auto swapHalves = [](const VectorXd& x) {  // [v; ω] ↔ [ω; v], rows of a 6-row matrix too
    VectorXd y(6);
    y << x.tail<3>(), x.head<3>();
    return y;
  };
  for (int n = 0; n < samples; ++n) {
    json& rs = request["samples"][static_cast<size_t>(n)];
    rs["v"] = arr(toPin(states[static_cast<size_t>(n)].v));
    rs["a"] = arr(toPin(*states[static_cast<size_t>(n)].qdd));
    rs["tau"] = arr(toPin(*states[static_cast<size_t>(n)].tau));
  }
  const json reply = callPinocchio(request);
  REQUIRE(reply.at("samples").size() == static_cast<size_t>(samples));

  Errors errors;
  if (verbose()) std::cout << setup.urdf << " --base " << setup.base << " against Pinocchio\n";
  const double tol = 1e-9;
  const auto check = [&](const std::string& what, double e) {
    INFO(what << ": error " << e);
    CHECK(e <= tol);
    errors.add("eval vs Pinocchio, " + what, e);
  };
  for (int n = 0; n < samples; ++n) {
    INFO("sample " << n);
    const State& s = states[static_cast<size_t>(n)];
    const json& pin = reply.at("samples")[static_cast<size_t>(n)];
    const json out = evalJson(setup, s.toJson());
    const MatrixXd Mpin = mat(pin.at("crba"), nv);
    check("M", relErr(mat(out.at("M"), nv), MatrixXd(perm.transpose() * Mpin * perm)));
    check("nle", relErr(vec(out.at("nle")), fromPin(vec(pin.at("nle")))));
    check("qdd", relErr(vec(out.at("qdd")), fromPin(vec(pin.at("aba")))));
    check("tau", relErr(vec(out.at("tau")), fromPin(vec(pin.at("rnea")))));
    const json& h = pin.at("momentum").at("about_origin");
    Eigen::Matrix<double, 6, 1> hpin;
    hpin << vec(h.at("angular")), vec(h.at("linear"));
    check("momentum", relErr(vec(out.at("momentum")), hpin));
    check("com", relErr(vec(out.at("com")), vec(pin.at("com").at("all_bodies"))));
    const double T = pin.at("kinetic_energy");
    check("kinetic_energy", std::abs(out.at("kinetic_energy").get<double>() - T) / std::max(1.0, T));
    // the reduced operators against the same formed from Pinocchio's CRBA and Jacobians (in our v order)
    const DenseReduced dpin = denseReduced(perm.transpose() * Mpin * perm,
                                           out.at("active_dofs").get<std::vector<Index>>());
    const Index na = static_cast<Index>(dpin.active.size());
    check("M_reduced", relErr(mat(out.at("M_reduced"), na), dpin.M));
    check("disturbance_jacobian", relErr(mat(out.at("disturbance_jacobian"), na), dpin.JD));
    for (const std::string& name : setup.frames) {
      INFO("frame " << name);
      const json* pf = nullptr;
      for (const json& f : pin.at("frames"))
        if (f.at("name") == name) pf = &f;
      REQUIRE(pf != nullptr);
      const json& fo = out.at("frames").at(name);
      check("frame position", relErr(vec(fo.at("position")), vec(pf->at("oMf").at("translation"))));
      check("frame rotation", relErr(mat(fo.at("rotation"), 3), mat(pf->at("oMf").at("rotation"), 3)));
      const MatrixXd Jpin = mat(pf->at("J_local_world_aligned"), nv);
      MatrixXd J(6, nv);
      for (Index c = 0; c < nv; ++c) J.col(c) = swapHalves(Jpin.col(perm.indices()[c]));
      check("frame jacobian", relErr(mat(fo.at("jacobian"), nv), J));
      check("generalized_jacobian", relErr(mat(fo.at("generalized_jacobian"), na), dpin.generalized(J)));
    }
  }
}
#endif

// ---- error cases -------------------------------------------------------------------------------------------

/// eval with `args` fails with `status`, prints nothing on stdout and `message` on stderr ("unidyn eval: error: "
/// first for status 1, the usage after it for status 2).
void checkError(const std::vector<std::string>& args, int status, const std::string& message) {
  std::vector<std::string> full{"eval"};
  full.insert(full.end(), args.begin(), args.end());
  const Run r = runCli(full);
  INFO(show(full, r));
  CHECK(r.status == status);
  CHECK(r.out.empty());
  CHECK_THAT(r.err, Contains(message));
  if (status == 1) CHECK_THAT(r.err, StartsWith("unidyn eval: error: ") && !Contains("usage:"));
  if (status == 2) CHECK_THAT(r.err, Contains("usage: unidyn eval"));
}

/// eval on the free-floating space robot (nq 21, nv 20) with the state file `text`: status 1, `message`.
void checkStateError(const std::string& text, const std::string& message) {
  const TempDir tmp;
  const std::string path = tmp.file("state.json", text);
  checkError({kSpaceRobot, "--base", "free-floating", "--state", path}, 1, path + ": " + message);
}

/// A valid state of the free-floating space robot, as JSON, to break one piece of at a time.
json goodState() {
  std::vector<double> q(21, 0.1), v(20, 0.2);
  q[3] = q[4] = q[5] = 0.0;
  q[6] = 1.0;
  return json{{"q", q}, {"v", v}};
}

}  // namespace

// ---- the command line -------------------------------------------------------------------------------------

TEST_CASE("eval: help", "[eval]") {
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"eval", "--help"}, {"eval", "-h"}, {"help", "eval"}, {"eval", kSpaceRobot, "--state", "x", "--help"}}) {
    const Run r = runCli(args);
    INFO(show(args, r));
    CHECK(r.status == 0);
    CHECK(r.err.empty());
    CHECK_THAT(r.out, StartsWith("usage: unidyn eval ROBOT.urdf --state STATE.json"));
    for (const char* text : {"--base", "free-floating", "--gravity GX GY GZ", "default 0 0 0", "--frames",
                             "x y z w", "angular first", "moment first", "1e-6", "world-aligned", "kinetic_energy",
                             "active_dofs", "M_reduced", "disturbance_jacobian", "generalized_jacobian"})
      CHECK_THAT(r.out, Contains(text));
  }
  CHECK_THAT(runCli({"--help"}).out, Contains("eval"));
}

TEST_CASE("eval: wrong command lines give status 2 and the usage", "[eval]") {
  const TempDir tmp;
  const std::string state = tmp.file("state.json", goodState().dump());
  const std::string r = kSpaceRobot;
  checkError({}, 2, "missing the URDF file argument");
  checkError({"--state", state}, 2, "missing the URDF file argument");
  checkError({r}, 2, "missing --state STATE.json");
  checkError({r, "--state"}, 2, "option '--state' needs a value");
  checkError({r, "--state", ""}, 2, "empty --state file name");
  checkError({r, r, "--state", state}, 2, "unexpected argument");
  checkError({r, "--state", state, "--json"}, 2, "unknown option '--json'");
  checkError({r, "--state", state, "--base", "floating"}, 2, "bad --base value 'floating'");
  checkError({r, "--state", state, "--gravity", "0", "0"}, 2, "option '--gravity' needs 3 values");
  checkError({r, "--state", state, "--gravity=0,0,-9.81"}, 2, "option '--gravity' needs 3 values");
  checkError({r, "--state", state, "--gravity", "0", "zero", "-9.81"}, 2, "bad --gravity value 'zero'");
  checkError({r, "--state", state, "--gravity", "0", "0", "-9.81x"}, 2, "bad --gravity value '-9.81x'");
  checkError({r, "--state", state, "--gravity", "0", "0", ""}, 2, "bad --gravity value ''");
  checkError({r, "--state", state, "--gravity", "0", "0", "1e999"}, 2, "bad --gravity value '1e999' (not a finite");
  checkError({r, "--state", state, "--gravity", "nan", "0", "0"}, 2, "bad --gravity value 'nan' (not a finite");
  checkError({r, "--state", state, "--gravity", "0", "0", "--frames"}, 2, "bad --gravity value '--frames'");
  checkError({r, "--state", state, "--frames", ""}, 2, "empty frame name in --frames ''");
  checkError({r, "--state", state, "--frames", "base,,arm1_ee"}, 2, "empty frame name in --frames 'base,,arm1_ee'");
  checkError({r, "--state", state, "--frames", "base,"}, 2, "empty frame name in --frames 'base,'");
  checkError({r, "--state", state, "--frames", ",base"}, 2, "empty frame name in --frames ',base'");
  checkError({r, "--state", state, "--frames", "base,arm1_ee,base"}, 2, "frame 'base' given twice in --frames");
  checkError({r, "--state", state, "--frames", "base", "--frames", "arm1_ee"}, 2,
             "option '--frames' given more than once");
  checkError({r, "--state", state, "--state", state}, 2, "option '--state' given more than once");
  checkError({r, "--state", state, "--gravity", "0", "0", "-9.81", "--gravity=1"}, 2,
             "option '--gravity' needs 3 values");
  checkError({r, "--state", state, "--gravity", "0", "0", "-9.81", "--gravity", "0", "0", "0"}, 2,
             "option '--gravity' given more than once");
  checkError({r, "--state", state, "--base", "fixed", "--base=mobile"}, 2, "option '--base' given more than once");
}

TEST_CASE("eval: a model that does not load, or an unknown frame, gives status 1", "[eval]") {
  const TempDir tmp;
  const std::string state = tmp.file("state.json", goodState().dump());
  checkError({tmp.path() + "/none.urdf", "--state", state}, 1, "none.urdf: cannot open file");
  checkError({tmp.file("bad.urdf", "<robot>"), "--state", state}, 1, "bad.urdf: invalid URDF");
  const std::vector<std::string> ff{kSpaceRobot, "--base", "free-floating", "--state", state};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = ff;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  checkError(with({"--frames", "base,arm1_eee"}), 1, "unknown frame 'arm1_eee' (did you mean 'arm1_ee'?)");
  checkError(with({"--frames", "gripper"}), 1, "unknown frame 'gripper'; the model's frames: base, arm1_link1");
  checkError(with({"--frames", "gripper"}), 1, "arm2_ee");
}

// ---- the state file ------------------------------------------------------------------------------------------

TEST_CASE("eval: an unreadable or malformed state file gives status 1, saying where", "[eval]") {
  const TempDir tmp;
  checkError({kSpaceRobot, "--state", tmp.path() + "/none.json"}, 1,
             tmp.path() + "/none.json: cannot open file (No such file or directory)");
  checkError({kSpaceRobot, "--state", tmp.path()}, 1, tmp.path() + ": is a directory");
  checkStateError("", "invalid JSON: parse error at line 1, column 1");
  checkStateError("{\"q\": [1, 2,]}", "invalid JSON: parse error at line 1, column 13");
  checkStateError("{\n  \"q\": [0, 0],\n  \"v\": [0 0]\n}", "invalid JSON: parse error at line 3, column 11");
  checkStateError("{\"q\": [NaN]}", "invalid JSON: parse error at line 1, column 8");
  checkStateError("{\"q\": [1]} {}", "invalid JSON: parse error at line 1, column 12");
  checkStateError("{\"q\": [1e400]}", "invalid JSON: number overflow parsing '1e400' at line 1, column 8 (numbers must be finite doubles)");
  checkStateError("{\n\"q\": [0,\n -1e999]}", "invalid JSON: number overflow parsing '-1e999' at line 3, column 2");
  checkStateError(std::string("{\"q\": [1\0]}", 11), "invalid JSON");
  checkStateError("[1, 2]", "expected a JSON object with keys q, v (and optionally tau, qdd), got an array");
  checkStateError("3", "expected a JSON object with keys q, v (and optionally tau, qdd), got a number");
  checkStateError("null", "expected a JSON object with keys q, v (and optionally tau, qdd), got null");
  json dup = goodState();
  std::string text = dup.dump();
  text.insert(1, "\"v\": [1], ");
  checkStateError(text, "key 'v' given more than once");
}

TEST_CASE("eval: missing, unknown and mis-sized keys give status 1, naming the key and the size", "[eval]") {
  json s = goodState();
  s.erase("q");
  checkStateError(s.dump(), "missing key 'q' (21 numbers, nq)");
  s = goodState();
  s.erase("v");
  checkStateError(s.dump(), "missing key 'v' (20 numbers, nv)");
  checkStateError("{}", "missing key 'q' (21 numbers, nq)");

  s = goodState();
  s["qd"] = s["v"];
  checkStateError(s.dump(), "unknown key 'qd' (did you mean 'q'?); expected q, v and optionally tau, qdd");
  s = goodState();
  s["torque"] = s["v"];
  checkStateError(s.dump(), "unknown key 'torque'; expected q, v and optionally tau, qdd");
  s = goodState();
  s["Tau"] = s["v"];
  checkStateError(s.dump(), "unknown key 'Tau' (did you mean 'tau'?)");

  const auto sized = [](const std::string& key, size_t n) {
    json t = goodState();
    t[key] = std::vector<double>(n, 0.0);
    if (key == "q" && n >= 7) t[key][6] = 1.0;
    return t.dump();
  };
  checkStateError(sized("q", 20), "q: expected 21 numbers (nq), got 20");
  checkStateError(sized("q", 22), "q: expected 21 numbers (nq), got 22");
  checkStateError(sized("q", 0), "q: expected 21 numbers (nq), got 0");
  checkStateError(sized("v", 21), "v: expected 20 numbers (nv), got 21");
  checkStateError(sized("v", 19), "v: expected 20 numbers (nv), got 19");
  checkStateError(sized("tau", 19), "tau: expected 20 numbers (nv), got 19");
  checkStateError(sized("tau", 21), "tau: expected 20 numbers (nv), got 21");
  checkStateError(sized("qdd", 1), "qdd: expected 20 numbers (nv), got 1");
  // the fixed-base model's sizes
  const TempDir tmp;
  checkError({kSpaceRobot, "--state", tmp.file("s.json", goodState().dump())}, 1,
             "q: expected 14 numbers (nq), got 21");
}

TEST_CASE("eval: entries that are not finite numbers give status 1, naming the key and index", "[eval]") {
  const auto with = [](const std::string& key, const json& value) {
    json t = goodState();
    t[key] = value;
    return t.dump();
  };
  const auto entry = [](const std::string& key, size_t k, const json& value) {
    json t = goodState();
    if (!t.contains(key)) t[key] = std::vector<double>(20, 0.0);
    t[key][k] = value;
    return t.dump();
  };
  checkStateError(with("q", "0 0 0"), "q: expected an array of 21 numbers (nq), got a string");
  checkStateError(with("v", json::object()), "v: expected an array of 20 numbers (nv), got an object");
  checkStateError(with("tau", nullptr), "tau: expected an array of 20 numbers (nv), got null");
  checkStateError(with("qdd", 0.0), "qdd: expected an array of 20 numbers (nv), got a number");
  checkStateError(entry("q", 7, "1"), "q[7]: expected a number, got a string");
  checkStateError(entry("v", 0, nullptr), "v[0]: expected a number, got null");
  checkStateError(entry("tau", 19, true), "tau[19]: expected a number, got a boolean");
  checkStateError(entry("qdd", 3, json::array({1.0})), "qdd[3]: expected a number, got an array");
  checkStateError(entry("v", 5, json::object()), "v[5]: expected a number, got an object");
}

TEST_CASE("eval: quaternions must be unit length within 1e-6", "[eval]") {
  const auto quat = [](double x, double y, double z, double w) {
    json t = goodState();
    t["q"][3] = x, t["q"][4] = y, t["q"][5] = z, t["q"][6] = w;
    return t.dump();
  };
  checkStateError(quat(0, 0, 0, 2),
                  "q[3..6] (joint 'root_joint', quaternion x y z w): not unit length (norm 2; accepted within 1e-06 of 1)");
  checkStateError(quat(0, 0, 0, 0), "q[3..6] (joint 'root_joint', quaternion x y z w): not unit length (norm 0;");
  checkStateError(quat(0, 0, 0, 1 + 2e-6), "q[3..6] (joint 'root_joint', quaternion x y z w): not unit length");
  checkStateError(quat(0.5, 0.5, 0.5, 0.5 * (1 - 1e-5)), "q[3..6] (joint 'root_joint', quaternion x y z w): not unit length (norm 0.999997");
  // within the tolerance: normalised, as if given exactly
  Setup setup{kSpaceRobot, "free-floating", Vector3d::Zero(), {"base"}};
  const json exact = evalJson(setup, json::parse(quat(0.0, 0.6, 0.0, 0.8)));
  const json close = evalJson(setup, json::parse(quat(0.0, 0.6 * (1 + 5e-7), 0.0, 0.8 * (1 + 5e-7))));
  const MatrixXd R = mat(close.at("frames").at("base").at("rotation"), 3);
  CHECK(relErr(R, mat(exact.at("frames").at("base").at("rotation"), 3)) <= 2e-15);
  CHECK(relErr(R * R.transpose(), MatrixXd::Identity(3, 3)) <= 2e-15);
  CHECK(relErr(mat(close.at("M"), 20), mat(exact.at("M"), 20)) <= 1e-14);
}

TEST_CASE("eval: results that are not finite are an error, never printed", "[eval]") {
  json s = goodState();
  s["v"][8] = 1e200;  // its square overflows
  const TempDir tmp;
  const std::vector<std::string> args{"eval", kSpaceRobot, "--base", "free-floating", "--state",
                                      tmp.file("s.json", s.dump())};
  const Run r = runCli(args);
  INFO(show(args, r));
  CHECK(r.status == 1);
  CHECK(r.out.empty());
  CHECK_THAT(r.err, StartsWith("unidyn eval: error: the result ") && Contains("is not finite"));
}

// ---- values --------------------------------------------------------------------------------------------------

TEST_CASE("eval: keys present follow the state; frames in the order asked; numbers round-trip", "[eval]") {
  const Setup setup{kSpaceRobot, "free-floating", Vector3d(0.1, -0.2, -9.81), {"arm2_ee", "base", "arm1_link3"}};
  const Model model = setup.load();
  std::mt19937 rng(3);
  State s = randomState(model, rng, false, false);
  json out = evalJson(setup, s.toJson());
  checkShape(out, model, s, setup);
  CHECK_FALSE(out.contains("qdd"));
  CHECK_FALSE(out.contains("tau"));
  std::vector<std::string> keys;
  for (const auto& item : out.items()) keys.push_back(item.key());
  CHECK(keys == std::vector<std::string>{"nq", "nv", "base", "gravity", "M", "nle", "momentum", "com",
                                         "kinetic_energy", "active_dofs", "passive_dofs", "M_reduced",
                                         "disturbance_jacobian", "frames"});
  std::vector<std::string> frame_keys;
  for (const auto& item : out.at("frames").at("base").items()) frame_keys.push_back(item.key());
  CHECK(frame_keys == std::vector<std::string>{"position", "rotation", "jacobian", "generalized_jacobian"});
  // the command line's gravity, exactly; the output's numbers read back as the library's doubles, up to the
  // rounding of another build of the same code (the tool and this test are separate programs, inlined apart)
  CHECK(out.at("gravity") == json::array({0.1, -0.2, -9.81}));
  unidyn::Data<double> d(model);
  const VectorXd nle = unidyn::nonLinearEffects(model, d, asEvalReads(model, s.q), s.v);
  CHECK((vec(out.at("nle")) - nle).norm() <= 1e-13 * nle.norm());
  // no frames asked: an empty object
  Setup none = setup;
  none.frames.clear();
  CHECK(evalJson(none, s.toJson()).at("frames") == json::object());
  // the default gravity is the loader's, zero
  const TempDir tmp;
  const Run r = runCli({"eval", kSpaceRobot, "--state", tmp.file("s.json", json{{"q", std::vector<double>(14, 0.0)},
                                                                               {"v", std::vector<double>(14, 0.0)}}
                                                                              .dump())});
  REQUIRE(r.status == 0);
  CHECK(json::parse(r.out).at("gravity") == json::array({0.0, 0.0, 0.0}));
  CHECK(json::parse(r.out).at("base") == "fixed");
}

TEST_CASE("eval: a massless single link (nv 0)", "[eval]") {
  const TempDir tmp;
  const std::string urdf = tmp.file("lone.urdf", "<robot name=\"r\"><link name=\"only\"/></robot>");
  const Setup setup{urdf, "fixed", Vector3d::Zero(), {"only"}};
  const json out = evalJson(setup, json{{"q", json::array()}, {"v", json::array()}, {"tau", json::array()}});
  CHECK(out.at("M") == json::array());
  CHECK(out.at("nle") == json::array());
  CHECK(out.at("qdd") == json::array());
  CHECK(out.at("com").is_null());  // no mass, no centre of mass
  CHECK(out.at("kinetic_energy") == 0.0);
  CHECK(out.at("frames").at("only").at("jacobian") == json(std::vector<json>(6, json::array())));
  // nothing to reduce onto, nothing to eliminate: empty, not an error
  CHECK(out.at("active_dofs") == json::array());
  CHECK(out.at("passive_dofs") == json::array());
  CHECK(out.at("M_reduced") == json::array());
  CHECK(out.at("disturbance_jacobian") == json::array());
  CHECK(out.at("frames").at("only").at("generalized_jacobian") == json(std::vector<json>(6, json::array())));
}

TEST_CASE("eval: a free-floating body without joints (no active DoFs)", "[eval]") {
  const TempDir tmp;
  const std::string urdf = tmp.file("body.urdf", "<robot name=\"r\"><link name=\"body\"><inertial><mass value=\"2\"/>"
                                                 "<inertia ixx=\"1\" iyy=\"2\" izz=\"3\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>"
                                                 "</inertial></link></robot>");
  const Setup setup{urdf, "free-floating", Vector3d::Zero(), {"body"}};
  const json out = evalJson(setup, json{{"q", {0, 0, 0, 0, 0, 0, 1}}, {"v", std::vector<double>(6, 0.1)}});
  CHECK(out.at("active_dofs") == json::array());
  CHECK(out.at("passive_dofs") == json::array({0, 1, 2, 3, 4, 5}));
  CHECK(out.at("M_reduced") == json::array());
  CHECK(out.at("disturbance_jacobian") == json(std::vector<json>(6, json::array())));  // 6 x 0
  CHECK(out.at("frames").at("body").at("generalized_jacobian") == json(std::vector<json>(6, json::array())));
}

TEST_CASE("eval: where the base cannot be eliminated, the reduced keys are null, with a warning", "[eval]") {
  // three point masses, collinear when the joint is at -pi/2 (not at 0, where the loader checks): the whole system
  // then has no inertia about that line, Mp is singular
  const TempDir tmp;
  const std::string point = "<mass value=\"1\"/><inertia ixx=\"0\" iyy=\"0\" izz=\"0\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>";
  const std::string urdf = tmp.file(
      "line.urdf",
      "<robot name=\"r\"><link name=\"a\"><inertial>" + point + "</inertial></link>"
      "<link name=\"c\"><inertial><origin xyz=\"1 0 0\"/>" + point + "</inertial></link>"
      "<joint name=\"f\" type=\"fixed\"><parent link=\"a\"/><child link=\"c\"/></joint>"
      "<link name=\"b\"><inertial><origin xyz=\"0 1 0\"/>" + point + "</inertial></link>"
      "<joint name=\"j\" type=\"continuous\"><origin xyz=\"1 0 0\"/><parent link=\"a\"/><child link=\"b\"/>"
      "<axis xyz=\"0 0 1\"/></joint></robot>");
  const TempDir st;
  const std::vector<std::string> args{"eval", urdf, "--base", "free-floating", "--frames", "b", "--state",
                                      st.file("s.json", json{{"q", {0, 0, 0, 0, 0, 0, 1, -M_PI / 2}},
                                                             {"v", std::vector<double>(7, 0.0)}}.dump())};
  const Run r = runCli(args);
  INFO(show(args, r));
  REQUIRE(r.status == 0);
  CHECK_THAT(r.err, StartsWith("unidyn eval: warning: M_reduced, disturbance_jacobian and generalized_jacobian are "
                               "null: ") && Contains("not positive definite"));
  const json out = json::parse(r.out);
  CHECK(out.at("active_dofs") == json::array({6}));
  CHECK(out.at("M_reduced").is_null());
  CHECK(out.at("disturbance_jacobian").is_null());
  CHECK(out.at("frames").at("b").at("generalized_jacobian").is_null());
  CHECK(out.at("M").size() == 7);  // the rest as always
}

TEST_CASE("eval: the space robot with a free-floating base", "[eval]") {
  checkModel({kSpaceRobot, "free-floating", Vector3d::Zero(), {"base", "arm1_ee", "arm2_link4", "arm2_ee"}}, 12);
}

TEST_CASE("eval: the space robot with a fixed base, gravity on", "[eval]") {
  checkModel({kSpaceRobot, "fixed", kEarth, {"base", "arm1_ee", "arm2_link2"}}, 9);
}

TEST_CASE("eval: the space robot on a mobile base", "[eval]") {
  checkModel({kSpaceRobot, "mobile", kEarth, {"arm1_ee"}}, 3);
}

// ---- example-robot-data (hidden: run by their own ctest entries) ---------------------------------------------

#ifdef UNIDYN_CLI_ROBOTS_DIR
namespace {
std::string robot(const std::string& rel) { return std::string(UNIDYN_CLI_ROBOTS_DIR) + "/" + rel; }

void checkRobot([[maybe_unused]] const Setup& setup, int samples) {
  checkModel(setup, samples);
#ifdef UNIDYN_PIN_REFERENCE
  if (setup.base == "fixed" || setup.base == "free-floating") checkAgainstPinocchio(setup, samples);
#endif
}
}  // namespace

TEST_CASE("eval robots: panda", "[.][robots][panda]") {
  checkRobot({robot("panda_description/urdf/panda.urdf"), "fixed", kEarth,
              {"panda_link0", "panda_link4", "panda_hand", "panda_leftfinger", "panda_hand_tcp"}},
             6);
}

TEST_CASE("eval robots: baxter", "[.][robots][baxter]") {
  checkRobot({robot("baxter_description/urdf/baxter.urdf"), "free-floating", kEarth,
              {"base", "left_gripper", "right_wrist", "head"}},
             4);
}

TEST_CASE("eval robots: talos reduced", "[.][robots][talos]") {
  checkRobot({robot("talos_data/robots/talos_reduced.urdf"), "free-floating", kEarth,
              {"base_link", "left_sole_link", "gripper_right_base_link", "head_2_link"}},
             4);
}

TEST_CASE("eval robots: ur5", "[.][robots][ur5]") {
  checkRobot({robot("ur_description/urdf/ur5_robot.urdf"), "fixed", kEarth, {"world", "tool0", "wrist_2_link"}}, 4);
}
#endif
