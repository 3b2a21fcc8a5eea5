// The `unidyn` command-line tool, run as a separate process: exit statuses and streams of every error case,
// `unidyn info` on small URDFs of tests/cli/urdf (exact values), and — hidden, run by their own ctest entries when
// example-robot-data is found — on real robots, checked against the URDF read independently with urdfdom.
//
// Compile definitions: UNIDYN_CLI (the binary), UNIDYN_CLI_TEST_DIR (tests/cli), and UNIDYN_CLI_ROBOTS_DIR
// (example-robot-data's robots/) when configured.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <urdf_parser/urdf_parser.h>
#include <vector>

#include "run.hpp"

using nlohmann::json;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

using namespace unidyn_cli_test;

const std::string kUrdfDir = std::string(UNIDYN_CLI_TEST_DIR) + "/urdf/";

/// `unidyn info <args> --json`, which must succeed, print only JSON on stdout and nothing on stderr.
json infoJson(std::vector<std::string> args) {
  args.insert(args.begin(), "info");
  args.push_back("--json");
  const Run r = runCli(args);
  INFO(show(args, r));
  REQUIRE(r.status == 0);
  CHECK(r.err.empty());
  json j;
  REQUIRE_NOTHROW(j = json::parse(r.out));  // the whole output: one object, nothing after it
  REQUIRE(j.is_object());
  return j;
}

/// A usage error: status 2, nothing on stdout, the message and the usage on stderr.
void checkUsageError(const std::vector<std::string>& args, const std::string& message) {
  const Run r = runCli(args);
  INFO(show(args, r));
  CHECK(r.status == 2);
  CHECK(r.out.empty());
  CHECK_THAT(r.err, Contains(message) && Contains("usage: unidyn"));
}

/// A load error: status 1, nothing on stdout, "unidyn info: error: <message>" on stderr.
void checkLoadError(const std::string& path, const std::string& message, const std::string& base = "fixed") {
  for (bool json_mode : {false, true}) {
    std::vector<std::string> args{"info", path, "--base", base};
    if (json_mode) args.push_back("--json");
    const Run r = runCli(args);
    INFO(show(args, r));
    CHECK(r.status == 1);
    CHECK(r.out.empty());
    CHECK_THAT(r.err, StartsWith("unidyn info: error: ") && Contains(message));
  }
}

// ---- checks on the JSON ------------------------------------------------------------------------------------

/// No NaN or infinity anywhere (JSON has neither; the tool writes null).
void checkFinite(const json& j) {
  if (j.is_number_float()) CHECK(std::isfinite(j.get<double>()));
  if (j.is_structured())
    for (const json& e : j) checkFinite(e);
}

std::optional<double> opt(const json& j) { return j.is_null() ? std::nullopt : std::optional<double>(j.get<double>()); }

const json& jointNamed(const json& info, const std::string& name) {
  for (const json& jt : info.at("joints"))
    if (jt.at("name") == name) return jt;
  FAIL("no joint named " << name);
  throw std::logic_error("unreachable");
}

const json& frameNamed(const json& info, const std::string& name) {
  for (const json& f : info.at("frames"))
    if (f.at("name") == name) return f;
  FAIL("no frame named " << name);
  throw std::logic_error("unreachable");
}

