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
//
// Instead of robot.urdf, robot.model names a built-in robot ("space_robot", with robot.arms 1..8: models/
// space_robot.hpp), loaded through the same URDF path. robot.base_stiffness and robot.base_damping (a flexible
// base's Kb, Db: 6 numbers, the diagonal, or 6 rows of 6; angular first) go to the loader too. A scenario without
// object and grasps is an open chain (both or neither). `unidyn sim` reads five more keys (sim.cpp):
//   "initial": {"q": [nq], "v": [nv], "object": {"position", "rpy", "twist"}}, "controller": {"type": "none" | "pd" | "computed_torque", ...},
//   "duration": s, "output_step": s, "integrator": {"method", "rtol", "atol", "max_step", "step", "max_steps",
//   "project"},
//   "baumgarte": {"kp", "kd"},
//   "capture": {"frame": "arm1_ee", "handle": {"position", "rpy"}, "distance": m}
// `unidyn eval` ignores them.

#include <optional>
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

/// `controller`: what commands the robot in `unidyn sim` (sim.cpp documents each type's law).
struct ScenarioController {
  std::string type = "none";           // none | pd | computed_torque
  double kp = 0, kd = 0;               // joint (pd, open-chain computed_torque) or object-pose gains
  double base_kp = 0, base_kd = 0;     // pd: the free-flying base's thrusters hold its initial pose
  double null_kd = 0;                  // computed_torque with an object: joint damping in the arms' null space;
                                       // capture: joint damping
  double rotation_kp = 0, rotation_kd = 0;  // capture: the hand's attitude toward the handle's (N m/rad, N m s/rad)
  std::optional<Eigen::VectorXd> target;  // nq: the configuration to reach (default: the initial one)
  Vector3<double> translation = Vector3<double>::Zero();  // computed_torque with an object: its path, world axes
  Vector3<double> rpy = Vector3<double>::Zero();          // ... and its rotation about object axes (rad)
  double time = 0;                     // computed_torque: the path's duration (min-jerk), 0: a step
  double period = 0;                   // > 0: sampled every period and held (zero-order hold)
};

/// `capture`: a free object (object without grasps) that a robot frame, the hand, closes on (sim.cpp: the capture
/// run). The hand welds to the object where it is when its origin comes within `distance` of the handle's.
struct ScenarioCapture {
  std::string frame;                                 // capture.frame: the robot frame that closes
  Transform<double> handle = Transform<double>::Identity();  // capture.handle: object frame → handle frame
  double distance = 0.02;                            // capture.distance (m)
};

/// `integrator`: each key optional; the command line overrides them.
struct ScenarioIntegrator {
  std::optional<std::string> method;   // adams | bdf | rk4
  std::optional<double> rtol, atol, max_step, step;
  std::optional<long> max_steps;
  std::optional<bool> project;         // BDF: project each step onto the quaternion and grasp constraints
};

/// What `unidyn sim` reads beyond the system: initial state, controller, time span, integrator.
struct ScenarioSimulation {
  std::optional<Eigen::VectorXd> q, v;  // initial.q (nq), initial.v (nv): sizes are checked against the robot
  Transform<double> object_pose = Transform<double>::Identity();  // initial.object {position, rpy}: world → object
  Vector6<double> object_twist = Vector6<double>::Zero();         // initial.object.twist: body twist, angular first
  ScenarioController controller;
  std::optional<double> duration, output_step;
  ScenarioIntegrator integrator;
  double baumgarte_kp = 0, baumgarte_kd = 0;  // baumgarte.kp (1/s^2), .kd (1/s): grasp-error stabilisation
};

struct Scenario {
  std::string path;                    // the scenario file, as given (a built-in's name for a built-in)
  std::string urdf;                    // robot.urdf resolved against the scenario's directory (empty: robot.model)
  std::string model;                   // robot.model: a built-in robot ("space_robot"), instead of a URDF
  int arms = 2;                        // robot.arms, for robot.model space_robot
  Matrix6<double> base_stiffness = Matrix6<double>::Zero();  // robot.base_stiffness, flexible base only
  Matrix6<double> base_damping = Matrix6<double>::Zero();    // robot.base_damping, flexible base only
  ScenarioSimulation sim;              // initial, controller, duration, output_step, integrator, baumgarte
  BaseMode base = BaseMode::Fixed;     // robot.base
  Vector3<double> gravity = Vector3<double>::Zero();  // robot.gravity
  std::vector<urdf::PassiveJoint> passive;            // robot.passive, in the file's order
  RigidObject<double> object;          // object
  std::vector<ScenarioGrasp> grasps;   // grasps, in the file's order (grasp 0 defines the object's pose)
  std::optional<ScenarioCapture> capture;  // capture: the object is free until the hand closes on it
  /// A robot holding an object (object and grasps given), rather than an open chain (neither).
  bool closed() const { return !grasps.empty(); }
  /// A free object that the robot captures (object and capture given, no grasps).
  bool capturing() const { return capture.has_value(); }
};

/// True if `path` names a scenario (a .json file) rather than a URDF.
bool isScenarioPath(const std::string& path);

/// Reads and checks a scenario file (everything that can be judged without the robot model).
Scenario readScenario(const std::string& path);

/// The same from JSON text: `label` names it in errors, relative URDF paths resolve against `directory`.
Scenario readScenarioText(const std::string& text, const std::string& label, const std::string& directory);

/// The robot of a scenario, loaded with its base mode, gravity and passive joints and the inertia policy; a
/// passive joint the URDF does not have (or its base joint) is an error naming `robot.passive[k].joint`.
/// extra_urdf: links and joints inserted into the robot's URDF text before it is read (a captured object on a
/// floating joint), with their passive laws in extra_passive.
LoadedModel loadScenarioRobot(const Scenario& scenario, InertiaPolicy inertia = InertiaPolicy::Keep,
                              const std::string& extra_urdf = "", const std::vector<urdf::PassiveJoint>& extra_passive = {});

/// The scenario's grasps on `model` (frame names to ids): a frame the robot does not have is an error naming
/// `grasps[e].frame` and the frame.
std::vector<Grasp<double>> scenarioGrasps(const Scenario& scenario, const Model<double>& model);

}  // namespace unidyn::cli
