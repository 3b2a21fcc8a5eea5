// `unidyn bench`, the benchmark runner, as a separate process: the JSON it prints (one row per model and
// algorithm, medians, allocations per call, workspace size, Pinocchio's side when the build has it) and every
// command-line error. Times are not checked (this machine is shared and noisy); their presence and shape are.
#include <sys/stat.h>

#include <nlohmann/json.hpp>

#include <algorithm>

#include "run.hpp"

using unidyn_cli_test::Run;
using unidyn_cli_test::runCli;
using unidyn_cli_test::show;
using Catch::Matchers::Contains;

namespace {

nlohmann::json benchJson(const std::vector<std::string>& args) {
  const Run r = runCli(args);
  INFO(show(args, r));
  REQUIRE(r.status == 0);
  return nlohmann::json::parse(r.out);
}

}  // namespace

TEST_CASE("unidyn bench --json: one row per model and algorithm", "[bench]") {
  const nlohmann::json j = benchJson({"bench", "space1", "space_robot_2arms", "--algorithms", "aba,crba", "--min-time",
                                      "0.01", "--repetitions", "1", "--states", "5", "--json"});
  REQUIRE(j["results"].size() == 4);
  const std::vector<std::pair<std::string, long>> expected{
      {"space_robot_1arm", 13}, {"space_robot_1arm", 13}, {"space_robot_2arms", 20}, {"space_robot_2arms", 20}};
  for (size_t k = 0; k < 4; ++k) {
    const nlohmann::json& row = j["results"][k];
    INFO(row.dump());
    CHECK(row["model"] == expected[k].first);
    CHECK(row["nv"] == expected[k].second);
    CHECK(row["algorithm"] == (k % 2 == 0 ? "ABA" : "CRBA"));
    CHECK(row["unidyn_ns"].get<double>() > 0);
    CHECK(row["ns_per_dof"].get<double>() * expected[k].second == Approx(row["unidyn_ns"].get<double>()));
    CHECK(row["data_bytes"].get<long>() > 1000);
    if (j["pinocchio"].is_null()) {
      CHECK(row["pinocchio_ns"].is_null());
      CHECK(row["ratio"].is_null());
    } else {
      CHECK(row["pinocchio_ns"].get<double>() > 0);
      CHECK(row["ratio"].get<double>() == Approx(row["unidyn_ns"].get<double>() / row["pinocchio_ns"].get<double>()));
    }
    // Pinocchio loaded by its own URDF parser (a second process, the built-in model written out as URDF), where
    // the build has it: it loaded the same robot (else the runner leaves the column empty and says why)
#if defined(UNIDYN_TEST_PINOCCHIO_URDF)
    CHECK(row["pinocchio_urdf_ns"].get<double>() > 0);
    CHECK((row["pinocchio_urdf_convention"] == "LOCAL" || row["pinocchio_urdf_convention"] == "WORLD"));
    CHECK(row["urdf_ratio"].get<double>() ==
          Approx(row["unidyn_ns"].get<double>() / row["pinocchio_urdf_ns"].get<double>()));
#else
    CHECK(row["pinocchio_urdf_ns"].is_null());
#endif
    // zero allocations per call, where the build counts them (not under the sanitizers)
    if (!row["unidyn_allocs_per_call"].is_null()) CHECK(row["unidyn_allocs_per_call"].get<double>() == 0.0);
    if (!row["pinocchio_allocs_per_call"].is_null()) CHECK(row["pinocchio_allocs_per_call"].get<double>() == 0.0);
  }
  CHECK(j["cpu"].get<std::string>() != "");
}

