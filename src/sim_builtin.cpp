// The built-in scenarios (sim_builtin.hpp). Every number is ours; each scenario says what it shows.

#include "sim_builtin.hpp"

#include "cli.hpp"

namespace unidyn::cli {

namespace {

// The 2-arm space robot with both end-effectors on one object 0.1 m beyond each (grasp 1 turned half a turn
// about x, so the two tool frames face each other), at a configuration that closes the loop
// (models/space_robot_2arms_state.json's q).
const char* const kTwoArmsHolding = R"(
  "robot": {"model": "space_robot", "arms": 2, "base": "free-floating", "gravity": [0, 0, 0]},
  "object": {"mass": 20, "com": [0, 0, 0], "inertia": [[0.5, 0, 0], [0, 0.5, 0], [0, 0, 0.5]]},
  "grasps": [
    {"frame": "arm1_ee", "placement": {"position": [0, 0, 0.1], "rpy": [0, 0, 0]}},
    {"frame": "arm2_ee", "placement": {"position": [0, 0, 0.1], "rpy": [3.141592653589793, 0, 0]}}
  ],
  "initial": {"q": [0, 0, 0, 0, 0, 0, 1,
                    -0.43556999118051692, 1.3285258846333585, 0.74203186367807683, 1.5251664591463636,
                    -1.1773787010614352, 0.78994739965647198, -2.3226476408547403,
                    -0.43556999118051676, 1.3285258846333581, 0.74203186367807661, 1.5251664591463638,
                    -1.1773787010614341, 0.78994739965647154, -2.3226476408547407]},)";

// One arm's joint angles away from the straight (singular) configuration.
const char* const kArmQ = "0.3, -0.6, 0.2, 0.9, -0.3, 0.5, 0.1";
const char* const kArmTarget = "-0.2, -0.2, 0.5, 0.4, 0.2, 0.9, -0.3";

std::string wrap(const std::string& body) { return "{" + body + "\n}\n"; }

std::vector<BuiltinScenario> make() {
  const std::string arm_q = kArmQ, arm_target = kArmTarget;
  const std::string free_base = "0, 0, 0, 0, 0, 0, 1, ";
  std::vector<BuiltinScenario> all;
  all.push_back({"default",
                 "2-arm space robot, free-floating, carrying a 20 kg object along a smooth path (computed torque, 10 s)",
                 wrap(std::string(kTwoArmsHolding) + R"(
  "controller": {"type": "computed_torque", "kp": 16, "kd": 8, "null_kd": 1,
                 "path": {"translation": [0.1, 0.0, 0.05], "rpy": [0.0, 0.0, 0.2]}, "time": 8},
  "duration": 10, "output_step": 0.01,
  "integrator": {"method": "adams", "rtol": 1e-8, "atol": 1e-10},
  "baumgarte": {"kp": 100, "kd": 20})")});
  all.push_back({"dual-arm-drift",
                 "the default's robot and object left alone, moving: momentum, energy and constraints conserved",
                 wrap(std::string(kTwoArmsHolding).substr(0, std::string(kTwoArmsHolding).rfind("\"initial\"")) + R"(
  "initial": {"q": [0, 0, 0, 0, 0, 0, 1,
                    -0.43556999118051692, 1.3285258846333585, 0.74203186367807683, 1.5251664591463636,
                    -1.1773787010614352, 0.78994739965647198, -2.3226476408547403,
                    -0.43556999118051676, 1.3285258846333581, 0.74203186367807661, 1.5251664591463638,
                    -1.1773787010614341, 0.78994739965647154, -2.3226476408547407],
              "v": [0.02147307906104929, -0.010000000000000004, 0.029965781685630539, 0.050210507411949462,
                    -9.3165427723635542e-05, -0.02010828988861672, 0.11140088680166839, -0.10071178136248,
                    0.0010532126284070534, 0.24127312447071866, -0.32481020921560444, -0.015996072383600332,
                    0.38456248882845656, -0.071874213603271966, 0.062617801257402475, 0.028361869498880449,
                    0.032460796814146209, -0.1716561867979913, 0.16609266952358209, 0.19105863207164736]},
  "controller": {"type": "none"},
  "duration": 10, "output_step": 0.01,
  "integrator": {"method": "adams", "rtol": 1e-10, "atol": 1e-13},
  "baumgarte": {"kp": 100, "kd": 20})")});
  all.push_back({"fixed-arm", "one 7-DoF arm on a fixed base under gravity, computed torque to a target in 3 s",
                 wrap(R"(
  "robot": {"model": "space_robot", "arms": 1, "base": "fixed", "gravity": [0, 0, -9.81]},
  "initial": {"q": [)" + arm_q + R"(]},
  "controller": {"type": "computed_torque", "kp": 100, "kd": 20, "target": [)" + arm_target + R"(], "time": 3},
  "duration": 5, "output_step": 0.01)")});
  all.push_back({"free-flying", "2-arm space robot whose thrusters hold the base while PD moves the arms (stiff gains: BDF)",
                 wrap(R"(
  "robot": {"model": "space_robot", "arms": 2, "base": "free-flying"},
  "initial": {"q": [)" + free_base + arm_q + ", " + arm_q + R"(]},
  "controller": {"type": "pd", "kp": 200, "kd": 60, "base_kp": 2000, "base_kd": 1500,
                 "target": [)" + free_base + arm_target + ", " + arm_target + R"(]},
  "duration": 5, "output_step": 0.01,
  "integrator": {"method": "bdf", "rtol": 1e-8, "atol": 1e-10})")});
  all.push_back({"flexible-base", "one arm on a base held by a stiff spring (a flexible mount), PD on the arm: BDF",
                 wrap(R"(
  "robot": {"model": "space_robot", "arms": 1, "base": "flexible",
            "base_stiffness": [2e5, 2e5, 1e5, 5e5, 5e5, 5e5], "base_damping": [200, 200, 100, 500, 500, 500]},
  "initial": {"q": [)" + free_base + arm_q + R"(]},
  "controller": {"type": "pd", "kp": 200, "kd": 40, "target": [)" + free_base + arm_target + R"(]},
  "duration": 5, "output_step": 0.005,
  "integrator": {"method": "bdf", "rtol": 1e-8, "atol": 1e-10})")});
  all.push_back({"flexible-arm", "one free-floating arm with three elastic joints, undamped and unactuated: energy kept",
                 wrap(R"(
  "robot": {"model": "space_robot", "arms": 1, "base": "free-floating",
            "passive": [{"joint": "arm1_joint2", "law": "spring-damper", "stiffness": 400, "damping": 0},
                        {"joint": "arm1_joint4", "law": "spring-damper", "stiffness": 300, "damping": 0},
                        {"joint": "arm1_joint6", "law": "spring-damper", "stiffness": 100, "damping": 0}]},
  "initial": {"q": [)" + free_base + arm_q + R"(],
              "v": [0, 0, 0, 0, 0, 0, 0.2, -0.3, 0.1, 0.4, -0.2, 0.3, 0.5]},
  "controller": {"type": "none"},
  "duration": 10, "output_step": 0.01,
  "integrator": {"method": "adams", "rtol": 1e-10, "atol": 1e-12})")});
  all.push_back({"underactuated", "one free-floating arm with a free (unactuated) joint 3; computed torque on the rest",
                 wrap(R"(
  "robot": {"model": "space_robot", "arms": 1, "base": "free-floating",
            "passive": [{"joint": "arm1_joint3", "law": "free"}]},
  "initial": {"q": [)" + free_base + arm_q + R"(]},
  "controller": {"type": "computed_torque", "kp": 25, "kd": 10, "target": [)" + free_base + arm_target + R"(], "time": 4},
  "duration": 6, "output_step": 0.01)")});
  all.push_back({"capture", "one free-floating arm closes on a tumbling 30 kg object, welds to it and damps the motion",
                 wrap(R"(
  "robot": {"model": "space_robot", "arms": 1, "base": "free-floating", "gravity": [0, 0, 0]},
  "object": {"mass": 30, "com": [0, 0, 0], "inertia": [[1.2, 0, 0], [0, 1.0, 0], [0, 0, 0.8]]},
  "capture": {"frame": "arm1_ee", "handle": {"position": [0, 0, -0.3], "rpy": [0, 0, 0]}, "distance": 0.01},
  "initial": {"q": [)" + free_base + arm_q + R"(],
              "object": {"position": [0.31795, 2.861691, -0.258368], "rpy": [-1.834805, 0.088051, -0.771562],
                         "twist": [0.05, -0.03, 0.08, 0.01, 0.0, -0.02]}},
  "controller": {"type": "capture", "kp": 100, "kd": 40, "null_kd": 2},
  "duration": 10, "output_step": 0.01,
  "integrator": {"method": "adams", "rtol": 1e-10, "atol": 1e-12},
  "baumgarte": {"kp": 100, "kd": 20})")});
  return all;
}

}  // namespace

const std::vector<BuiltinScenario>& builtinScenarios() {
  static const std::vector<BuiltinScenario> all = make();
  return all;
}

const BuiltinScenario& findBuiltinScenario(const std::string& name) {
  std::vector<std::string> names;
  for (const BuiltinScenario& b : builtinScenarios()) {
    if (name == b.name) return b;
    names.push_back(b.name);
  }
  const std::string guess = closestName(name, names);
  std::string all;
  for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
  throw UsageError("unknown scenario '" + name + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                   "; the built-in scenarios: " + all);
}

}  // namespace unidyn::cli