/// Invariants of every `info --json` output: keys and types, contiguous q and v coordinates summing to nq and
/// nv, per-coordinate and per-DoF arrays of the right length, the base joint matching the base mode, frames.
void checkStructure(const json& info, const std::string& base) {
  for (const char* key : {"nq", "nv", "base", "mass", "gravity", "joints", "frames", "mimic", "warnings"})
    REQUIRE(info.contains(key));
  checkFinite(info);
  CHECK(info.at("base") == base);
  CHECK(info.at("gravity").size() == 3);
  CHECK(info.at("mass").get<double>() >= 0.0);
  const json& joints = info.at("joints");
  REQUIRE(joints.size() >= 1);
  CHECK(info.at("bodies") == joints.size());
  long q = 0, v = 0;
  std::set<std::string> bodies;
  for (const json& jt : joints) {
    INFO("joint " << jt.dump());
    CHECK(jt.at("q_index") == q);
    CHECK(jt.at("v_index") == v);
    const long nq = jt.at("nq"), nv = jt.at("nv");
    q += nq;
    v += nv;
    CHECK(jt.at("lower").size() == size_t(nq));
    CHECK(jt.at("upper").size() == size_t(nq));
    CHECK(jt.at("velocity_limit").size() == size_t(nv));
    CHECK(jt.at("effort_limit").size() == size_t(nv));
    CHECK(jt.at("force_laws").size() == size_t(nv));
    for (size_t k = 0; k < size_t(nq); ++k) {
      const auto lo = opt(jt.at("lower")[k]), hi = opt(jt.at("upper")[k]);
      if (lo && hi) CHECK(*lo <= *hi);
    }
    // parents come first (depth-first order)
    if (jt.at("parent_body").is_null()) CHECK(bodies.empty());
    else CHECK(bodies.count(jt.at("parent_body").get<std::string>()) == 1);
    bodies.insert(jt.at("body").get<std::string>());
  }
  CHECK(info.at("nq") == q);
  CHECK(info.at("nv") == v);

  const json& root = joints[0];
  CHECK(root.at("name") == "root_joint");
  CHECK(root.at("q_index") == 0);
  const std::map<std::string, std::tuple<std::string, int, int, std::string>> base_joint{
      {"fixed", {"fixed", 0, 0, ""}},
      {"free-floating", {"free", 7, 6, "free"}},
      {"free-flying", {"free", 7, 6, "prescribed"}},
      {"flexible", {"free", 7, 6, "spring-damper"}},
      {"mobile", {"planar", 3, 3, "active"}}};
  const auto& [type, nq, nv, law] = base_joint.at(base);
  CHECK(root.at("type") == type);
  CHECK(root.at("nq") == nq);
  CHECK(root.at("nv") == nv);
  for (const json& l : root.at("force_laws")) CHECK(l == law);

  // frames: one per body first, then the merged links
  const json& frames = info.at("frames");
  REQUIRE(frames.size() == joints.size() + info.at("merged_links").size());
  for (size_t f = 0; f < frames.size(); ++f) {
    const json& fr = frames[f];
    CHECK(bodies.count(fr.at("body").get<std::string>()) == 1);
    CHECK(fr.at("position").size() == 3);
    REQUIRE(fr.at("quaternion").size() == 4);
    double n2 = 0;
    for (const json& c : fr.at("quaternion")) n2 += c.get<double>() * c.get<double>();
    CHECK(n2 == Approx(1.0).epsilon(1e-12));
    if (f < joints.size()) {
      CHECK(fr.at("name") == joints[f].at("body"));
      CHECK(fr.at("merged_link") == false);
    } else {
      CHECK(fr.at("name") == info.at("merged_links")[f - joints.size()]);
      CHECK(fr.at("merged_link") == true);
    }
  }
}

// ---- the URDF read independently (urdfdom), for the robots ------------------------------------------------

struct UrdfFacts {
  double mass = 0;
  int nq = 0, nv = 0;  // of the joints below the root
  size_t fixed = 0, mimic = 0;
  std::map<std::string, urdf::JointConstSharedPtr> moving;  // by name
};

UrdfFacts urdfFacts(const std::string& path) {
  const urdf::ModelInterfaceSharedPtr m = urdf::parseURDFFile(path);
  REQUIRE(m);
  UrdfFacts f;
  for (const auto& [name, link] : m->links_)
    if (link->inertial) f.mass += link->inertial->mass;
  for (const auto& [name, j] : m->joints_) {
    if (j->mimic && j->type != urdf::Joint::FIXED) ++f.mimic;  // a mimic tag on a merged fixed joint is moot
    switch (j->type) {
      case urdf::Joint::FIXED: ++f.fixed; continue;
      case urdf::Joint::FLOATING: f.nq += 7; f.nv += 6; break;
      case urdf::Joint::PLANAR: f.nq += 3; f.nv += 3; break;
      default: f.nq += 1; f.nv += 1;
    }
    f.moving[name] = j;
  }
  return f;
}