TEST_CASE("unidyn bench --schur --json: the Schur-complement set", "[bench]") {
  const nlohmann::json j =
      benchJson({"bench", "space1", "space2", "--schur", "--min-time", "0.01", "--repetitions", "1", "--states", "3", "--json"});
  const std::vector<std::string> algorithms{"SCHUR", "SCHUR_EXPLICIT", "FD_REDUCED", "FD_CRBA", "ABA", "GJAC"};
  const std::vector<std::pair<std::string, long>> models{{"space_robot_1arm", 7}, {"space_robot_2arms", 14}};
  REQUIRE(j["results"].size() == algorithms.size() * models.size());
  size_t k = 0;
  for (const auto& [model, d] : models) {
    std::vector<std::string> seen;
    for (size_t n = 0; n < algorithms.size(); ++n, ++k) {
      const nlohmann::json& row = j["results"][k];
      INFO(row.dump());
      CHECK(row["model"] == model);
      CHECK(row["active_dofs"] == d);
      CHECK(row["nv"] == d + 6);
      CHECK(row["unidyn_ns"].get<double>() > 0);
      seen.push_back(row["algorithm"].get<std::string>());
      const bool explicit_path = row["algorithm"] == "SCHUR_EXPLICIT";
      // Pinocchio's counterpart for every method but the explicit reference
      if (j["pinocchio"].is_null() || explicit_path) CHECK(row["pinocchio_ns"].is_null());
      else CHECK(row["pinocchio_ns"].get<double>() > 0);
      // zero allocations per call where counted, except the explicit reference (dense temporaries by design)
      if (!row["unidyn_allocs_per_call"].is_null()) {
        if (explicit_path) CHECK(row["unidyn_allocs_per_call"].get<double>() > 0);
        else CHECK(row["unidyn_allocs_per_call"].get<double>() == 0.0);
      }
      if (!row["pinocchio_allocs_per_call"].is_null()) CHECK(row["pinocchio_allocs_per_call"].get<double>() == 0.0);
    }
    std::sort(seen.begin(), seen.end());
    std::vector<std::string> expected = algorithms;
    std::sort(expected.begin(), expected.end());
    CHECK(seen == expected);
  }
}

#if defined(UNIDYN_TEST_PINOCCHIO_URDF)
// Pinocchio's side by its URDF parser when it goes wrong, through fabricated replies: a program named by
// UNIDYN_PINOCCHIO_URDF_PROGRAM stands in for unidyn_bench_pinocchio_urdf. Each failure leaves the row's URDF column
// empty, says why on stderr, and keeps our own timings (exit status 0); the stand-in that runs the real program
// (and the one that alters only |g(neutral)| in its reply) shows the override itself is taken.
TEST_CASE("unidyn bench: Pinocchio's URDF side, a reply that is not the robot or not a reply", "[bench]") {
  using unidyn_cli_test::TempDir;
  const TempDir dir;
  const std::string real = UNIDYN_TEST_PINOCCHIO_URDF_PROGRAM;
  const auto script = [&](const std::string& name, const std::string& body) {
    const std::string path = dir.file(name, "#!/bin/sh\n" + body + "\n");
    REQUIRE(::chmod(path.c_str(), 0755) == 0);
    return path;
  };
  struct Case {
    std::string program, message;  // message: empty where the URDF column must be filled
  };
  const std::string entry = R"({"name": "space_robot_1arm", "nv": )";
  const std::vector<Case> cases{
      {script("same.sh", "exec '" + real + "' \"$@\""), ""},
      {script("nv.sh", "echo '{\"models\": [" + entry + R"(12, "trace_M_neutral": 1, "gravity_norm_neutral": 1, "ns": {"ABA/LOCAL": 10}}]}')"),
       "space_robot_1arm: not the robot unidyn loaded (nv 12 against unidyn's 13): not compared"},
      {script("trace.sh", "echo '{\"models\": [" + entry + R"(13, "trace_M_neutral": 1, "gravity_norm_neutral": 1, "ns": {"ABA/LOCAL": 10}}]}')"),
       "space_robot_1arm: not the robot unidyn loaded (tr M(neutral) 1.000000 against unidyn's "},
      {script("gravity.sh", "'" + real + "' \"$@\" | sed 's/\"gravity_norm_neutral\":[^,}]*/\"gravity_norm_neutral\":1.5/'"),
       "space_robot_1arm: not the robot unidyn loaded (|g(neutral)| 1.500000 against unidyn's "},
      {script("error.sh", "echo '{\"models\": [{\"name\": \"space_robot_1arm\", \"error\": \"no such link\"}]}'; exit 1"),
       "Pinocchio by its URDF parser, space_robot_1arm: no such link"},
      {script("field.sh", "echo '{\"models\": [{\"name\": \"space_robot_1arm\", \"nv\": \"thirteen\"}]}'"),
       "reply is not what it should be"},
      {script("text.sh", "echo 'Segmentation fault'"), "replied with something other than JSON"},
      {script("object.sh", "echo '{\"pinocchio\": \"4.1.0\"}'"), "reply has no \"models\" array: not compared"},
      {script("silent.sh", "exit 3"), "gave no reply (exit status 3): not compared"},
      {dir.path() + "/missing", "missing gave no reply (exit status 127): not compared"},
  };
  const std::vector<std::string> args{"bench",       "space1", "--algorithms", "aba", "--min-time", "0.01",
                                      "--repetitions", "1",    "--states",     "3",   "--json"};
  for (const Case& c : cases) {
    REQUIRE(::setenv("UNIDYN_PINOCCHIO_URDF_PROGRAM", c.program.c_str(), 1) == 0);
    const Run r = runCli(args);
    INFO(c.program << "\n" << show(args, r));
    REQUIRE(r.status == 0);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    REQUIRE(j["results"].size() == 1);
    const nlohmann::json& row = j["results"][0];
    CHECK(row["unidyn_ns"].get<double>() > 0);
    if (c.message.empty()) {
      CHECK(row["pinocchio_urdf_ns"].get<double>() > 0);
      CHECK_THAT(r.err, !Contains("not compared"));
    } else {
      CHECK(row["pinocchio_urdf_ns"].is_null());
      CHECK(row["urdf_ratio"].is_null());
      CHECK_THAT(r.err, Contains(c.message));
    }
  }
  ::unsetenv("UNIDYN_PINOCCHIO_URDF_PROGRAM");
}

