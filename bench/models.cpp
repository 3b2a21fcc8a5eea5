// The benchmark models: built-in space robots and URDF robots (loaded with unidyn::urdf).

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <stdexcept>
#include <unistd.h>

#include "suite.hpp"
#include "unidyn/io/urdf.hpp"
#include "unidyn/io/urdf_writer.hpp"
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
    {"kinova", "kinova_description/robots/kinova.urdf"},  // 6 DoF, three of them continuous joints
    {"talos_full", "talos_data/robots/talos_full_v2.urdf"},
};

// gravity on for every benchmark model, as Pinocchio's URDF parser gives it (world z up): the space robots too, so
// that both libraries compute the same thing (neither's cost depends on it)
const Vector3<double> kGravity(0.0, 0.0, -9.81);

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
    o.gravity = kGravity;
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
                             "space8, panda, baxter, talos, talos_full, ur5, kinova)");
  urdf::LoadOptions options;
  options.base = base;
  options.gravity = kGravity;
  options.warning = [](const std::string&) {};  // mimic joints etc.: `unidyn info` reports them
  bm.source = path;
  bm.model = std::make_shared<const Model<double>>(urdf::loadModel(path, options));
  return bm;
}

namespace {
// the built-in models written out for Pinocchio's parser, removed when the program ends
struct TemporaryFiles {
  std::map<const Model<double>*, std::string> written;  // each once: the runner's rounds ask once a round
  ~TemporaryFiles() {
    for (const auto& [model, path] : written) std::remove(path.c_str());
  }
};
TemporaryFiles& temporaryFiles() {
  static TemporaryFiles files;
  return files;
}
}  // namespace

std::pair<std::string, std::string> urdfForPinocchio(const BenchModel& bm) {
  if (bm.base != BaseMode::Fixed && bm.base != BaseMode::FreeFloating)
    throw std::runtime_error(bm.name + ": base mode " + toString(bm.base) +
                             " has no counterpart in Pinocchio's URDF parser (fixed or a free-flyer root)");
  const std::string base = toString(bm.base);  // "fixed" or "free-floating", as the program takes them
  if (bm.source != "built-in") return {bm.source, base};
  TemporaryFiles& files = temporaryFiles();
  if (const auto it = files.written.find(bm.model.get()); it != files.written.end()) return {it->second, base};
  std::string path = "/tmp/unidyn-bench-" + bm.name + "-XXXXXX.urdf";
  const int fd = ::mkstemps(path.data(), 5);
  if (fd < 0) throw std::runtime_error(bm.name + ": cannot create a temporary URDF file in /tmp");
  ::close(fd);
  std::ofstream out(path);
  out << urdf::toUrdf(*bm.model, bm.name);
  if (!out.flush()) {
    std::remove(path.c_str());
    throw std::runtime_error(bm.name + ": cannot write " + path);
  }
  files.written[bm.model.get()] = path;
  return {path, base};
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
  add("ur5", BaseMode::Fixed);
  add("kinova", BaseMode::Fixed);
  for (int m : {1, 2, 4, 8}) add(models::spaceRobotName(m), BaseMode::FreeFloating);
  add("baxter", BaseMode::FreeFloating);
  add("talos", BaseMode::FreeFloating);
  add("talos_full", BaseMode::FreeFloating);
  return out;
}

std::vector<BenchModel> schurModels(std::vector<std::string>* missing) {
  std::vector<BenchModel> out;
  for (int m = 1; m <= 8; ++m) out.push_back(loadBenchModel(models::spaceRobotName(m), BaseMode::FreeFloating));
  for (const char* robot : {"baxter", "talos", "talos_full"}) {
    try {
      out.push_back(loadBenchModel(robot, BaseMode::FreeFloating));
    } catch (const std::exception& e) {
      if (!missing) throw;
      missing->push_back(e.what());
    }
  }
  return out;
}

std::vector<BenchModel> closedChainModels() {
  std::vector<BenchModel> out;
  for (int m : {2, 4, 8}) out.push_back(loadBenchModel(models::spaceRobotName(m), BaseMode::FreeFloating));
  return out;
}

}  // namespace unidyn::bench
