// `unidyn eval SCENARIO.json --state STATE.json`, run as a separate process: a robot holding a rigid object.
//   - models/space_robot_2arms_scenario.json on its closed state (models/space_robot_2arms_state.json): exactly one
//     JSON object on stdout, nothing on stderr, today's keys for the robot alone (with the scenario's base and
//     passive joint) then `closed_chain` with its six keys and sizes, constraint_error ~ 0;
//   - closed_chain against the library called in this process (closedChainForwardDynamics on the same model);
//   - from the printed numbers alone (the frames' placements and Jacobians, the state's v and the scenario's
//     object): the object's Newton–Euler equation in world axes, Σ f_e + m g = m a_c and
//     Σ (n_e + (p_e − c) × f_e) = I_w ω̇ + ω × I_w ω, and every internal_wrench_basis vector has zero resultant;
//     also on a fixed-base variant with gravity, an off-centre centre of mass and a full inertia, whose state is
//     not closed (a warning, constraint_error > 0: the equation holds all the same);
//   - every scenario error: status 1, nothing on stdout, the message naming the key literally and what was
//     expected (a grasp on a missing frame names the frame); --base and --gravity with a scenario: status 2.
//
// Compile definitions: UNIDYN_CLI, UNIDYN_SOURCE_DIR.

#include <catch2/catch.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run.hpp"
#include "unidyn/cooperative/forward_dynamics.hpp"
#include "unidyn/io/urdf.hpp"
#include "unidyn/io/urdf_writer.hpp"

using json = nlohmann::ordered_json;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using unidyn::Index;