// --repetitions N with Pinocchio: N alternated rounds per model (ours and the mirror's, then the URDF side), every
// round in the JSON, the times their medians and the ratios the medians of each round's ratio. The stand-in counts
// its calls (one a round) and gives no reply in round 2: that round's URDF time is missing, the others stand, and
// its note is said once.
TEST_CASE("unidyn bench --repetitions 3: rounds alternated with Pinocchio's, ratios their median", "[bench]") {
  using unidyn_cli_test::TempDir;
  const TempDir dir;
  const std::string count = dir.path() + "/calls";
  const std::string program = dir.file("count.sh", "#!/bin/sh\necho call >> '" + count + "'\n" +
                                                       "[ \"$(wc -l < '" + count + "')\" -eq 2 ] && exit 3\n" +
                                                       "exec '" + UNIDYN_TEST_PINOCCHIO_URDF_PROGRAM + "' \"$@\"\n");
  REQUIRE(::chmod(program.c_str(), 0755) == 0);
  REQUIRE(::setenv("UNIDYN_PINOCCHIO_URDF_PROGRAM", program.c_str(), 1) == 0);
  const std::vector<std::string> args{"bench",         "space1", "--algorithms", "aba,crba", "--min-time", "0.01",
                                      "--repetitions", "3",      "--states",     "3",        "--json"};
  const Run r = runCli(args);
  ::unsetenv("UNIDYN_PINOCCHIO_URDF_PROGRAM");
  INFO(show(args, r));
  REQUIRE(r.status == 0);
  CHECK(unidyn_cli_test::readFile(count) == "call\ncall\ncall\n");
  const std::string note = "gave no reply (exit status 3): not compared";
  REQUIRE_THAT(r.err, Contains(note));
  CHECK(r.err.find(note) == r.err.rfind(note));
  const nlohmann::json j = nlohmann::json::parse(r.out);
  REQUIRE(j["results"].size() == 2);
  const auto median3 = [](double a, double b, double c) { return std::max(std::min(a, b), std::min(std::max(a, b), c)); };
  for (const nlohmann::json& row : j["results"]) {
    INFO(row.dump());
    const nlohmann::json& rounds = row["rounds"];
    REQUIRE(rounds.size() == 3);
    double u[3], p[3];
    for (int k = 0; k < 3; ++k) {
      u[k] = rounds[k]["unidyn_ns"].get<double>();
      p[k] = rounds[k]["pinocchio_ns"].get<double>();
      CHECK(u[k] > 0);
      CHECK(p[k] > 0);
    }
    CHECK(rounds[1]["pinocchio_urdf_ns"].is_null());
    const double p0 = rounds[0]["pinocchio_urdf_ns"].get<double>(), p2 = rounds[2]["pinocchio_urdf_ns"].get<double>();
    CHECK(row["unidyn_ns"].get<double>() == Approx(median3(u[0], u[1], u[2])).epsilon(1e-12));
    CHECK(row["pinocchio_ns"].get<double>() == Approx(median3(p[0], p[1], p[2])).epsilon(1e-12));
    CHECK(row["ratio"].get<double>() == Approx(median3(u[0] / p[0], u[1] / p[1], u[2] / p[2])).epsilon(1e-12));
    // two rounds with the URDF side: the middle of two is their mean
    CHECK(row["pinocchio_urdf_ns"].get<double>() == Approx(0.5 * (p0 + p2)).epsilon(1e-12));
    CHECK(row["urdf_ratio"].get<double>() == Approx(0.5 * (u[0] / p0 + u[2] / p2)).epsilon(1e-12));
    if (!row["unidyn_allocs_per_call"].is_null()) CHECK(row["unidyn_allocs_per_call"].get<double>() == 0.0);
  }
}
#endif