/// `info --json` on a URDF, for every base mode, against what urdfdom reads from the file.
[[maybe_unused]] void checkAgainstUrdf(const std::string& path) {  // used by the robot tests only
  const UrdfFacts facts = urdfFacts(path);
  const std::map<std::string, std::pair<int, int>> base_size{
      {"fixed", {0, 0}}, {"free-floating", {7, 6}}, {"free-flying", {7, 6}}, {"flexible", {7, 6}}, {"mobile", {3, 3}}};
  for (const auto& [base, size] : base_size) {
    INFO("--base " << base);
    const json info = infoJson({path, "--base", base});
    checkStructure(info, base);
    CHECK(info.at("nq") == facts.nq + size.first);
    CHECK(info.at("nv") == facts.nv + size.second);
    CHECK(info.at("mass").get<double>() == Approx(facts.mass).epsilon(1e-12));
    CHECK(info.at("joints").size() == facts.moving.size() + 1);
    CHECK(info.at("merged_links").size() == facts.fixed);
    CHECK(info.at("mimic").size() == facts.mimic);
    CHECK(info.at("warnings").size() >= facts.mimic);
    for (size_t k = 1; k < info.at("joints").size(); ++k) {
      const json& jt = info.at("joints")[k];
      INFO("joint " << jt.at("name"));
      const auto it = facts.moving.find(jt.at("name").get<std::string>());
      REQUIRE(it != facts.moving.end());
      const urdf::Joint& uj = *it->second;
      CHECK(jt.at("body") == uj.child_link_name);
      CHECK(jt.at("type") == (uj.type == urdf::Joint::PRISMATIC ? "prismatic"
                              : uj.type == urdf::Joint::FLOATING ? "free"
                              : uj.type == urdf::Joint::PLANAR   ? "planar"
                                                                 : "revolute"));
      for (const json& l : jt.at("force_laws")) CHECK(l == "active");
      const bool limited = uj.type == urdf::Joint::REVOLUTE || uj.type == urdf::Joint::PRISMATIC;
      if (limited) {
        CHECK(opt(jt.at("lower")[0]) == uj.limits->lower);
        CHECK(opt(jt.at("upper")[0]) == uj.limits->upper);
      } else {
        for (const json& x : jt.at("lower")) CHECK(x.is_null());
        for (const json& x : jt.at("upper")) CHECK(x.is_null());
      }
      if (uj.limits && (limited || uj.type == urdf::Joint::CONTINUOUS)) {
        CHECK(opt(jt.at("velocity_limit")[0]) == uj.limits->velocity);
        CHECK(opt(jt.at("effort_limit")[0]) == uj.limits->effort);
      } else {
        for (const json& x : jt.at("velocity_limit")) CHECK(x.is_null());
        for (const json& x : jt.at("effort_limit")) CHECK(x.is_null());
      }
    }
  }
}

/// The table output of a robot: status 0, nothing on stderr, every joint named.
[[maybe_unused]] void checkTables(const std::string& path, const std::string& base) {  // used by the robot tests only
  const std::vector<std::string> args{"info", path, "--base", base};
  const Run r = runCli(args);
  INFO(show(args, r));
  REQUIRE(r.status == 0);
  CHECK(r.err.empty());
  for (const auto& [name, j] : urdfFacts(path).moving) CHECK_THAT(r.out, Contains(name));
}

}  // namespace

// ---- command line ------------------------------------------------------------------------------------------

TEST_CASE("cli: help goes to stdout with status 0", "[cli]") {
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"--help"}, {"-h"}, {"help"}, {"info", "--help"}, {"info", "-h"}, {"help", "info"},
           {"info", "robot.urdf", "--base", "free-floating", "--help"}}) {
    const Run r = runCli(args);
    INFO(show(args, r));
    CHECK(r.status == 0);
    CHECK(r.err.empty());
    CHECK_THAT(r.out, StartsWith("usage: unidyn"));
  }
  CHECK_THAT(runCli({"--help"}).out, Contains("info"));
  CHECK_THAT(runCli({"info", "--help"}).out, Contains("--base") && Contains("--json") && Contains("free-floating"));
}

