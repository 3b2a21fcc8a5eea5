// The strict state-file reader (state.hpp).

#include "state.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "cli.hpp"

namespace unidyn::cli {

using Eigen::VectorXd;

[[noreturn]] void stateError(const std::string& path, const std::string& message) {
  throw std::runtime_error(path + ": " + message);
}

namespace {

const char* typeName(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::boolean: return "a boolean";
    case nlohmann::json::value_t::string: return "a string";
    case nlohmann::json::value_t::array: return "an array";
    case nlohmann::json::value_t::object: return "an object";
    default: return "a number";
  }
}

/// nlohmann's message without its "[json.exception.parse_error.101] " tag.
std::string jsonMessage(const nlohmann::json::exception& e) {
  std::string m = e.what();
  if (!m.empty() && m[0] == '[') {
    const size_t close = m.find("] ");
    if (close != std::string::npos) m.erase(0, close + 2);
  }
  return m;
}

/// Line and column (from 1) of the first occurrence of `token` in `text`, for errors nlohmann reports without.
std::string locate(const std::string& text, const std::string& token) {
  const size_t at = text.find(token);
  if (token.empty() || at == std::string::npos) return "";
  const size_t line = 1 + static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  const size_t line_start = text.rfind('\n', at == 0 ? 0 : at - 1);
  const size_t column = line_start == std::string::npos || at == 0 ? at + 1 : at - line_start;
  return " at line " + std::to_string(line) + ", column " + std::to_string(column);
}

}  // namespace

nlohmann::json parseStateFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) stateError(path, "is a directory, not a state file");
  std::ifstream in(path, std::ios::binary);
  if (!in) stateError(path, std::string("cannot open file (") + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) stateError(path, "cannot read file");
  const std::string text = ss.str();

  // nlohmann keeps the last of repeated keys: find them, a repeated key is as likely a mistake as a typo
  std::vector<std::set<std::string>> open_objects;
  std::string repeated;
  const nlohmann::json::parser_callback_t watch = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (event == E::object_start) open_objects.emplace_back();
    if (event == E::object_end && !open_objects.empty()) open_objects.pop_back();
    if (event == E::key && !open_objects.empty() && parsed.is_string() && repeated.empty() &&
        !open_objects.back().insert(parsed.get<std::string>()).second)
      repeated = parsed.get<std::string>();
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, watch);
  } catch (const nlohmann::json::parse_error& e) {
    stateError(path, "invalid JSON: " + jsonMessage(e));
  } catch (const nlohmann::json::out_of_range& e) {  // number overflow: a number is not finite
    std::string m = jsonMessage(e);
    const size_t q1 = m.find('\''), q2 = q1 == std::string::npos ? q1 : m.find('\'', q1 + 1);
    if (q2 != std::string::npos) m += locate(text, m.substr(q1 + 1, q2 - q1 - 1));
    stateError(path, "invalid JSON: " + m + " (numbers must be finite doubles)");
  } catch (const nlohmann::json::exception& e) {
    stateError(path, "invalid JSON: " + jsonMessage(e));
  }
  if (!repeated.empty()) stateError(path, "key '" + repeated + "' given more than once");
  if (!j.is_object())
    stateError(path, std::string("expected a JSON object with keys q, v (and optionally tau, qdd), got ") + typeName(j));
  return j;
}

/// The numbers of `key`: an array of exactly `n` finite numbers (`size_name` says what n is: "nq").
VectorXd readVector(const std::string& path, const nlohmann::json& state, const std::string& key, Index n,
                    const char* size_name) {
  const std::string expected = std::to_string(n) + " numbers (" + size_name + ")";
  const nlohmann::json& a = state.at(key);
  if (!a.is_array()) stateError(path, key + ": expected an array of " + expected + ", got " + typeName(a));
  if (static_cast<Index>(a.size()) != n)
    stateError(path, key + ": expected " + expected + ", got " + std::to_string(a.size()));
  VectorXd x(n);
  for (Index k = 0; k < n; ++k) {
    const nlohmann::json& e = a[static_cast<size_t>(k)];
    const std::string where = key + "[" + std::to_string(k) + "]";
    if (!e.is_number()) stateError(path, where + ": expected a number, got " + typeName(e));
    x[k] = e.get<double>();
    if (!std::isfinite(x[k])) stateError(path, where + ": not a finite number");
  }
  return x;
}

State readState(const std::string& path, const Model<double>& model) {
  const nlohmann::json j = parseStateFile(path);
  const std::vector<std::string> keys{"q", "v", "tau", "qdd"};
  for (const auto& item : j.items()) {
    if (std::find(keys.begin(), keys.end(), item.key()) != keys.end()) continue;
    const std::string guess = closestName(item.key(), keys);
    stateError(path, "unknown key '" + item.key() + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                         "; expected q, v and optionally tau, qdd");
  }
  for (const char* key : {"q", "v"})
    if (!j.contains(key))
      stateError(path, std::string("missing key '") + key + "' (" +
                           std::to_string(key[0] == 'q' ? model.nq() : model.nv()) + " numbers, " +
                           (key[0] == 'q' ? "nq" : "nv") + ")");
  State s;
  s.q = readVector(path, j, "q", model.nq(), "nq");
  s.v = readVector(path, j, "v", model.nv(), "nv");
  if (j.contains("tau")) s.tau = readVector(path, j, "tau", model.nv(), "nv");
  if (j.contains("qdd")) s.qdd = readVector(path, j, "qdd", model.nv(), "nv");

  for (Index i = 0; i < model.bodies(); ++i) {
    const int offset = model.joint(i).quaternionOffset();
    if (offset < 0) continue;
    const Index at = model.qIndex(i) + offset;
    const double norm = s.q.segment<4>(at).norm();
    if (!(std::abs(norm - 1.0) <= kQuaternionTolerance)) {
      std::ostringstream m;
      m.precision(17);
      m << "q[" << at << ".." << at + 3 << "] (joint '" << model.jointName(i) << "', quaternion x y z w): not unit "
        << "length (norm " << norm << "; accepted within " << formatNumber(kQuaternionTolerance) << " of 1)";
      stateError(path, m.str());
    }
    s.q.segment<4>(at) /= norm;
  }
  return s;
}

}  // namespace unidyn::cli
