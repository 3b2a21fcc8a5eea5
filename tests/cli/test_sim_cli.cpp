// `unidyn sim`, run as a separate process: the built-in scenarios run and say so; the conservation claims of the
// issue on the held object left alone (10 s, Adams, rtol 1e-10); the CSV's grid, header and digits; the summary's
// JSON keys; the command line overriding the file; a failed run's exit status, flag, time and partial CSV; every
// scenario error naming its key. Only the binary is run: this file does not include the library.

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "run.hpp"

using nlohmann::json;
using namespace unidyn_cli_test;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  size_t col(const std::string& name) const {
    for (size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return k;
    FAIL("no CSV column " << name);
    return 0;
  }
};

Csv readCsv(const std::string& path) {
  std::istringstream in(readFile(path));
  Csv c;
  std::string line;
  REQUIRE(std::getline(in, line));
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) c.header.push_back(cell);
  while (std::getline(in, line)) {
    std::stringstream rs(line);
    std::vector<double> row;
    for (std::string cell; std::getline(rs, cell, ',');) row.push_back(std::stod(cell));
    REQUIRE(row.size() == c.header.size());
    c.rows.push_back(row);
  }
  return c;
}

json runJson(const std::vector<std::string>& args, int status = 0) {
  const Run r = runCli(args);
  INFO(show(args, r));
  REQUIRE(r.status == status);
  return json::parse(r.out);  // exactly one JSON object on stdout
}

void checkScenarioError(const std::string& text, const std::string& message) {
  const TempDir tmp;
  const std::string path = tmp.file("scenario.json", text);
  const std::vector<std::string> args{"sim", path, "--quiet"};
  const Run r = runCli(args);
  INFO(show(args, r));
  CHECK(r.status == 1);
  CHECK(r.out.empty());
  CHECK_THAT(r.err, StartsWith("unidyn sim: error: " + path + ": "));
  CHECK_THAT(r.err, Contains(message));
}

json builtin(const std::string& name) {
  const Run r = runCli({"sim", "--scenario", name, "--print-scenario"});
  REQUIRE(r.status == 0);
  return json::parse(r.out);
}

}  // namespace

TEST_CASE("sim: every built-in scenario runs and reports ok", "[sim]") {
  const Run list = runCli({"sim", "--list"});
  REQUIRE(list.status == 0);
  for (const char* name : {"default", "dual-arm-drift", "fixed-arm", "free-flying", "flexible-base", "flexible-arm",
                           "underactuated"}) {
    CHECK_THAT(list.out, Contains(name));
    const json j = runJson({"sim", "--scenario", name, "--duration", "0.5", "--json", "--quiet"});
    INFO(name << ": " << j.dump());
    CHECK(j.at("status") == "ok");
    CHECK(j.at("final_time").get<double>() == 0.5);
    CHECK(j.at("steps").get<long>() > 0);
    CHECK(j.at("quaternion_norm_error").get<double>() <= 1e-9);  // rtol 1e-8: a few 1e-11
    CHECK(j.at("realtime_factor").get<double>() > 0);
    for (const char* key : {"steps", "rhs_evals", "wall_time_s", "realtime_factor", "momentum_drift", "energy_drift",
                            "quaternion_norm_error", "constraint_error", "status"})
      CHECK(j.contains(key));
  }
}

TEST_CASE("sim: the held object left alone keeps momentum, energy and the grasps for 10 s", "[sim]") {
  // the issue's figures: Adams at rtol 1e-10, no external wrench, free-floating
  const json j = runJson({"sim", "--scenario", "dual-arm-drift", "--json", "--quiet"});
  INFO(j.dump());
  CHECK(j.at("duration").get<double>() == 10);
  CHECK(j.at("rtol").get<double>() == 1e-10);
  CHECK(j.at("momentum_drift").get<double>() <= 1e-9);
  CHECK(j.at("energy_drift").get<double>() <= 1e-8);
  CHECK(j.at("quaternion_norm_error").get<double>() <= 1e-12);
  CHECK(j.at("constraint_error").get<double>() <= 1e-9);
}