TEST_CASE("cli: wrong arguments print the usage to stderr with status 2", "[cli]") {
  const std::string urdf = kUrdfDir + "branched.urdf";
  checkUsageError({}, "no command");
  checkUsageError({"infoo"}, "unknown command 'infoo'");
  checkUsageError({"--json"}, "unknown command '--json'");
  checkUsageError({"help", "nope"}, "expected one command name");
  checkUsageError({"info"}, "missing the URDF file");
  checkUsageError({"info", "--json"}, "missing the URDF file");
  checkUsageError({"info", "--base", "fixed"}, "missing the URDF file");
  checkUsageError({"info", urdf, urdf}, "unexpected argument");
  checkUsageError({"info", urdf, "--verbose"}, "unknown option '--verbose'");
  checkUsageError({"info", urdf, "-v"}, "unknown option '-v'");
  checkUsageError({"info", urdf, "--json=yes"}, "takes no value");
  checkUsageError({"info", urdf, "--base"}, "needs a value");
  checkUsageError({"info", urdf, "--base", "floating"}, "bad --base value 'floating'");
  checkUsageError({"info", urdf, "--base=Fixed"}, "bad --base value 'Fixed'");
  checkUsageError({"info", urdf, "--base", ""}, "bad --base value ''");
  checkUsageError({"info", "--base", "wrong", urdf}, "bad --base value 'wrong'");
}

TEST_CASE("cli: load errors print 'unidyn info: error:' with status 1", "[cli]") {
  checkLoadError(kUrdfDir + "does_not_exist.urdf", "does_not_exist.urdf: cannot open file");
  checkLoadError(kUrdfDir + "malformed.urdf", "malformed.urdf: invalid URDF");
  checkLoadError(kUrdfDir + "singular.urdf", "joint 'j1'");
  checkLoadError(kUrdfDir + "root_joint_clash.urdf", "duplicate joint name 'root_joint'");
  checkLoadError(kUrdfDir + "root_joint_clash.urdf", "duplicate joint name 'root_joint'", "free-floating");
  checkLoadError(kUrdfDir, "is a directory");

  const TempDir tmp;
  checkLoadError(tmp.file("empty.urdf", ""), "invalid URDF");
  checkLoadError(tmp.file("binary.urdf", std::string("\x7f" "ELF\x02\x01\x01\0\0\xff\xfe", 11)), "invalid URDF");
  checkLoadError(tmp.file("not_robot.urdf", "<?xml version=\"1.0\"?><html><body/></html>"), "invalid URDF");
  checkLoadError(tmp.file("no_links.urdf", "<robot name=\"r\"></robot>"), "invalid URDF");
  checkLoadError(tmp.file("negative_mass.urdf",
                          "<robot name=\"r\"><link name=\"b\"><inertial><mass value=\"-1\"/>"
                          "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/>"
                          "</inertial></link></robot>"),
                 "link 'b'");
  checkLoadError(tmp.file("zero_axis.urdf",
                          "<robot name=\"r\"><link name=\"b\"/><link name=\"c\"><inertial><mass value=\"1\"/>"
                          "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>"
                          "<joint name=\"j\" type=\"continuous\"><parent link=\"b\"/><child link=\"c\"/>"
                          "<axis xyz=\"0 0 0\"/></joint></robot>"),
                 "joint 'j': axis is zero");
}

