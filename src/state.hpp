#pragma once
// The state file of `unidyn eval` (and later `unidyn sim`), read strictly: a typo in a key, a vector one entry
// short or a quaternion that is not one would otherwise produce plausible numbers for a different question. Every
// error is a std::runtime_error whose message starts with the file and names the key, the index and the expected
// size; main prints it as "unidyn <command>: error: <message>", exit status 1.

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

#include "unidyn/model/model.hpp"

namespace unidyn::cli {

/// How far from 1 a quaternion's norm may be; within it, the quaternion is normalised before use. Wider than
/// rounding (a quaternion printed with 6–7 digits passes), far narrower than any real rotation error.
constexpr double kQuaternionTolerance = 1e-6;

/// An error in the state file `path`: throws std::runtime_error("<path>: <message>").
[[noreturn]] void stateError(const std::string& path, const std::string& message);

/// The file's JSON object: an error for an unreadable file, invalid JSON (with nlohmann's position), a number out
/// of double range, a key given twice in one object, or a top level that is not an object.
nlohmann::json parseStateFile(const std::string& path);

/// The numbers of `key`: an array of exactly `n` finite numbers (`size_name` says what n is: "nq").
Eigen::VectorXd readVector(const std::string& path, const nlohmann::json& state, const std::string& key, Index n,
                           const char* size_name);

/// A state of `model`: q (nq) and v (nv), and optionally tau and qdd (nv each); quaternions (of the base and of any
/// floating or spherical joint) of unit norm within kQuaternionTolerance, normalised.
struct State {
  Eigen::VectorXd q, v;
  std::optional<Eigen::VectorXd> tau, qdd;
};

/// Reads a state file with exactly the keys q, v and optionally tau, qdd (any other key is an error, with the
/// closest expected one as a suggestion).
State readState(const std::string& path, const Model<double>& model);

}  // namespace unidyn::cli