TEST_CASE("sim: the default scenario carries the object along its path", "[sim]") {
  const TempDir tmp;
  const std::string csv = tmp.path() + "/run.csv";
  const json j = runJson({"sim", "--csv", csv, "--json", "--quiet"});
  INFO(j.dump());
  CHECK(j.at("status") == "ok");
  CHECK(j.at("method") == "adams");
  CHECK(j.at("duration").get<double>() == 10);
  CHECK(j.at("energy_drift").is_null());  // the controller works on the system
  CHECK(j.at("momentum_drift").get<double>() <= 1e-6);  // joint torques are internal: momentum stays zero
  CHECK(j.at("constraint_error").get<double>() <= 1e-6);
  CHECK(j.at("tracking_error").at("object_position").get<double>() <= 1e-3);
  CHECK(j.at("tracking_error").at("object_rotation").get<double>() <= 1e-3);
  const Csv c = readCsv(csv);
  REQUIRE(c.rows.size() == 1001);  // t = 0, 0.01, ..., 10
  for (size_t r = 0; r < c.rows.size(); ++r) CHECK(c.rows[r][0] == Approx(0.01 * static_cast<double>(r)).margin(1e-12));
  CHECK(c.rows.back()[0] == 10.0);
  CHECK(c.header[0] == "t");
  CHECK(c.header[1] == "q0");
  CHECK(c.header[21] == "q20");
  CHECK(c.header[22] == "v0");
  CHECK(c.header[41] == "v19");
  // the object moved by the path's translation (0.1, 0, 0.05) in world axes, and the base moved the other way
  const size_t ox = c.col("object_x"), oz = c.col("object_z");
  CHECK(c.rows.back()[ox] - c.rows.front()[ox] == Approx(0.1).margin(2e-3));
  CHECK(c.rows.back()[oz] - c.rows.front()[oz] == Approx(0.05).margin(2e-3));
  CHECK(c.rows.back()[1] - c.rows.front()[1] < 0);  // base x
  // every number printed with 17 significant digits (round trip): a value with many digits shows them
  const std::string text = readFile(csv);
  CHECK(text.find("e-") != std::string::npos);
}

TEST_CASE("sim: the command line overrides the scenario; a printed scenario runs as a file", "[sim]") {
  const TempDir tmp;
  const std::string file = tmp.file("default.json", runCli({"sim", "--print-scenario"}).out);
  const json a = runJson({"sim", file, "--duration", "0.2", "--method", "rk4", "--step", "0.002", "--json", "--quiet"});
  CHECK(a.at("method") == "rk4");
  CHECK(a.at("duration").get<double>() == 0.2);
  CHECK(a.at("steps").get<long>() == 100);
  const json b = runJson({"sim", "--duration", "0.2", "--method", "rk4", "--step", "0.002", "--json", "--quiet"});
  CHECK(b.at("steps") == a.at("steps"));
  CHECK(b.at("constraint_error") == a.at("constraint_error"));  // the same run, bit for bit
  const json c = runJson({"sim", file, "--duration", "0.2", "--rtol", "1e-6", "--atol", "1e-8", "--json", "--quiet"});
  CHECK(c.at("rtol").get<double>() == 1e-6);
  CHECK(c.at("atol").get<double>() == 1e-8);
}