TEST_CASE("cli: odd but loadable input does not break the output", "[cli]") {
  const TempDir tmp;
  // a single massless link: a fixed base with nothing on it
  {
    const json info = infoJson({tmp.file("lone.urdf", "<robot name=\"r\"><link name=\"only\"/></robot>")});
    checkStructure(info, "fixed");
    CHECK(info.at("nq") == 0);
    CHECK(info.at("nv") == 0);
    CHECK(info.at("mass") == 0.0);
    CHECK(info.at("joints").size() == 1);
    const Run r = runCli({"info", tmp.path() + "/lone.urdf"});
    CHECK(r.status == 0);
  }
  // names that are not valid UTF-8 (JSON output replaces them rather than failing) and need no escaping in XML
  {
    const std::string path = tmp.file("latin1.urdf",
                                      "<robot name=\"r\"><link name=\"b\xe9\"><inertial><mass value=\"1\"/>"
                                      "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/>"
                                      "</inertial>"
                                      "</link></robot>");
    const json info = infoJson({path});
    checkStructure(info, "fixed");
    CHECK(info.at("mass") == 1.0);
    CHECK(runCli({"info", path}).status == 0);
  }
}

// ---- info on small URDFs: exact values ---------------------------------------------------------------------

TEST_CASE("cli: info --json on a branched robot with every joint type", "[cli]") {
  const std::string path = kUrdfDir + "branched.urdf";
  const json info = infoJson({path});
  checkStructure(info, "fixed");
  CHECK(info.at("file") == path);
  CHECK(info.at("nq") == 14);  // revolute, continuous, prismatic, revolute: 1 each; floating 7; planar 3
  CHECK(info.at("nv") == 13);
  CHECK(info.at("mass").get<double>() == Approx(19.25).epsilon(1e-14));
  CHECK(info.at("gravity") == json::array({0.0, 0.0, 0.0}));
  CHECK(info.at("active_dofs") == 13);
  CHECK(info.at("passive_dofs") == 0);

  // model order: depth first, children by joint name
  std::vector<std::string> names, types, bodies, parents;
  std::vector<long> q_index, nq, v_index, nv;
  for (const json& jt : info.at("joints")) {
    names.push_back(jt.at("name"));
    types.push_back(jt.at("type"));
    bodies.push_back(jt.at("body"));
    parents.push_back(jt.at("parent_body").is_null() ? "-" : jt.at("parent_body").get<std::string>());
    q_index.push_back(jt.at("q_index"));
    nq.push_back(jt.at("nq"));
    v_index.push_back(jt.at("v_index"));
    nv.push_back(jt.at("nv"));
  }
  using S = std::vector<std::string>;
  using L = std::vector<long>;
  CHECK(names == S{"root_joint", "j_a1", "j_a2", "j_b1", "j_b2", "j_c", "j_d"});
  CHECK(types == S{"fixed", "revolute", "revolute", "prismatic", "revolute", "free", "planar"});
  CHECK(bodies == S{"base", "a1", "a2", "b1", "b2", "c", "d"});
  CHECK(parents == S{"-", "base", "a1", "base", "b1", "base", "c"});
  CHECK(q_index == L{0, 0, 1, 2, 3, 4, 11});
  CHECK(nq == L{0, 1, 1, 1, 1, 7, 3});
  CHECK(v_index == L{0, 0, 1, 2, 3, 4, 10});
  CHECK(nv == L{0, 1, 1, 1, 1, 6, 3});

  // limits: URDF values; continuous: no position limit and, without <limit>, no velocity or effort limit either
  const json null = nullptr;
  const json& a1 = jointNamed(info, "j_a1");
  CHECK(a1.at("lower") == json::array({-1.0}));
  CHECK(a1.at("upper") == json::array({1.0}));
  CHECK(a1.at("velocity_limit") == json::array({2.0}));
  CHECK(a1.at("effort_limit") == json::array({10.0}));
  CHECK(a1.at("force_laws") == json::array({"active"}));
  CHECK(a1.at("axis") == json::array({0.0, 0.0, 1.0}));
  const json& a2 = jointNamed(info, "j_a2");
  for (const char* key : {"lower", "upper", "velocity_limit", "effort_limit"}) CHECK(a2.at(key) == json::array({null}));
  CHECK(a2.at("axis") == json::array({0.0, 1.0, 0.0}));  // normalised
  const json& b1 = jointNamed(info, "j_b1");
  CHECK(b1.at("lower") == json::array({0.0}));
  CHECK(b1.at("upper") == json::array({0.3}));
  CHECK(b1.at("velocity_limit") == json::array({1.0}));
  CHECK(b1.at("effort_limit") == json::array({100.0}));
  const json& c = jointNamed(info, "j_c");
  CHECK(c.at("lower") == json(std::vector<json>(7, null)));
  CHECK(c.at("effort_limit") == json(std::vector<json>(6, null)));
  CHECK(c.at("force_laws") == json(std::vector<std::string>(6, "active")));
  CHECK_FALSE(c.contains("axis"));

  // frames: the bodies, then the merged links tool (on a2) and marker (on the base, massless)
  CHECK(info.at("merged_links") == json::array({"tool", "marker"}));
  const json& tool = frameNamed(info, "tool");
  CHECK(tool.at("body") == "a2");
  CHECK(tool.at("kind") == "merged_link");
  CHECK(tool.at("position")[2].get<double>() == Approx(0.1));
  const std::vector<double> rpy = tool.at("rpy");
  CHECK(rpy[0] == Approx(0.1).epsilon(1e-12));
  CHECK(rpy[1] == Approx(0.2).epsilon(1e-12));
  CHECK(rpy[2] == Approx(0.3).epsilon(1e-12));
  // q = qz(0.3) qy(0.2) qx(0.1), x y z w
  const double cr = std::cos(0.05), sr = std::sin(0.05), cp = std::cos(0.1), sp = std::sin(0.1), cy = std::cos(0.15),
               sy = std::sin(0.15);
  const std::vector<double> quat = tool.at("quaternion");
  CHECK(quat[0] == Approx(sr * cp * cy - cr * sp * sy).epsilon(1e-12));
  CHECK(quat[1] == Approx(cr * sp * cy + sr * cp * sy).epsilon(1e-12));
  CHECK(quat[2] == Approx(cr * cp * sy - sr * sp * cy).epsilon(1e-12));
  CHECK(quat[3] == Approx(cr * cp * cy + sr * sp * sy).epsilon(1e-12));
  const json& marker = frameNamed(info, "marker");
  CHECK(marker.at("body") == "base");
  CHECK(marker.at("position") == json::array({1.0, 2.0, 3.0}));
  const std::vector<double> mq = marker.at("quaternion"), mrpy = marker.at("rpy");
  CHECK(mq[0] == Approx(0.0).margin(1e-12));
  CHECK(mq[1] == Approx(std::sqrt(0.5)).epsilon(1e-12));
  CHECK(mq[2] == Approx(0.0).margin(1e-12));
  CHECK(mq[3] == Approx(std::sqrt(0.5)).epsilon(1e-12));
  CHECK(mrpy[0] == Approx(0.0).margin(1e-9));  // pitch = π/2: roll and yaw are not separate, reported as yaw
  CHECK(mrpy[1] == Approx(2 * std::atan(1.0)).epsilon(1e-12));
  CHECK(mrpy[2] == Approx(0.0).margin(1e-9));
  CHECK(frameNamed(info, "a1").at("kind") == "body");
  CHECK(frameNamed(info, "a1").at("quaternion") == json::array({0.0, 0.0, 0.0, 1.0}));

  // mimic and warnings: in the JSON, not on stderr (infoJson checks stderr is empty)
  REQUIRE(info.at("mimic").size() == 1);
  const json& m = info.at("mimic")[0];
  CHECK(m.at("joint") == "j_b2");
  CHECK(m.at("mimicked") == "j_b1");
  CHECK(m.at("multiplier") == -2.0);
  CHECK(m.at("offset") == 0.5);
  REQUIRE(info.at("warnings").size() == 2);
  CHECK_THAT(info.at("warnings")[0].get<std::string>(), Contains("j_a2") && Contains("not unit length"));
  CHECK_THAT(info.at("warnings")[1].get<std::string>(), Contains("j_b2") && Contains("mimics 'j_b1'"));
}

