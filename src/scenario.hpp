#pragma once
// The scenario file of `unidyn eval` (and later `unidyn sim`): one JSON document describing a robot (its URDF, base
// mode, gravity and passive joints), a rigid object and the grasps that weld robot frames to it. Read as strictly
// as the state file (state.hpp): unknown keys, wrong types, mis-sized arrays and non-finite numbers are errors,
// each a std::runtime_error "<scenario path>: <key>: <what was expected>", the key written literally
// (`grasps[1].frame`, `robot.passive[0].stiffness`); main prints it as "unidyn <command>: error: <message>".
//
//   {"robot":  {"urdf": "space_robot_2arms.urdf", "base": "free-floating", "gravity": [0, 0, 0],
//               "passive": [{"joint": "arm1_joint4", "law": "spring-damper", "stiffness": 50, "damping": 0.5}]},
//    "object": {"mass": 20, "com": [0, 0, 0], "inertia": [[0.5, 0, 0], [0, 0.5, 0], [0, 0, 0.5]]},
//    "grasps": [{"frame": "arm1_ee", "placement": {"position": [0, 0, 0.1], "rpy": [0, 0, 0]}},
//               {"frame": "arm2_ee", "placement": {"position": [0, 0, 0.1], "rpy": [3.14159, 0, 0]}}]}
//
// robot.urdf is relative to the scenario file's directory (unless absolute); robot.base, robot.gravity and
// robot.passive are optional (fixed, [0, 0, 0], none) and go to the URDF loader's options (urdf::LoadOptions::base,
// gravity, passive), as `--base` and `--gravity` do for a URDF. object.com is optional ([0, 0, 0]); the inertia is
// about the centre of mass in object axes. A grasp's placement is the object frame in the robot frame (URDF's rpy
// convention, R = Rz(yaw) Ry(pitch) Rx(roll)): object pose = frame pose · placement.

#include <string>
#include <vector>

#include "cli.hpp"
#include "unidyn/cooperative/system.hpp"

namespace unidyn::cli {

/// A grasp as the scenario names it: the robot frame by name, and the placement (robot frame → object frame).
struct ScenarioGrasp {
  std::string frame;
  Transform<double> placement;
};

struct Scenario {
  std::string path;                    // the scenario file, as given
  std::string urdf;                    // robot.urdf resolved against the scenario's directory
  BaseMode base = BaseMode::Fixed;     // robot.base
  Vector3<double> gravity = Vector3<double>::Zero();  // robot.gravity
  std::vector<urdf::PassiveJoint> passive;            // robot.passive, in the file's order
  RigidObject<double> object;          // object
  std::vector<ScenarioGrasp> grasps;   // grasps, in the file's order (grasp 0 defines the object's pose)
};

/// True if `path` names a scenario (a .json file) rather than a URDF.
bool isScenarioPath(const std::string& path);

/// Reads and checks a scenario file (everything that can be judged without the robot model).
Scenario readScenario(const std::string& path);

/// The robot of a scenario, loaded with its base mode, gravity and passive joints and the inertia policy; a
/// passive joint the URDF does not have (or its base joint) is an error naming `robot.passive[k].joint`.
LoadedModel loadScenarioRobot(const Scenario& scenario, InertiaPolicy inertia = InertiaPolicy::Keep);

/// The scenario's grasps on `model` (frame names to ids): a frame the robot does not have is an error naming
/// `grasps[e].frame` and the frame.
std::vector<Grasp<double>> scenarioGrasps(const Scenario& scenario, const Model<double>& model);

}  // namespace unidyn::cli