TEST_CASE("unidyn bench --batch --json: the batch API per state beside the single-state rows", "[bench]") {
  const nlohmann::json j = benchJson({"bench", "space1", "space2", "--batch", "--min-time", "0.01", "--repetitions", "1",
                                      "--states", "6", "--json"});
  // rows in the suite's order of algorithms; 6 states: a full group of four and a last one of two
  const std::vector<std::string> algorithms{"ABA", "RNEA", "CRBA", "ABA_BATCH", "RNEA_BATCH", "CRBA_BATCH"};
  REQUIRE(j["results"].size() == 2 * algorithms.size());
  for (size_t k = 0; k < j["results"].size(); ++k) {
    const nlohmann::json& row = j["results"][k];
    INFO(row.dump());
    CHECK(row["algorithm"] == algorithms[k % algorithms.size()]);
    CHECK(row["model"] == (k < algorithms.size() ? "space_robot_1arm" : "space_robot_2arms"));
    CHECK(row["unidyn_ns"].get<double>() > 0);
    const bool batch = row["algorithm"].get<std::string>().find("_BATCH") != std::string::npos;
    if (batch) CHECK(row["pinocchio_ns"].is_null());  // no Pinocchio counterpart: against our own rows
    if (!row["unidyn_allocs_per_call"].is_null()) CHECK(row["unidyn_allocs_per_call"].get<double>() == 0.0);
  }
}

TEST_CASE("unidyn bench: the table, --no-pinocchio, --base", "[bench]") {
  const Run r = runCli({"bench", "space2", "--base", "fixed", "--algorithms", "rnea", "--no-pinocchio", "--min-time",
                        "0.01", "--repetitions", "1", "--states", "3"});
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("space_robot_2arms") && Contains("RNEA") && Contains("ns/DoF"));
  // a fixed base: 14 arm DoFs
  CHECK_THAT(r.out, Contains("space_robot_2arms      14 RNEA"));
}

TEST_CASE("unidyn bench: command-line errors", "[bench]") {
  struct Case {
    std::vector<std::string> args;
    int status;
    std::string message;
  };
  const std::vector<Case> cases{
      {{"bench", "--algorithms", "aba,fft"}, 2, "unknown algorithm 'fft'"},
      {{"bench", "--algorithms", "fft"}, 2, "expected one of aba, rnea, crba, schur, schur_explicit, fd_reduced"},
      {{"bench", "--schur", "--algorithms", "aba"}, 2, "--schur and --algorithms: give one of them"},
      {{"bench", "--batch", "--algorithms", "aba"}, 2, "--batch and --algorithms: give one of them"},
      {{"bench", "--batch", "--schur"}, 2, "--batch and --schur: give one of them"},
      {{"bench", "--algorithms", ","}, 2, "empty name in ','"},
      {{"bench", "--algorithms", ""}, 2, "empty name in ''"},
      {{"bench", "--min-time", "0"}, 2, "bad --min-time value '0'"},
      {{"bench", "--min-time", "abc"}, 2, "bad --min-time value 'abc'"},
      {{"bench", "--repetitions", "2.5"}, 2, "bad --repetitions value '2.5'"},
      {{"bench", "--states", "0"}, 2, "bad --states value '0'"},
      {{"bench", "--base", "wobbly"}, 2, "bad --base value 'wobbly'"},
      {{"bench", "--json", "--frobnicate"}, 2, "unknown option '--frobnicate'"},
      {{"bench", "--repetitions", "2", "--repetitions", "3"}, 2, "given more than once"},
      {{"bench", "no_such_robot.urdf"}, 1, "'no_such_robot.urdf' is neither a file nor a known model"},
  };
  for (const Case& c : cases) {
    const Run r = runCli(c.args);
    INFO(show(c.args, r));
    CHECK(r.status == c.status);
    CHECK(r.out.empty());
    CHECK_THAT(r.err, Contains(c.message));
  }
}