TEST_CASE("cli: info --json follows the base mode", "[cli]") {
  const std::string path = kUrdfDir + "branched.urdf";
  const std::map<std::string, std::pair<long, long>> sizes{{"fixed", {14, 13}},
                                                           {"free-floating", {21, 19}},
                                                           {"free-flying", {21, 19}},
                                                           {"flexible", {21, 19}},
                                                           {"mobile", {17, 16}}};
  for (const auto& [base, size] : sizes) {
    INFO("--base " << base);
    const json info = infoJson({path, "--base", base});
    checkStructure(info, base);
    CHECK(info.at("nq") == size.first);
    CHECK(info.at("nv") == size.second);
    CHECK(info.at("mass").get<double>() == Approx(19.25).epsilon(1e-14));
    const json& root = info.at("joints")[0];
    CHECK(root.at("body") == "base");
    CHECK(root.at("parent_body").is_null());
    // the other joints shift by the base's coordinates
    const json& d = jointNamed(info, "j_d");
    CHECK(d.at("q_index") == 11 + root.at("nq").get<long>());
    CHECK(d.at("v_index") == 10 + root.at("nv").get<long>());
    const long passive = base == "fixed" || base == "mobile" ? 0 : 6;
    CHECK(info.at("passive_dofs") == passive);
  }
  CHECK(infoJson({path, "--base=free-floating"}).at("base") == "free-floating");  // --opt=value
}

