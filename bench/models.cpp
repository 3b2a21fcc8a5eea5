// The benchmark models: built-in space robots and URDF robots (loaded with unidyn::urdf).

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "suite.hpp"
#include "unidyn/io/urdf.hpp"
#include "unidyn/models/space_robot.hpp"

namespace unidyn::bench {

namespace {

struct KnownRobot {
  const char* name;
  const char* path;  // under example-robot-data's robots/
};
constexpr KnownRobot kKnownRobots[] = {
    {"panda", "panda_description/urdf/panda.urdf"},
    {"baxter", "baxter_description/urdf/baxter.urdf"},
    {"talos", "talos_data/robots/talos_reduced.urdf"},
    {"ur5", "ur_description/urdf/ur5_robot.urdf"},
};

bool fileExists(const std::string& path) { return std::ifstream(path).good(); }

std::string stem(const std::string& path) {
  std::string s = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
  const size_t dot = s.rfind('.');
  return dot == std::string::npos ? s : s.substr(0, dot);
}

// "space3" or "space_robot_3arms" / "space_robot_1arm" → 3; 0 when `what` is not a space robot name
int spaceRobotArms(const std::string& what) {
  for (int m = 1; m <= 8; ++m)
    if (what == "space" + std::to_string(m) || what == models::spaceRobotName(m)) return m;
  return 0;
}

}  // namespace

std::string robotsDirectory() {
  if (const char* env = std::getenv("UNIDYN_ROBOTS_DIR"); env && *env) return env;
#ifdef UNIDYN_BENCH_ROBOTS_DIR
  return UNIDYN_BENCH_ROBOTS_DIR;
#else
  return "";
#endif
}

BenchModel loadBenchModel(const std::string& what, BaseMode base) {
  BenchModel bm;
  bm.base = base;
  if (const int arms = spaceRobotArms(what)) {
    models::SpaceRobotOptions o;
    o.arms = arms;
    o.base = base;
    bm.name = models::spaceRobotName(arms);
    bm.source = "built-in";
    bm.model = std::make_shared<const Model<double>>(models::spaceRobot<double>(o));
    return bm;
  }
  std::string path = what;
  bm.name = stem(what);
  for (const KnownRobot& r : kKnownRobots) {
    if (what != r.name) continue;
    const std::string dir = robotsDirectory();
    if (dir.empty())
      throw std::runtime_error("robot '" + what +
                               "' is in example-robot-data, whose directory is unknown: set UNIDYN_ROBOTS_DIR to "
                               "its robots/ folder (or configure with UNIDYN_PINOCCHIO_PREFIX)");
    path = dir + "/" + r.path;
    bm.name = r.name;
    if (!fileExists(path)) throw std::runtime_error("robot '" + what + "': " + path + " not found");
  }
  if (path == what && !fileExists(path))
    throw std::runtime_error("'" + what +
                             "' is neither a file nor a known model (space_robot_1arm … space_robot_8arms, space1 … "
                             "space8, panda, baxter, talos, ur5)");
  urdf::LoadOptions options;
  options.base = base;
  options.warning = [](const std::string&) {};  // mimic joints etc.: `unidyn info` reports them
  bm.source = path;
  bm.model = std::make_shared<const Model<double>>(urdf::loadModel(path, options));
  return bm;
}

std::vector<BenchModel> standardModels(std::vector<std::string>* missing) {
  std::vector<BenchModel> out;
  auto add = [&](const std::string& what, BaseMode base) {
    try {
      out.push_back(loadBenchModel(what, base));
    } catch (const std::exception& e) {
      if (!missing) throw;
      missing->push_back(e.what());
    }
  };
  add("panda", BaseMode::Fixed);
  for (int m : {1, 2, 4, 8}) add(models::spaceRobotName(m), BaseMode::FreeFloating);
  add("baxter", BaseMode::FreeFloating);
  add("talos", BaseMode::FreeFloating);
  return out;
}

std::vector<BenchModel> schurModels() {
  std::vector<BenchModel> out;
  for (int m = 1; m <= 8; ++m) out.push_back(loadBenchModel(models::spaceRobotName(m), BaseMode::FreeFloating));
  return out;
}

std::vector<BenchModel> closedChainModels() {
  std::vector<BenchModel> out;
  for (int m : {2, 4, 8}) out.push_back(loadBenchModel(models::spaceRobotName(m), BaseMode::FreeFloating));
  return out;
}

}  // namespace unidyn::bench