namespace {

using namespace unidyn_cli_test;

const std::string kModels = std::string(UNIDYN_SOURCE_DIR) + "/models/";
const std::string kScenario = kModels + "space_robot_2arms_scenario.json";
const std::string kState = kModels + "space_robot_2arms_state.json";
const std::string kUrdf = kModels + "space_robot_2arms.urdf";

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

double relErr(const VectorXd& a, const VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

/// eval on a scenario: status 0, stdout exactly one JSON object (json::parse rejects anything after it).
json evalScenario(const std::string& scenario, const std::string& state, const std::string& frames, Run* run = nullptr) {
  const std::vector<std::string> args{"eval", scenario, "--state", state, "--frames", frames};
  const Run r = runCli(args);
  INFO(show(args, r));
  REQUIRE(r.status == 0);
  json j;
  REQUIRE_NOTHROW(j = json::parse(r.out));
  REQUIRE(j.is_object());
  if (run) *run = r;
  return j;
}

/// The object's Newton–Euler equation in world axes and the internal wrenches' zero resultant, from eval's printed
/// numbers (grasp 0's frame placement and Jacobian), the state's v and the scenario file; in a closed state also
/// that each grasp frame sits where the object carries it.
void checkObjectEquation(const json& out, const json& scenario, const VectorXd& v, const Vector3d& gravity) {
  const Index nv = out.at("nv").get<Index>();
  const json& cc = out.at("closed_chain");
  const json& grasps = scenario.at("grasps");
  const size_t m = grasps.size();
  // the object's pose through grasp 0: frame pose · placement
  const json& f0 = out.at("frames").at(grasps[0].at("frame").get<std::string>());
  const Matrix3d R_f0 = mat(f0.at("rotation"), 3);
  const Vector3d p_f0 = vec(f0.at("position"));
  const Matrix3d R_p = unidyn::urdf::rpyToRotation(Vector3d(vec(grasps[0].at("placement").at("rpy"))));
  const Matrix3d R = R_f0 * R_p;
  const Vector3d p_o = p_f0 + R_f0 * vec(grasps[0].at("placement").at("position"));
  // its angular velocity: that of grasp frame 0 (world-aligned Jacobian, angular rows first)
  const Vector3d w = (mat(f0.at("jacobian"), nv) * v).head<3>();
  const json& object = scenario.at("object");
  const double mass = object.at("mass").get<double>();
  const Vector3d com = object.contains("com") ? Vector3d(vec(object.at("com"))) : Vector3d::Zero();
  const Matrix3d Ic = mat(object.at("inertia"), 3);
  const Vector3d rc = R * com, c = p_o + rc;
  const Matrix3d Iw = R * Ic * R.transpose();
  const VectorXd acc = vec(cc.at("object_acceleration"));
  REQUIRE(acc.size() == 6);
  const Vector3d wd = acc.head<3>(), a_o = acc.tail<3>();
  const Vector3d a_c = a_o + wd.cross(rc) + w.cross(w.cross(rc));

  // where grasp e's wrench acts: its frame's origin as the object carries it (object pose · placement_e⁻¹), the
  // robot frame's own origin in a closed state
  const auto framePosition = [&](size_t e) {
    const Matrix3d R_pe = unidyn::urdf::rpyToRotation(Vector3d(vec(grasps[e].at("placement").at("rpy"))));
    const Vector3d p_pe = vec(grasps[e].at("placement").at("position"));
    return Vector3d(p_o - R * R_pe.transpose() * p_pe);
  };
  if (cc.at("constraint_error").get<double>() <= 1e-12)
    for (size_t e = 0; e < m; ++e) {
      const Vector3d p_e = vec(out.at("frames").at(grasps[e].at("frame").get<std::string>()).at("position"));
      CHECK((p_e - framePosition(e)).norm() <= 1e-12);
    }
  Vector3d F = mass * gravity, N = Vector3d::Zero();
  REQUIRE(cc.at("grasp_wrenches").size() == m);
  double scale = 1.0;
  for (size_t e = 0; e < m; ++e) {
    const VectorXd fe = vec(cc.at("grasp_wrenches")[e]);
    REQUIRE(fe.size() == 6);
    F += fe.tail<3>();
    N += fe.head<3>() + (framePosition(e) - c).cross(Vector3d(fe.tail<3>()));
    scale = std::max(scale, fe.cwiseAbs().maxCoeff());
  }
  const Vector3d F_want = mass * a_c, N_want = Iw * wd + w.cross(Iw * w);
  scale = std::max({scale, F_want.cwiseAbs().maxCoeff(), N_want.cwiseAbs().maxCoeff()});
  INFO("force " << F.transpose() << " vs m a_c " << F_want.transpose());
  INFO("moment " << N.transpose() << " vs " << N_want.transpose());
  CHECK((F - F_want).cwiseAbs().maxCoeff() <= 1e-9 * scale);
  CHECK((N - N_want).cwiseAbs().maxCoeff() <= 1e-9 * scale);

  // internal wrenches: 6(m − 1) vectors of 6m numbers, each with zero resultant on the object (about its origin)
  const json& basis = cc.at("internal_wrench_basis");
  REQUIRE(basis.size() == 6 * (m - 1));
  MatrixXd B(6 * static_cast<Index>(m), static_cast<Index>(basis.size()));
  for (size_t k = 0; k < basis.size(); ++k) {
    const VectorXd b = vec(basis[k]);
    REQUIRE(b.size() == 6 * static_cast<Index>(m));
    B.col(static_cast<Index>(k)) = b;
    Vector3d f = Vector3d::Zero(), n = Vector3d::Zero();
    for (size_t e = 0; e < m; ++e) {
      const Eigen::Matrix<double, 6, 1> we = b.segment<6>(6 * static_cast<Index>(e));
      f += we.tail<3>();
      n += we.head<3>() + (framePosition(e) - p_o).cross(Vector3d(we.tail<3>()));
    }
    const double s = std::max(1.0, b.cwiseAbs().maxCoeff());
    INFO("internal wrench " << k << ": resultant " << f.transpose() << " " << n.transpose());
    CHECK(f.cwiseAbs().maxCoeff() <= 1e-12 * s);
    CHECK(n.cwiseAbs().maxCoeff() <= 1e-12 * s);
  }
  if (B.cols() > 0) CHECK(Eigen::FullPivLU<MatrixXd>(B).rank() == B.cols());  // a basis: independent
}

/// The closed_chain keys against closedChainForwardDynamics called here on the model the scenario describes.
void checkAgainstLibrary(const json& out, const unidyn::Model<double>& model, const unidyn::RigidObject<double>& object,
                         const std::vector<unidyn::Grasp<double>>& grasps, const json& state) {
  const unidyn::CooperativeSystem<double> sys(model, object, grasps);
  unidyn::ClosedChainWorkspace<double> ws(sys);
  unidyn::Data<double> d(model);
  VectorXd q = vec(state.at("q"));
  if (model.baseDofs() == 6) q.segment<4>(3).normalize();
  const VectorXd v = vec(state.at("v")), tau = vec(state.at("tau"));
  unidyn::closedChainForwardDynamics(sys, d, ws, q, v, tau);
  const json& cc = out.at("closed_chain");
  CHECK(relErr(vec(cc.at("qdd")), ws.qdd) <= 1e-12);
  CHECK(std::abs(cc.at("condition").get<double>() - ws.condition) <= 1e-9 * ws.condition);
}

json readJson(const std::string& path) { return json::parse(readFile(path)); }

/// A scenario with the URDF by absolute path, to break one piece of at a time.
json goodScenario() {
  json s = readJson(kScenario);
  s["robot"]["urdf"] = kUrdf;
  return s;
}

/// eval on the scenario text: status 1, nothing on stdout, "unidyn eval: error: <scenario path>: <message>".
void checkScenarioError(const std::string& text, const std::string& message) {
  const TempDir tmp;
  const std::string path = tmp.file("scenario.json", text);
  const std::vector<std::string> args{"eval", path, "--state", kState};
  const Run r = runCli(args);
  INFO(show(args, r));
  CHECK(r.status == 1);
  CHECK(r.out.empty());
  CHECK_THAT(r.err, StartsWith("unidyn eval: error: " + path + ": "));
  CHECK_THAT(r.err, Contains(message));
}

}  // namespace

TEST_CASE("eval scenario: the models/ dual-arm scenario on its closed state", "[eval][scenario]") {
  Run r;
  const json out = evalScenario(kScenario, kState, "arm1_ee,arm2_ee", &r);
  CHECK(r.err.empty());  // closed, regular: no warning
  std::vector<std::string> keys;
  for (const auto& item : out.items()) keys.push_back(item.key());
  CHECK(keys == std::vector<std::string>{"nq", "nv", "base", "gravity", "M", "nle", "qdd", "momentum", "com",
                                         "kinetic_energy", "active_dofs", "passive_dofs", "M_reduced",
                                         "disturbance_jacobian", "frames", "closed_chain"});
  CHECK(out.at("base") == "free-floating");
  CHECK(out.at("nv") == 20);
  // the scenario's passive joint arm1_joint4 (v index 6 + 3) is passive, beside the base's six
  CHECK(out.at("passive_dofs") == json::array({0, 1, 2, 3, 4, 5, 9}));
  const json& cc = out.at("closed_chain");
  keys.clear();
  for (const auto& item : cc.items()) keys.push_back(item.key());
  CHECK(keys == std::vector<std::string>{"qdd", "object_acceleration", "grasp_wrenches", "internal_wrench_basis",
                                         "constraint_error", "condition"});
  CHECK(cc.at("qdd").size() == 20);
  CHECK(cc.at("object_acceleration").size() == 6);
  CHECK(cc.at("grasp_wrenches").size() == 2);
  CHECK(cc.at("internal_wrench_basis").size() == 6);
  CHECK(cc.at("internal_wrench_basis")[0].size() == 12);
  CHECK(cc.at("constraint_error").get<double>() <= 1e-12);
  CHECK(cc.at("condition").get<double>() >= 1.0);
  // the robot holding the object moves differently from the robot alone
  CHECK(relErr(vec(cc.at("qdd")), vec(out.at("qdd"))) > 1e-6);

  const json scenario = readJson(kScenario), state = readJson(kState);
  checkObjectEquation(out, scenario, vec(state.at("v")), Vector3d::Zero());

  // against the library, on the model loaded as the scenario says
  unidyn::urdf::LoadOptions o;
  o.base = unidyn::BaseMode::FreeFloating;
  o.passive.push_back({"arm1_joint4", unidyn::ForceLaw::SpringDamper, 50.0, 0.5, -1});
  o.warning = [](const std::string&) {};
  const unidyn::Model<double> model = unidyn::urdf::loadModel(kUrdf, o);
  unidyn::RigidObject<double> object;
  object.mass = 20.0;
  object.inertia = 0.5 * Matrix3d::Identity();
  std::vector<unidyn::Grasp<double>> grasps{
      {model.frameId("arm1_ee"), unidyn::Transform<double>::fromPose(Matrix3d::Identity(), Vector3d(0, 0, 0.1))},
      {model.frameId("arm2_ee"),
       unidyn::Transform<double>::fromPose(unidyn::urdf::rpyToRotation(Vector3d(3.141592653589793, 0, 0)),
                                           Vector3d(0, 0, 0.1))}};
  checkAgainstLibrary(out, model, object, grasps, state);
}

TEST_CASE("eval scenario: fixed base, gravity, an off-centre object, an open state", "[eval][scenario]") {
  json scenario = goodScenario();
  scenario["robot"] = {{"urdf", kUrdf}, {"base", "fixed"}, {"gravity", {0.0, 0.0, -9.81}}};
  scenario["object"] = {{"mass", 7.5},
                        {"com", {0.02, -0.03, 0.05}},
                        {"inertia", {{0.3, 0.01, -0.02}, {0.01, 0.25, 0.015}, {-0.02, 0.015, 0.2}}}};
  scenario["grasps"][1]["placement"]["position"] = {0.001, 0.0, 0.1};  // not closed: off by 1 mm
  const json closed = readJson(kState);
  const VectorXd q = vec(closed.at("q")).tail(14), v = vec(closed.at("v")).tail(14);
  json state{{"q", std::vector<double>(q.data(), q.data() + 14)},
             {"v", std::vector<double>(v.data(), v.data() + 14)},
             {"tau", {1.0, -2.0, 0.5, 0.0, 3.0, -1.0, 0.25, -1.0, 2.0, -0.5, 1.0, -3.0, 1.0, -0.25}}};
  const TempDir tmp;
  Run r;
  const json out = evalScenario(tmp.file("s.json", scenario.dump()), tmp.file("q.json", state.dump()),
                                "arm1_ee,arm2_ee", &r);
  CHECK_THAT(r.err, StartsWith("unidyn eval: warning: closed_chain: the state does not close the grasps"));
  CHECK(out.at("base") == "fixed");
  CHECK(out.at("passive_dofs") == json::array());
  const double err = out.at("closed_chain").at("constraint_error").get<double>();
  CHECK(err > 0.9e-3);
  CHECK(err < 1.1e-3);
  checkObjectEquation(out, scenario, v, Vector3d(0, 0, -9.81));
}

TEST_CASE("eval scenario: one grasp, and a redundant (singular) second grasp on the same body", "[eval][scenario]") {
  // arm1 alone holds the object; then arm1_link7, the body arm1_ee is on, grasps it too: the grasp system is
  // singular (its 12 rows have rank 6), with a warning, and the motion is the one-grasp motion
  json one = goodScenario();
  one["grasps"].erase(1);
  json two = goodScenario();
  two["grasps"][1] = {{"frame", "arm1_link7"}, {"placement", {{"position", {0.0, 0.0, 0.2}}, {"rpy", {0.0, 0.0, 0.0}}}}};
  const TempDir tmp;
  Run r1, r2;
  const json out1 = evalScenario(tmp.file("one.json", one.dump()), kState, "arm1_ee", &r1);
  const json out2 = evalScenario(tmp.file("two.json", two.dump()), kState, "arm1_ee,arm1_link7", &r2);
  CHECK(r1.err.empty());
  CHECK(out1.at("closed_chain").at("grasp_wrenches").size() == 1);
  CHECK(out1.at("closed_chain").at("internal_wrench_basis") == json::array());
  CHECK_THAT(r2.err, StartsWith("unidyn eval: warning: closed_chain: the grasp system is singular (rank 6 of 12"));
  const json &c1 = out1.at("closed_chain"), &c2 = out2.at("closed_chain");
  CHECK(c2.at("constraint_error").get<double>() <= 1e-12);
  CHECK(relErr(vec(c2.at("qdd")), vec(c1.at("qdd"))) <= 1e-8);
  CHECK(relErr(vec(c2.at("object_acceleration")), vec(c1.at("object_acceleration"))) <= 1e-8);
  checkObjectEquation(out1, one, vec(readJson(kState).at("v")), Vector3d::Zero());
  checkObjectEquation(out2, two, vec(readJson(kState).at("v")), Vector3d::Zero());
}

TEST_CASE("eval scenario: the URDF is found relative to the scenario file", "[eval][scenario]") {
  const TempDir tmp;
  const std::string dir = tmp.path() + "/sub";
  fs::create_directory(dir);
  fs::copy_file(kUrdf, dir + "/robot.urdf");
  json scenario = readJson(kScenario);
  scenario["robot"]["urdf"] = "robot.urdf";
  const std::string path = dir + "/scenario.json";
  std::ofstream(path) << scenario.dump();
  const json out = evalScenario(path, kState, "base");
  CHECK(out.at("closed_chain").at("constraint_error").get<double>() <= 1e-12);
  scenario["robot"]["urdf"] = "none.urdf";
  checkScenarioError(scenario.dump(), "robot.urdf: ");
  checkScenarioError(scenario.dump(), "none.urdf: cannot open file");
}

TEST_CASE("eval scenario: errors name the key and what was expected", "[eval][scenario]") {
  checkScenarioError("[1]", "expected a JSON object with keys robot, object, grasps, got an array");
  checkScenarioError("{\"robot\": {}, \"robot\": {}}", "key 'robot' given more than once");
  checkScenarioError("{\"robot\": ", "invalid JSON");
  json s = goodScenario();
  s["objects"] = s["object"];
  checkScenarioError(s.dump(), "unknown key 'objects' (did you mean 'object'?); expected robot, object, grasps");
  s = goodScenario();
  s.erase("grasps");
  checkScenarioError(s.dump(), "missing key 'grasps'");
  s = goodScenario();
  s["robot"].erase("urdf");
  checkScenarioError(s.dump(), "robot: missing key 'urdf'");
  s = goodScenario();
  s["robot"]["gravity"] = {0.0, -9.81};
  checkScenarioError(s.dump(), "robot.gravity: expected an array of 3 numbers (m/s^2, world coordinates), got 2 entries");
  s = goodScenario();
  s["robot"]["base"] = "floating";
  checkScenarioError(s.dump(), "robot.base: unknown base mode 'floating'");
  s = goodScenario();
  s["robot"]["passive"][0]["joint"] = "arm1_joint9";
  checkScenarioError(s.dump(), "robot.passive[0].joint: the robot has no joint 'arm1_joint9' (did you mean");
  s = goodScenario();
  s["robot"]["passive"][0]["joint"] = "root_joint";
  checkScenarioError(s.dump(), "robot.passive[0].joint: 'root_joint' is the base joint");
  s = goodScenario();
  s["robot"]["passive"][0]["law"] = "spring";
  checkScenarioError(s.dump(), "robot.passive[0].law: unknown force law 'spring'");
  s = goodScenario();
  s["robot"]["passive"][0]["stiffness"] = -1.0;
  checkScenarioError(s.dump(), "robot.passive[0].stiffness: must be >= 0, got -1");
  s = goodScenario();
  s["robot"]["passive"][0]["law"] = "free";
  checkScenarioError(s.dump(), "robot.passive[0].stiffness: only a spring-damper law has a stiffness");
  s = goodScenario();
  s["robot"]["passive"][0]["spring"] = 1.0;
  checkScenarioError(s.dump(), "robot.passive[0]: unknown key 'spring'");
  s = goodScenario();
  s["object"]["mass"] = -1.0;
  checkScenarioError(s.dump(), "object.mass: must be > 0, got -1");
  s = goodScenario();
  s["object"]["mass"] = "20";
  checkScenarioError(s.dump(), "object.mass: expected a number > 0 (kg), got a string");
  s = goodScenario();
  s["object"]["inertia"][0][1] = 0.1;
  checkScenarioError(s.dump(), "object.inertia is not symmetric");
  s = goodScenario();
  s["object"]["inertia"][2] = {0.0, 0.5};
  checkScenarioError(s.dump(), "object.inertia[2]: expected an array of 3 numbers");
  s = goodScenario();
  s["grasps"] = json::array();
  checkScenarioError(s.dump(), "grasps: expected a non-empty array of grasps, got an empty array");
  s = goodScenario();
  s["grasps"][1]["frame"] = "arm3_ee";
  checkScenarioError(s.dump(), "grasps[1].frame: the robot has no frame 'arm3_ee'");
  s = goodScenario();
  s["grasps"][1]["frame"] = 2;
  checkScenarioError(s.dump(), "grasps[1].frame: expected a frame name of the robot (a string), got a number");
  s = goodScenario();
  s["grasps"][1]["frame"] = "arm1_ee";
  checkScenarioError(s.dump(), "grasps[1].frame: frame 'arm1_ee' already grasps (grasps[0])");
  s = goodScenario();
  s["grasps"][0]["placement"]["rpy"] = {0.0, 0.0};
  checkScenarioError(s.dump(), "grasps[0].placement.rpy: expected an array of 3 numbers (roll, pitch, yaw in rad), got 2 entries");
  s = goodScenario();
  s["grasps"][1]["placement"]["position"][2] = "0.1";
  checkScenarioError(s.dump(), "grasps[1].placement.position[2]: expected a number, got a string");
  s = goodScenario();
  s["grasps"][1]["placement"]["orientation"] = {0.0, 0.0, 0.0};
  checkScenarioError(s.dump(), "grasps[1].placement: unknown key 'orientation'; expected position, rpy");
  s = goodScenario();
  s["grasps"][0]["placement"].erase("position");
  checkScenarioError(s.dump(), "grasps[0].placement: missing key 'position'");
  s = goodScenario();
  s["grasps"][0].erase("placement");
  checkScenarioError(s.dump(), "grasps[0]: missing key 'placement'");
  // the state is read against the scenario's robot (free-floating: nq 21)
  const TempDir tmp;
  const std::vector<std::string> args{"eval", tmp.file("s.json", goodScenario().dump()), "--state",
                                      tmp.file("q.json", "{\"q\": [0], \"v\": [0]}")};
  const Run r = runCli(args);
  INFO(show(args, r));
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("q: expected 21 numbers (nq), got 1"));
}

TEST_CASE("eval scenario: --base and --gravity belong to the scenario", "[eval][scenario]") {
  for (const std::vector<std::string>& extra :
       std::vector<std::vector<std::string>>{{"--base", "fixed"}, {"--gravity", "0", "0", "-9.81"}}) {
    std::vector<std::string> args{"eval", kScenario, "--state", kState};
    args.insert(args.end(), extra.begin(), extra.end());
    const Run r = runCli(args);
    INFO(show(args, r));
    CHECK(r.status == 2);
    CHECK(r.out.empty());
    CHECK_THAT(r.err, Contains("option '" + extra[0] + "' with a scenario: the scenario sets it"));
  }
  // a URDF still evaluates as before: no closed_chain key
  const std::vector<std::string> args{"eval", kUrdf, "--base", "free-floating", "--state", kState};
  const Run r = runCli(args);
  INFO(show(args, r));
  REQUIRE(r.status == 0);
  CHECK_FALSE(json::parse(r.out).contains("closed_chain"));
}