TEST_CASE("cli: info prints tables", "[cli]") {
  const std::vector<std::string> args{"info", kUrdfDir + "branched.urdf", "--base", "free-floating"};
  const Run r = runCli(args);
  INFO(show(args, r));
  REQUIRE(r.status == 0);
  CHECK(r.err.empty());  // the loader's warnings are part of the output
  for (const char* text : {"nq, nv   21, 19", "free-floating", "19.25 kg", "root_joint", "j_a1", "j_d", "planar",
                           "prismatic", "free", "active", "none", "merged link", "0.1 0.2 0.3", "1 2 3",
                           "j_b2 = -2 * j_b1 + 0.5", "warnings (2)", "not unit length"})
    CHECK_THAT(r.out, Contains(text));
  CHECK_THAT(r.out, !Contains("inf") && !Contains("nan"));
}

// ---- info on example-robot-data (hidden: run by their own ctest entries) -----------------------------------

#ifdef UNIDYN_CLI_ROBOTS_DIR
namespace {
std::string robot(const std::string& rel) { return std::string(UNIDYN_CLI_ROBOTS_DIR) + "/" + rel; }
}  // namespace

TEST_CASE("cli robots: panda", "[.][robots][panda]") {
  const std::string path = robot("panda_description/urdf/panda.urdf");
  const json info = infoJson({path});
  checkStructure(info, "fixed");
  CHECK(info.at("nq") == 9);  // 7 arm joints and 2 fingers
  CHECK(info.at("nv") == 9);
  CHECK(info.at("joints").size() == 10);
  CHECK(info.at("mass").get<double>() == Approx(17.451901).epsilon(1e-12));
  CHECK(info.at("merged_links") == json::array({"panda_link8", "panda_hand", "panda_hand_tcp"}));
  REQUIRE(info.at("mimic").size() == 1);
  CHECK(info.at("mimic")[0].at("joint") == "panda_finger_joint2");
  CHECK(info.at("mimic")[0].at("mimicked") == "panda_finger_joint1");
  const json& j4 = jointNamed(info, "panda_joint4");
  CHECK(j4.at("lower") == json::array({-3.0718}));
  CHECK(j4.at("upper") == json::array({-0.0698}));
  CHECK(j4.at("velocity_limit") == json::array({2.175}));
  CHECK(j4.at("effort_limit") == json::array({87.0}));
  checkAgainstUrdf(path);
  checkTables(path, "fixed");
}

TEST_CASE("cli robots: baxter", "[.][robots][baxter]") {
  const std::string path = robot("baxter_description/urdf/baxter.urdf");
  const json info = infoJson({path, "--base", "free-floating"});
  checkStructure(info, "free-floating");
  CHECK(info.at("nq") == 26);  // 15 revolute + 4 prismatic + free base
  CHECK(info.at("nv") == 25);
  CHECK(info.at("mass").get<double>() == Approx(137.33261044).epsilon(1e-12));
  CHECK(info.at("merged_links").size() == 37);
  CHECK(info.at("mimic").size() == 2);
  checkAgainstUrdf(path);
  checkTables(path, "free-floating");
}