#if defined(UNIDYN_TEST_SIM_BENCH)
TEST_CASE("unidyn bench --sim --json: the whole run and its parts, per tolerance", "[bench]") {
  const nlohmann::json j = benchJson({"bench", "--sim", "--rtol", "1e-6,1e-8", "--atol", "1e-8,1e-10", "--min-time",
                                      "0.01", "--repetitions", "1", "--json"});
  CHECK(j["scenario"] == "default");
  CHECK(j["method"] == "adams");
  CHECK(j["duration"].get<double>() == 10.0);
  REQUIRE(j["runs"].size() == 2);
  for (size_t k = 0; k < 2; ++k) {
    const nlohmann::json& r = j["runs"][k];
    INFO(r.dump());
    CHECK(r["rtol"].get<double>() == (k == 0 ? 1e-6 : 1e-8));
    CHECK(r["atol"].get<double>() == (k == 0 ? 1e-8 : 1e-10));
    CHECK(r["error"].is_null());
    CHECK(r["rhs_evals"].get<long>() > 50);
    CHECK(r["steps"].get<long>() > 10);
    const double run_s = r["run_s"].get<double>(), rtf = r["realtime_factor"].get<double>();
    CHECK(run_s > 0);
    CHECK(rtf * run_s == Approx(10.0));
    CHECK(r["run_us_per_rhs"].get<double>() == Approx(1e6 * run_s / r["rhs_evals"].get<double>()));
    // the parts: an evaluation costs more than its dynamics alone, and the controller has a cost of its own
    CHECK(r["rhs_us"].get<double>() > 0);
    CHECK(r["dynamics_us"].get<double>() > 0);
    CHECK(r["controller_us"].get<double>() > 0);
    CHECK(r["integrator_us_per_rhs"].get<double>() ==
          Approx(r["run_us_per_rhs"].get<double>() - r["rhs_us"].get<double>()));
  }
  // the tighter tolerance takes more evaluations
  CHECK(j["runs"][1]["rhs_evals"].get<long>() > j["runs"][0]["rhs_evals"].get<long>());
}

TEST_CASE("unidyn bench --sim: the table, a built-in scenario, errors", "[bench]") {
  const std::vector<std::string> args{"bench", "--sim", "--scenario", "fixed-arm", "--min-time", "0.01", "--repetitions", "1"};
  const Run r = runCli(args);
  INFO(show(args, r));
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("unidyn bench --sim: fixed-arm"));
  CHECK_THAT(r.out, Contains("real-time"));
  CHECK_THAT(r.out, Contains("integrator us/RHS"));
  const auto error = [](const std::vector<std::string>& a, const std::string& message) {
    const Run e = runCli(a);
    INFO(show(a, e));
    CHECK(e.status == 2);
    CHECK_THAT(e.err, Contains(message));
  };
  error({"bench", "--sim", "--rtol", "1e-8,0"}, "bad --rtol value '0'");
  error({"bench", "--sim", "--rtol", "1e-8,1e-9,1e-10", "--atol", "1e-9,1e-10"}, "--atol: 2 values for 3 --rtol values");
  error({"bench", "--sim", "--scenario", "defualt"}, "did you mean 'default'?");
  error({"bench", "--sim", "robot.urdf"}, "--sim times a scenario (a .json file)");
}
#endif