TEST_CASE("sim: capture — the hand closes on the tumbling object, the weld keeps total momentum", "[sim]") {
  const TempDir tmp;
  const std::string csv = tmp.path() + "/capture.csv";
  const json j = runJson({"sim", "--scenario", "capture", "--json", "--csv", csv, "--quiet"});
  INFO(j.dump());
  CHECK(j.at("status") == "ok");
  REQUIRE(!j.at("capture").is_null());  // the hand closed
  const json& cap = j.at("capture");
  const double t_capture = cap.at("time").get<double>();
  CHECK(t_capture > 0.5);
  CHECK(t_capture < 5.0);
  CHECK(cap.at("distance").get<double>() == Approx(0.01).margin(1e-6));  // root finding stops on capture.distance
  CHECK(cap.at("energy_lost").get<double>() > 0);  // a perfectly plastic impact
  CHECK(cap.at("momentum_jump").get<double>() <= 1e-12);
  CHECK(cap.at("twist_mismatch").get<double>() <= 1e-12);  // hand and handle move as one after the weld
  CHECK(j.at("momentum_drift").get<double>() <= 1e-9);  // over the whole run, the impact included
  CHECK(j.at("constraint_error").get<double>() <= 1e-9);
  const Csv c = readCsv(csv);
  REQUIRE(c.rows.size() == 1001);  // the output grid t = 0, 0.01, ..., 10: no extra row at the capture instant
  for (size_t r = 0; r < c.rows.size(); ++r) CHECK(c.rows[r][0] == Approx(0.01 * static_cast<double>(r)).margin(1e-12));
  CHECK(c.rows.back()[0] == 10.0);
  const size_t ce = c.col("constraint_error"), cd = c.col("capture_distance");
  size_t before = 0, after = 0;
  for (const std::vector<double>& row : c.rows) {
    INFO("t = " << row[0]);
    if (row[0] < t_capture) {  // an open chain: no constraint yet, and the hand never nearer than the capture distance
      ++before;
      CHECK(std::isnan(row[ce]));
      CHECK(row[cd] > 0.01 - 1e-9);
    } else {
      ++after;
      CHECK(std::isfinite(row[ce]));
      CHECK(row[ce] <= 1e-9);
    }
  }
  CHECK(before > 0);
  CHECK(after > 0);
}

TEST_CASE("sim: capture scenario errors name the key", "[sim]") {
  json s = builtin("capture");
  s["grasps"] = json::array({{{"frame", "arm1_ee"}, {"placement", {{"position", {0, 0, 0.1}}, {"rpy", {0, 0, 0}}}}}});
  checkScenarioError(s.dump(), "capture: a held object (grasps) is not captured: give grasps or capture, not both");
  s = builtin("capture");
  s.erase("object");
  checkScenarioError(s.dump(), "missing key 'object' (capture needs the object)");
  s = builtin("capture");  // an open chain with an object's initial state
  s.erase("capture");
  s.erase("object");
  s["controller"] = {{"type", "none"}};
  checkScenarioError(s.dump(), "initial.object: is for a captured object (capture)");
  s = builtin("default");  // a held object's pose follows from the grasps
  s["initial"]["object"] = {{"position", {0, 1, 0}}};
  checkScenarioError(s.dump(), "initial.object: is for a captured object (capture)");
  s = builtin("capture");
  s["controller"] = {{"type", "pd"}, {"kp", 20}, {"kd", 10}};
  checkScenarioError(s.dump(), "controller.type: pd does not drive a capture (use capture or none)");
  s = builtin("capture");
  s["capture"]["frame"] = "arm1_eef";
  checkScenarioError(s.dump(), "capture.frame: the robot has no frame 'arm1_eef' (did you mean 'arm1_ee'?)");
  s = builtin("capture");
  s["integrator"] = {{"method", "rk4"}};
  checkScenarioError(s.dump(), "integrator.method: a capture finds the moment the hand closes by CVODE's root finding; "
                               "rk4 has none (use adams or bdf)");
}

TEST_CASE("sim: a URDF with a base mode and a state file", "[sim]") {
  const TempDir tmp;
  const std::string urdf = std::string(UNIDYN_SOURCE_DIR) + "/models/space_robot_1arm.urdf";
  std::string state = R"({"q": [0.1, 0.2, 0.3, 0, 0, 0.09983341664682815, 0.9950041652780258, 0.3, -0.6, 0.2, 0.9, -0.3, 0.5, 0.1],
                          "v": [0.01, 0.02, -0.01, 0.05, -0.02, 0.03, 0.2, -0.1, 0.3, 0.1, -0.2, 0.1, 0.4]})";
  const std::string s = tmp.file("state.json", state);
  const json j = runJson({"sim", urdf, "--base", "free-floating", "--state", s, "--duration", "2", "--rtol", "1e-10",
                          "--atol", "1e-12", "--json", "--quiet"});
  INFO(j.dump());
  CHECK(j.at("momentum_drift").get<double>() <= 1e-9);
  CHECK(j.at("energy_drift").get<double>() <= 1e-8);
  CHECK(j.at("constraint_error").is_null());
}