TEST_CASE("cli robots: talos reduced", "[.][robots][talos]") {
  const std::string path = robot("talos_data/robots/talos_reduced.urdf");
  const json info = infoJson({path, "--base", "free-floating"});
  checkStructure(info, "free-floating");
  CHECK(info.at("nq") == 39);  // 32 revolute + free base
  CHECK(info.at("nv") == 38);
  CHECK(info.at("mass").get<double>() == Approx(90.272192).epsilon(1e-12));
  CHECK(info.at("merged_links").size() == 27);
  CHECK(info.at("mimic").empty());  // its 12 mimic tags are all on fixed joints, which are merged
  checkAgainstUrdf(path);
  checkTables(path, "free-floating");
}

TEST_CASE("cli robots: ur5", "[.][robots][ur5]") {
  const std::string path = robot("ur_description/urdf/ur5_robot.urdf");
  const json info = infoJson({path});
  checkStructure(info, "fixed");
  CHECK(info.at("nq") == 6);
  CHECK(info.at("nv") == 6);
  CHECK(info.at("joints")[0].at("body") == "world");  // the URDF's root link
  CHECK(info.at("mass").get<double>() == Approx(20.9939).epsilon(1e-12));
  CHECK(info.at("merged_links").size() == 4);
  CHECK(info.at("mimic").empty());
  CHECK(info.at("warnings").empty());
  checkAgainstUrdf(path);
  checkTables(path, "mobile");
}
#endif

TEST_CASE("cli: --inertia keep|repair|reject", "[cli][inertia]") {
  const TempDir tmp;
  // link c's principal moments (0.1, 0.1, 1) break the triangle inequality
  const std::string path = tmp.file("triangle.urdf",
                                    "<robot name=\"r\"><link name=\"b\"/><link name=\"c\"><inertial><mass value=\"1\"/>"
                                    "<inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"1\"/></inertial></link>"
                                    "<joint name=\"j\" type=\"continuous\"><parent link=\"b\"/><child link=\"c\"/>"
                                    "<axis xyz=\"0 0 1\"/></joint></robot>");
  for (const char* policy : {"", "keep"}) {  // keep, the default: loads, one warning in the output and on stderr
    std::vector<std::string> args{"info", path, "--json"};
    if (*policy) args.insert(args.end(), {"--inertia", policy});
    const Run r = runCli(args);
    INFO(show(args, r));
    REQUIRE(r.status == 0);
    const json info = json::parse(r.out);
    REQUIRE(info.at("warnings").size() == 1);
    CHECK_THAT(info.at("warnings")[0].get<std::string>(), Contains("link 'c'") && Contains("triangle inequality"));
    CHECK_THAT(r.err, StartsWith("unidyn info: warning: " + path + ": link 'c'") && Contains("as written"));
  }
  {
    const std::vector<std::string> args{"info", path, "--inertia", "repair"};
    const Run r = runCli(args);
    INFO(show(args, r));
    CHECK(r.status == 0);
    CHECK_THAT(r.err, Contains("link 'c'") && Contains("repaired"));
  }
  checkUsageError({"info", path, "--inertia", "fix"}, "bad --inertia value 'fix'");
  const std::vector<std::string> args{"info", path, "--inertia", "reject"};
  const Run r = runCli(args);
  INFO(show(args, r));
  CHECK(r.status == 1);
  CHECK_THAT(r.err, StartsWith("unidyn info: error: ") && Contains("link 'c'") && Contains("triangle inequality"));
  // a joint that moves no inertia: an error naming it and repair, which bounds its body
  checkLoadError(kUrdfDir + "singular.urdf", "'repair'");
  const Run s = runCli({"info", kUrdfDir + "singular.urdf", "--inertia", "repair"});
  CHECK(s.status == 0);
  CHECK_THAT(s.err, Contains("joint 'j1'") && Contains("bounded"));
}
