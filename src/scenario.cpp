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

#include "unidyn/io/urdf_writer.hpp"  // rpyToRotation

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
      j = json::parse(ss.str(), watch);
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

Scenario readScenario(const std::string& path) {
  const Reader rd(path);
  const json j = rd.parse();
  Scenario s;
  s.path = path;
  rd.keys(j, "", {"robot", "object", "grasps"}, {"robot", "object", "grasps"});

  // ---- robot
  const json& robot = j.at("robot");
  rd.keys(robot, "robot", {"urdf", "base", "gravity", "passive"}, {"urdf"});
  const std::filesystem::path urdf = rd.string(robot.at("urdf"), "robot.urdf", "a URDF file name (a string)");
  s.urdf = urdf.is_absolute() ? urdf.string() : (std::filesystem::path(path).parent_path() / urdf).string();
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

  // ---- object
  const json& object = j.at("object");
  rd.keys(object, "object", {"mass", "com", "inertia"}, {"mass", "inertia"});
  s.object.mass = rd.number(object.at("mass"), "object.mass", "a number > 0 (kg)");
  if (!(s.object.mass > 0.0)) rd.error("object.mass", "must be > 0, got " + formatNumber(s.object.mass, 17));
  if (object.contains("com")) s.object.com = rd.vector3(object.at("com"), "object.com", "m, object frame");
  s.object.inertia = rd.matrix3(object.at("inertia"), "object.inertia", "kg m^2, about the centre of mass, object axes");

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

LoadedModel loadScenarioRobot(const Scenario& s, InertiaPolicy inertia) {
  urdf::LoadOptions options;
  options.base = s.base;
  options.gravity = s.gravity;
  options.inertia = inertia;
  options.warning = [](const std::string&) {};
  const auto load = [&]() {
    try {
      urdf::LoadReport report;
      Model<double> model = urdf::loadModel(s.urdf, options, &report);
      return LoadedModel{std::move(model), std::move(report)};
    } catch (const ModelError& e) {
      fail(s.path, "robot.urdf: " + errorMessage(e));
    }
  };
  // the joints first (a passive joint the URDF lacks is named by its scenario key), then the model with its laws
  LoadedModel plain = load();
  if (s.passive.empty()) return plain;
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