TEST_CASE("sim: a failed run exits 1, names the flag and the time, and writes the CSV up to there", "[sim]") {
  const TempDir tmp;
  json s = builtin("default");
  s["integrator"]["max_steps"] = 5;
  const std::string file = tmp.file("s.json", s.dump());
  const std::string csv = tmp.path() + "/partial.csv";
  const std::vector<std::string> args{"sim", file, "--csv", csv, "--quiet"};
  const Run r = runCli(args);
  INFO(show(args, r));
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("CV_TOO_MUCH_WORK"));
  CHECK_THAT(r.err, Contains("simulation failed at t = "));
  const Csv c = readCsv(csv);
  REQUIRE(!c.rows.empty());
  CHECK(c.rows.front()[0] == 0.0);
  CHECK(c.rows.back()[0] < 10.0);
  CHECK(c.rows.back()[0] > 0.0);  // the last good state, after the last output reached
}

TEST_CASE("sim: --project with BDF holds the grasps; with Adams it fails naming CV_ILL_INPUT", "[sim]") {
  const json j = runJson({"sim", "--scenario", "dual-arm-drift", "--method", "bdf", "--rtol", "1e-8", "--atol", "1e-10",
                          "--duration", "2", "--project", "--json", "--quiet"});
  INFO(j.dump());
  CHECK(j.at("projections").get<long>() > 0);
  CHECK(j.at("constraint_error").get<double>() <= 1e-11);
  CHECK(j.at("quaternion_norm_error").get<double>() <= 1e-14);
  const std::vector<std::string> args{"sim", "--scenario", "dual-arm-drift", "--project", "--duration", "1", "--quiet"};
  const Run r = runCli(args);
  INFO(show(args, r));
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("CV_ILL_INPUT"));
}

TEST_CASE("sim: scenario errors name the key", "[sim]") {
  json s = builtin("default");
  s["integrator"]["rtoll"] = 1e-8;
  checkScenarioError(s.dump(), "integrator: unknown key 'rtoll' (did you mean 'rtol'?)");
  s = builtin("default");
  s["initial"]["q"].erase(20);
  checkScenarioError(s.dump(), "initial.q: expected 21 numbers (nq), got 20");
  s = builtin("default");
  s["initial"]["v"] = json::array({1, 2});
  checkScenarioError(s.dump(), "initial.v: expected 20 numbers (nv), got 2");
  s = builtin("default");
  s["controller"]["type"] = "computed_torqe";
  checkScenarioError(s.dump(), "controller.type: unknown controller 'computed_torqe' (did you mean 'computed_torque'?)");
  s = builtin("default");
  s["integrator"]["method"] = "euler";
  checkScenarioError(s.dump(), "integrator.method: unknown method 'euler'");
  s = builtin("default");
  s["duration"] = -1;
  checkScenarioError(s.dump(), "duration: must be > 0, got -1");
  s = builtin("default");
  s.erase("grasps");
  checkScenarioError(s.dump(), "missing key 'grasps'");
  s = builtin("fixed-arm");
  s["controller"]["target"] = json::array({1, 2, 3});
  checkScenarioError(s.dump(), "controller.target: expected 7 numbers (nq), got 3");
  s = builtin("default");
  s["integrator"]["project"] = "yes";
  checkScenarioError(s.dump(), "integrator.project: expected true or false, got a string");
  s = builtin("fixed-arm");
  s["robot"]["base_stiffness"] = json::array({1, 1, 1, 1, 1, 1});
  checkScenarioError(s.dump(), "robot.base_stiffness: is for a flexible base");
  const Run r = runCli({"sim", "--scenario", "defualt"});
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("unknown scenario 'defualt' (did you mean 'default'?)"));
}
