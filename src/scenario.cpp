// The scenario-file reader (scenario.hpp).

#include "scenario.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "unidyn/io/urdf_writer.hpp"  // rpyToRotation, toUrdf
#include "unidyn/models/space_robot.hpp"

namespace unidyn::cli {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& path, const std::string& message) {
  throw std::runtime_error(path + ": " + message);
}

const char* typeName(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::string: return "a string";
    case json::value_t::array: return "an array";
    case json::value_t::object: return "an object";
    default: return "a number";
  }
}

std::string jsonMessage(const json::exception& e) {
  std::string m = e.what();
  if (!m.empty() && m[0] == '[') {
    const size_t close = m.find("] ");
    if (close != std::string::npos) m.erase(0, close + 2);
  }
  return m;
}

std::string list(const std::vector<std::string>& names) {
  std::string s;
  for (size_t k = 0; k < names.size(); ++k) s += (k ? ", " : "") + names[k];
  return s;
}

/// The strict reader of one scenario file: every helper names the key it judges.
class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void error(const std::string& key, const std::string& message) const {
    fail(path_, (key.empty() ? "" : key + ": ") + message);
  }

  json parse() const {
    std::error_code ec;
    if (std::filesystem::is_directory(path_, ec)) fail(path_, "is a directory, not a scenario file");
    std::ifstream in(path_, std::ios::binary);
    if (!in) fail(path_, std::string("cannot open file (") + std::strerror(errno) + ")");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) fail(path_, "cannot read file");
    return parseText(ss.str());
  }

  json parseText(const std::string& text) const {
    // nlohmann keeps the last of repeated keys: a repeated key is as likely a mistake as a typo
    std::vector<std::set<std::string>> open;
    std::string repeated;
    const json::parser_callback_t watch = [&](int, json::parse_event_t event, json& parsed) {
      using E = json::parse_event_t;
      if (event == E::object_start) open.emplace_back();
      if (event == E::object_end && !open.empty()) open.pop_back();
      if (event == E::key && !open.empty() && parsed.is_string() && repeated.empty() &&
          !open.back().insert(parsed.get<std::string>()).second)
        repeated = parsed.get<std::string>();
      return true;
    };
    json j;
    try {
      j = json::parse(text, watch);
    } catch (const json::out_of_range& e) {
      fail(path_, "invalid JSON: " + jsonMessage(e) + " (numbers must be finite doubles)");
    } catch (const json::exception& e) {
      fail(path_, "invalid JSON: " + jsonMessage(e));
    }
    if (!repeated.empty()) fail(path_, "key '" + repeated + "' given more than once");
    if (!j.is_object())
      fail(path_, std::string("expected a JSON object with keys robot, object, grasps, got ") + typeName(j));
    return j;
  }

  /// `j` (named `key`) is an object whose keys are all in `allowed` and include every one of `required`.
  void keys(const json& j, const std::string& key, const std::vector<std::string>& allowed,
            const std::vector<std::string>& required) const {
    const std::string what = key.empty() ? "the scenario" : key;
    if (!j.is_object())
      error(key, "expected an object with keys " + list(allowed) + ", got " + typeName(j));
    for (const auto& item : j.items()) {
      if (std::find(allowed.begin(), allowed.end(), item.key()) != allowed.end()) continue;
      const std::string guess = closestName(item.key(), allowed);
      error(key, "unknown key '" + item.key() + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                     "; expected " + list(allowed));
    }
    for (const std::string& r : required)
      if (!j.contains(r)) error(key, "missing key '" + r + "' (" + what + " needs " + list(required) + ")");
  }

  std::string string(const json& j, const std::string& key, const std::string& expected) const {
    if (!j.is_string() || j.get<std::string>().empty())
      error(key, "expected " + expected + ", got " + (j.is_string() ? "an empty string" : typeName(j)));
    return j.get<std::string>();
  }

  double number(const json& j, const std::string& key, const std::string& expected) const {
    if (!j.is_number()) error(key, "expected " + expected + ", got " + typeName(j));
    const double x = j.get<double>();
    if (!std::isfinite(x)) error(key, "not a finite number");
    return x;
  }

  Vector3<double> vector3(const json& j, const std::string& key, const std::string& unit) const {
    const std::string expected = "an array of 3 numbers (" + unit + ")";
    if (!j.is_array()) error(key, "expected " + expected + ", got " + typeName(j));
    if (j.size() != 3) error(key, "expected " + expected + ", got " + std::to_string(j.size()) + " entries");
    Vector3<double> x;
    for (int k = 0; k < 3; ++k)
      x[k] = number(j[static_cast<size_t>(k)], key + "[" + std::to_string(k) + "]", "a number");
    return x;
  }

  Matrix3<double> matrix3(const json& j, const std::string& key, const std::string& unit) const {
    const std::string expected = "3 rows of 3 numbers (" + unit + ")";
    if (!j.is_array()) error(key, "expected " + expected + ", got " + typeName(j));
    if (j.size() != 3) error(key, "expected " + expected + ", got " + std::to_string(j.size()) + " rows");
    Matrix3<double> m;
    for (int r = 0; r < 3; ++r) m.row(r) = vector3(j[static_cast<size_t>(r)], key + "[" + std::to_string(r) + "]", unit).transpose();
    return m;
  }

  /// An array of numbers (any length; the caller checks it against the robot, naming the key).
  Eigen::VectorXd numbers(const json& j, const std::string& key, const std::string& expected) const {
    if (!j.is_array()) error(key, "expected " + expected + ", got " + typeName(j));
    Eigen::VectorXd x(static_cast<Index>(j.size()));
    for (size_t k = 0; k < j.size(); ++k)
      x[static_cast<Index>(k)] = number(j[k], key + "[" + std::to_string(k) + "]", "a number");
    return x;
  }

  double positive(const json& j, const std::string& key, const std::string& unit, bool zero_ok = false) const {
    const double x = number(j, key, std::string("a number ") + (zero_ok ? ">= 0" : "> 0") + " (" + unit + ")");
    if (zero_ok ? !(x >= 0.0) : !(x > 0.0))
      error(key, std::string("must be ") + (zero_ok ? ">= 0" : "> 0") + ", got " + formatNumber(x, 17));
    return x;
  }

  /// 6 numbers (the diagonal) or 6 rows of 6, symmetric with no negative diagonal entry.
  Matrix6<double> matrix6(const json& j, const std::string& key, const std::string& unit) const {
    const std::string expected = "6 numbers (the diagonal) or 6 rows of 6 numbers (" + unit + ", angular first)";
    if (!j.is_array() || (j.size() != 6)) error(key, "expected " + expected + ", got " +
                                                     (j.is_array() ? std::to_string(j.size()) + " entries" : typeName(j)));
    Matrix6<double> m = Matrix6<double>::Zero();
    if (j[0].is_array()) {
      for (size_t r = 0; r < 6; ++r) {
        const Eigen::VectorXd row = numbers(j[r], key + "[" + std::to_string(r) + "]", "6 numbers");
        if (row.size() != 6) error(key + "[" + std::to_string(r) + "]", "expected 6 numbers, got " + std::to_string(row.size()));
        m.row(static_cast<Index>(r)) = row.transpose();
      }
      if (!m.isApprox(m.transpose(), 1e-12) && !(m - m.transpose()).isZero(1e-12)) error(key, "is not symmetric");
    } else {
      m.diagonal() = numbers(j, key, expected);
    }
    for (Index k = 0; k < 6; ++k)
      if (m(k, k) < 0.0) error(key, "diagonal entry " + std::to_string(k) + " is negative (" + formatNumber(m(k, k), 17) + ")");
    return m;
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

bool isScenarioPath(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".json";
}

namespace {

void readSimulation(const Reader& rd, const json& j, ScenarioSimulation& sim);

Scenario readScenarioJson(const Reader& rd, const json& j, const std::filesystem::path& directory) {
  Scenario s;
  s.path = rd.path();
  rd.keys(j, "", {"robot", "object", "grasps", "initial", "controller", "duration", "output_step", "integrator", "baumgarte", "capture"},
          {"robot"});
  if (j.contains("grasps") && j.contains("capture"))
    rd.error("capture", "a held object (grasps) is not captured: give grasps or capture, not both");
  if (j.contains("object") != (j.contains("grasps") || j.contains("capture")))
    rd.error("", j.contains("object") ? std::string("missing key 'grasps' (a robot holding an object needs object and grasps; "
                                                    "one capturing it, object and capture; an open chain has neither)")
                                      : std::string("missing key 'object' (") + (j.contains("grasps") ? "grasps" : "capture") +
                                            " needs the object)");

  // ---- robot
  const json& robot = j.at("robot");
  rd.keys(robot, "robot", {"urdf", "model", "arms", "base", "gravity", "passive", "base_stiffness", "base_damping"}, {});
  if (robot.contains("urdf") == robot.contains("model"))
    rd.error("robot", robot.contains("urdf") ? "give robot.urdf or robot.model, not both"
                                             : "missing key 'urdf' (a URDF file; or 'model', a built-in robot)");
  if (robot.contains("urdf")) {
    if (robot.contains("arms")) rd.error("robot.arms", "is for robot.model, not a URDF");
    const std::filesystem::path urdf = rd.string(robot.at("urdf"), "robot.urdf", "a URDF file name (a string)");
    s.urdf = urdf.is_absolute() ? urdf.string() : (directory / urdf).string();
  } else {
    s.model = rd.string(robot.at("model"), "robot.model", "a built-in robot's name (a string: space_robot)");
    if (s.model != "space_robot") {
      const std::string guess = closestName(s.model, {"space_robot"});
      rd.error("robot.model", "unknown built-in robot '" + s.model + "'" +
                                  (guess.empty() ? "" : " (did you mean '" + guess + "'?)") + "; expected space_robot");
    }
    if (robot.contains("arms")) {
      const double arms = rd.number(robot.at("arms"), "robot.arms", "an integer from 1 to 8");
      if (!(arms >= 1 && arms <= 8 && arms == std::floor(arms)))
        rd.error("robot.arms", "expected an integer from 1 to 8, got " + formatNumber(arms, 17));
      s.arms = static_cast<int>(arms);
    }
  }
  if (robot.contains("base")) {
    std::vector<std::string> names;
    for (BaseMode m : baseModes()) names.push_back(toString(m));
    const std::string expected = "one of " + list(names);
    const std::string base = rd.string(robot.at("base"), "robot.base", expected + " (a string)");
    bool found = false;
    for (BaseMode m : baseModes())
      if (base == toString(m)) s.base = m, found = true;
    if (!found) {
      const std::string guess = closestName(base, names);
      rd.error("robot.base", "unknown base mode '" + base + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                                 "; expected " + expected);
    }
  }
  if (robot.contains("gravity")) s.gravity = rd.vector3(robot.at("gravity"), "robot.gravity", "m/s^2, world coordinates");
  if (robot.contains("passive")) {
    const json& passive = robot.at("passive");
    if (!passive.is_array())
      rd.error("robot.passive", std::string("expected an array of passive joints, got ") + typeName(passive));
    const std::vector<std::string> laws{"free", "prescribed", "spring-damper"};
    for (size_t k = 0; k < passive.size(); ++k) {
      const std::string key = "robot.passive[" + std::to_string(k) + "]";
      const json& p = passive[k];
      rd.keys(p, key, {"joint", "law", "stiffness", "damping"}, {"joint", "law"});
      urdf::PassiveJoint pj;
      pj.joint = rd.string(p.at("joint"), key + ".joint", "a joint name (a string)");
      for (size_t i = 0; i < k; ++i)
        if (s.passive[i].joint == pj.joint)
          rd.error(key + ".joint", "joint '" + pj.joint + "' is already passive (robot.passive[" + std::to_string(i) + "])");
      const std::string law = rd.string(p.at("law"), key + ".law", "one of " + list(laws) + " (a string)");
      if (law == "free") {
        pj.law = ForceLaw::Free;
      } else if (law == "prescribed") {
        pj.law = ForceLaw::Prescribed;
      } else if (law == "spring-damper") {
        pj.law = ForceLaw::SpringDamper;
      } else {
        const std::string guess = closestName(law, laws);
        rd.error(key + ".law", "unknown force law '" + law + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                                   "; expected one of " + list(laws));
      }
      for (const char* c : {"stiffness", "damping"}) {
        if (!p.contains(c)) continue;
        const std::string ckey = key + "." + c;
        if (pj.law != ForceLaw::SpringDamper)
          rd.error(ckey, "only a spring-damper law has a " + std::string(c) + " (law is '" + law + "')");
        const double x = rd.number(p.at(c), ckey, std::string("a number >= 0 (") + (c[0] == 's' ? "N m/rad or N/m" : "N m s/rad or N s/m") + ")");
        if (x < 0.0) rd.error(ckey, "must be >= 0, got " + formatNumber(x, 17));
        (c[0] == 's' ? pj.stiffness : pj.damping) = x;
      }
      s.passive.push_back(pj);
    }
  }

  for (const char* key : {"base_stiffness", "base_damping"}) {
    if (!robot.contains(key)) continue;
    const std::string k = std::string("robot.") + key;
    if (s.base != BaseMode::Flexible) rd.error(k, "is for a flexible base (robot.base is '" + std::string(toString(s.base)) + "')");
    (key[5] == 's' ? s.base_stiffness : s.base_damping) =
        rd.matrix6(robot.at(key), k, key[5] == 's' ? "N m/rad and N/m" : "N m s/rad and N s/m");
  }
  readSimulation(rd, j, s.sim);
  if (!j.contains("object")) return s;

  // ---- object
  const json& object = j.at("object");
  rd.keys(object, "object", {"mass", "com", "inertia"}, {"mass", "inertia"});
  s.object.mass = rd.number(object.at("mass"), "object.mass", "a number > 0 (kg)");
  if (!(s.object.mass > 0.0)) rd.error("object.mass", "must be > 0, got " + formatNumber(s.object.mass, 17));
  if (object.contains("com")) s.object.com = rd.vector3(object.at("com"), "object.com", "m, object frame");
  s.object.inertia = rd.matrix3(object.at("inertia"), "object.inertia", "kg m^2, about the centre of mass, object axes");

  if (j.contains("capture")) {
    const json& c = j.at("capture");
    rd.keys(c, "capture", {"frame", "handle", "distance"}, {"frame"});
    ScenarioCapture sc;
    sc.frame = rd.string(c.at("frame"), "capture.frame", "a frame name of the robot (a string)");
    if (c.contains("handle")) {
      const json& h = c.at("handle");
      rd.keys(h, "capture.handle", {"position", "rpy"}, {});
      const Vector3<double> p = h.contains("position") ? rd.vector3(h.at("position"), "capture.handle.position", "m, object frame")
                                                       : Vector3<double>::Zero();
      const Vector3<double> rpy = h.contains("rpy") ? rd.vector3(h.at("rpy"), "capture.handle.rpy", "roll, pitch, yaw in rad")
                                                    : Vector3<double>::Zero();
      sc.handle = Transform<double>::fromPose(urdf::rpyToRotation(rpy), p);
    }
    if (c.contains("distance")) {
      sc.distance = rd.positive(c.at("distance"), "capture.distance", "m");
    }
    s.capture = sc;
    return s;
  }

  // ---- grasps
  const json& grasps = j.at("grasps");
  if (!grasps.is_array() || grasps.empty())
    rd.error("grasps", std::string("expected a non-empty array of grasps, got ") +
                           (grasps.is_array() ? "an empty array" : typeName(grasps)));
  for (size_t e = 0; e < grasps.size(); ++e) {
    const std::string key = "grasps[" + std::to_string(e) + "]";
    const json& g = grasps[e];
    rd.keys(g, key, {"frame", "placement"}, {"frame", "placement"});
    ScenarioGrasp sg;
    sg.frame = rd.string(g.at("frame"), key + ".frame", "a frame name of the robot (a string)");
    for (size_t i = 0; i < e; ++i)
      if (s.grasps[i].frame == sg.frame)
        rd.error(key + ".frame", "frame '" + sg.frame + "' already grasps (grasps[" + std::to_string(i) + "])");
    const json& pl = g.at("placement");
    rd.keys(pl, key + ".placement", {"position", "rpy"}, {"position", "rpy"});
    const Vector3<double> p = rd.vector3(pl.at("position"), key + ".placement.position", "m, in the robot frame");
    const Vector3<double> rpy = rd.vector3(pl.at("rpy"), key + ".placement.rpy", "roll, pitch, yaw in rad");
    sg.placement = Transform<double>::fromPose(urdf::rpyToRotation(rpy), p);
    s.grasps.push_back(sg);
  }
  return s;
}

void readSimulation(const Reader& rd, const json& j, ScenarioSimulation& sim) {
  if (j.contains("initial")) {
    const json& in = j.at("initial");
    rd.keys(in, "initial", {"q", "v", "object"}, {});
    if (in.contains("q")) sim.q = rd.numbers(in.at("q"), "initial.q", "an array of nq numbers");
    if (in.contains("v")) sim.v = rd.numbers(in.at("v"), "initial.v", "an array of nv numbers");
    if (in.contains("object")) {
      if (!j.contains("capture"))
        rd.error("initial.object", "is for a captured object (capture); a held object's pose follows from the grasps");
      const json& o = in.at("object");
      rd.keys(o, "initial.object", {"position", "rpy", "twist"}, {"position"});
      const Vector3<double> p = rd.vector3(o.at("position"), "initial.object.position", "m, world axes");
      const Vector3<double> rpy =
          o.contains("rpy") ? rd.vector3(o.at("rpy"), "initial.object.rpy", "roll, pitch, yaw in rad") : Vector3<double>::Zero();
      sim.object_pose = Transform<double>::fromPose(urdf::rpyToRotation(rpy), p);
      if (o.contains("twist")) {
        const Eigen::VectorXd t = rd.numbers(o.at("twist"), "initial.object.twist", "6 numbers: ω, v in object axes");
        if (t.size() != 6)
          rd.error("initial.object.twist", "expected 6 numbers (ω, v in object axes), got " + std::to_string(t.size()));
        sim.object_twist = t;
      }
    }
  }
  if (j.contains("controller")) {
    const json& c = j.at("controller");
    rd.keys(c, "controller", {"type", "kp", "kd", "base_kp", "base_kd", "null_kd", "rotation_kp", "rotation_kd", "target", "path", "time", "period"},
            {"type"});
    ScenarioController& sc = sim.controller;
    const std::vector<std::string> types{"none", "pd", "computed_torque", "capture"};
    sc.type = rd.string(c.at("type"), "controller.type", "one of none, pd, computed_torque, capture (a string)");
    if (sc.type == "capture" && !j.contains("capture"))
      rd.error("controller.type", "a capture controller needs the scenario's capture (the hand and the handle)");
    if ((sc.type == "computed_torque" || sc.type == "pd") && j.contains("capture"))
      rd.error("controller.type", sc.type + " does not drive a capture (use capture or none)");
    if (std::find(types.begin(), types.end(), sc.type) == types.end()) {
      const std::string guess = closestName(sc.type, types);
      rd.error("controller.type", "unknown controller '" + sc.type + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                                      "; expected one of " + list(types));
    }
    const auto gain = [&](const char* key, double& out, const char* unit) {
      if (!c.contains(key)) return;
      if (sc.type == "none") rd.error(std::string("controller.") + key, "a controller of type none has no gains");
      out = rd.positive(c.at(key), std::string("controller.") + key, unit, true);
    };
    gain("kp", sc.kp, "1/s^2");
    gain("kd", sc.kd, "1/s");
    gain("base_kp", sc.base_kp, "N m/rad and N/m");
    gain("base_kd", sc.base_kd, "N m s/rad and N s/m");
    gain("null_kd", sc.null_kd, "1/s");
    gain("rotation_kp", sc.rotation_kp, "N m/rad");
    gain("rotation_kd", sc.rotation_kd, "N m s/rad");
    if ((c.contains("rotation_kp") || c.contains("rotation_kd")) && sc.type != "capture")
      rd.error(std::string("controller.") + (c.contains("rotation_kp") ? "rotation_kp" : "rotation_kd"),
               "is for a capture controller (type capture)");
    if (c.contains("target")) sc.target = rd.numbers(c.at("target"), "controller.target", "an array of nq numbers");
    if (c.contains("path")) {
      const json& p = c.at("path");
      rd.keys(p, "controller.path", {"translation", "rpy"}, {});
      if (p.contains("translation")) sc.translation = rd.vector3(p.at("translation"), "controller.path.translation", "m, world axes");
      if (p.contains("rpy")) sc.rpy = rd.vector3(p.at("rpy"), "controller.path.rpy", "roll, pitch, yaw in rad, object axes");
    }
    if (c.contains("time")) sc.time = rd.positive(c.at("time"), "controller.time", "s", true);
    if (c.contains("period")) sc.period = rd.positive(c.at("period"), "controller.period", "s", true);
  }
  if (j.contains("duration")) sim.duration = rd.positive(j.at("duration"), "duration", "s");
  if (j.contains("output_step")) sim.output_step = rd.positive(j.at("output_step"), "output_step", "s");
  if (j.contains("integrator")) {
    const json& in = j.at("integrator");
    rd.keys(in, "integrator", {"method", "rtol", "atol", "max_step", "step", "max_steps", "project"}, {});
    ScenarioIntegrator& si = sim.integrator;
    if (in.contains("method")) {
      const std::vector<std::string> methods{"adams", "bdf", "rk4"};
      si.method = rd.string(in.at("method"), "integrator.method", "one of adams, bdf, rk4 (a string)");
      if (std::find(methods.begin(), methods.end(), *si.method) == methods.end()) {
        const std::string guess = closestName(*si.method, methods);
        rd.error("integrator.method", "unknown method '" + *si.method + "'" +
                                          (guess.empty() ? "" : " (did you mean '" + guess + "'?)") + "; expected one of adams, bdf, rk4");
      }
    }
    if (in.contains("rtol")) si.rtol = rd.positive(in.at("rtol"), "integrator.rtol", "relative tolerance");
    if (in.contains("atol")) si.atol = rd.positive(in.at("atol"), "integrator.atol", "absolute tolerance");
    if (in.contains("max_step")) si.max_step = rd.positive(in.at("max_step"), "integrator.max_step", "s, 0: unbounded", true);
    if (in.contains("step")) si.step = rd.positive(in.at("step"), "integrator.step", "s, RK4's fixed step");
    if (in.contains("project")) {
      if (!in.at("project").is_boolean())
        rd.error("integrator.project", std::string("expected true or false, got ") + typeName(in.at("project")));
      si.project = in.at("project").get<bool>();
    }
    if (in.contains("max_steps")) {
      const double n = rd.positive(in.at("max_steps"), "integrator.max_steps", "steps per output interval");
      if (n != std::floor(n) || n > 1e12) rd.error("integrator.max_steps", "expected a whole number of steps, got " + formatNumber(n, 17));
      si.max_steps = static_cast<long>(n);
    }
  }
  if (j.contains("baumgarte")) {
    const json& b = j.at("baumgarte");
    rd.keys(b, "baumgarte", {"kp", "kd"}, {});
    if (b.contains("kp")) sim.baumgarte_kp = rd.positive(b.at("kp"), "baumgarte.kp", "1/s^2", true);
    if (b.contains("kd")) sim.baumgarte_kd = rd.positive(b.at("kd"), "baumgarte.kd", "1/s", true);
  }
}

}  // namespace

Scenario readScenario(const std::string& path) {
  const Reader rd(path);
  return readScenarioJson(rd, rd.parse(), std::filesystem::path(path).parent_path());
}

Scenario readScenarioText(const std::string& text, const std::string& label, const std::string& directory) {
  const Reader rd(label);
  return readScenarioJson(rd, rd.parseText(text), directory);
}

LoadedModel loadScenarioRobot(const Scenario& s, InertiaPolicy inertia, const std::string& extra_urdf,
                              const std::vector<urdf::PassiveJoint>& extra_passive) {
  urdf::LoadOptions options;
  options.base = s.base;
  options.gravity = s.gravity;
  options.inertia = inertia;
  options.base_stiffness = s.base_stiffness;
  options.base_damping = s.base_damping;
  options.warning = [](const std::string&) {};
  // a built-in robot goes through the URDF text it writes, so it loads exactly as its file in models/ does
  std::string builtin =
      s.model.empty() ? std::string() : urdf::toUrdf(models::spaceRobot<double>({s.arms}), models::spaceRobotName(s.arms));
  if (!extra_urdf.empty()) {  // links and joints added to the robot's text (a captured object), before its </robot>
    if (s.model.empty()) {
      std::ifstream in(s.urdf, std::ios::binary);
      if (!in) fail(s.path, "robot.urdf: cannot open '" + s.urdf + "' (" + std::strerror(errno) + ")");
      std::stringstream ss;
      ss << in.rdbuf();
      builtin = ss.str();
    }
    const size_t end = builtin.rfind("</robot>");
    if (end == std::string::npos) fail(s.path, (s.model.empty() ? "robot.urdf: " : "robot.model: ") + std::string("no </robot> in the URDF"));
    builtin.insert(end, extra_urdf);
  }
  const bool from_text = !builtin.empty();
  const auto load = [&]() {
    try {
      urdf::LoadReport report;
      Model<double> model = !from_text ? urdf::loadModel(s.urdf, options, &report)
                                       : urdf::loadModelFromString(builtin, options, &report, s.model.empty() ? s.urdf : s.model);
      return LoadedModel{std::move(model), std::move(report)};
    } catch (const ModelError& e) {
      fail(s.path, (s.model.empty() ? "robot.urdf: " : "robot.model: ") + errorMessage(e));
    }
  };
  // the joints first (a passive joint the URDF lacks is named by its scenario key), then the model with its laws
  LoadedModel plain = load();
  if (s.passive.empty() && extra_passive.empty()) return plain;
  for (size_t k = 0; k < s.passive.size(); ++k) {
    const std::string& name = s.passive[k].joint;
    const std::string key = "robot.passive[" + std::to_string(k) + "].joint";
    std::vector<std::string> joints;
    bool found = false;
    for (Index i = 1; i < plain.model.bodies(); ++i) {
      joints.push_back(plain.model.jointName(i));
      found = found || plain.model.jointName(i) == name;
    }
    if (found) continue;
    std::string msg = key + ": the robot has no joint '" + name + "'";
    if (name == plain.model.jointName(0)) msg = key + ": '" + name + "' is the base joint (robot.base sets its force law)";
    const std::string guess = closestName(name, joints);
    if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
    fail(s.path, msg);
  }
  options.passive = s.passive;
  options.passive.insert(options.passive.end(), extra_passive.begin(), extra_passive.end());
  return load();
}

std::vector<Grasp<double>> scenarioGrasps(const Scenario& s, const Model<double>& model) {
  std::vector<Grasp<double>> out;
  for (size_t e = 0; e < s.grasps.size(); ++e) {
    const std::string& name = s.grasps[e].frame;
    if (!model.hasFrame(name)) {
      std::vector<std::string> all;
      for (Index f = 0; f < model.frames(); ++f) all.push_back(model.frame(f).name);
      std::string msg = "grasps[" + std::to_string(e) + "].frame: the robot has no frame '" + name + "'";
      const std::string guess = closestName(name, all);
      if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
      constexpr size_t kListAtMost = 30;
      if (all.size() <= kListAtMost)
        msg += "; the robot's frames: " + list(all);
      else
        msg += "; `unidyn info` lists the robot's " + std::to_string(all.size()) + " frames";
      fail(s.path, msg);
    }
    out.push_back(Grasp<double>{model.frameId(name), s.grasps[e].placement});
  }
  return out;
}

}  // namespace unidyn::cli
