// The suite's side of Pinocchio loaded by its own URDF parser: finds and runs unidyn_bench_pinocchio_urdf
// (pinocchio_urdf.cpp), checks that it loaded the robot unidyn times, and puts its medians in the rows. Whatever
// goes wrong on that side (no reply, a reply that is not the expected JSON, another robot) leaves the rows' column
// empty and says why in a note: our own timings stand without it.

#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <stdexcept>

#include "suite.hpp"
#include "unidyn/algorithm/crba.hpp"
#include "unidyn/algorithm/rnea.hpp"
#include "unidyn/model/configuration.hpp"

namespace unidyn::bench {

namespace {

constexpr char kProgram[] = "unidyn_bench_pinocchio_urdf";

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The child's stdout; throws, naming the program and how it ended, when it failed without a reply.
std::string run(const std::string& command, const std::string& program) {
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot start " + program);
  std::string out;
  std::array<char, 4096> buffer;
  size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  if (out.empty()) {
    const std::string how = status == -1          ? "no exit status"
                            : WIFEXITED(status)   ? "exit status " + std::to_string(WEXITSTATUS(status))
                            : WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status))
                                                  : "wait status " + std::to_string(status);
    throw std::runtime_error(program + " gave no reply (" + how + ")");
  }
  return out;
}

bool nearlyEqual(double a, double b, double rel) { return std::abs(a - b) <= rel * std::max({std::abs(a), std::abs(b), 1e-300}); }

// One model's entry of the reply: its medians into the rows of that model, when it is the robot unidyn loaded (nv,
// and two invariants of the coordinates' order, signs and halves at the neutral q), else a note saying how not.
void mergeReplyEntry(const nlohmann::json& m, const std::map<std::string, const BenchModel*>& timed,
                     std::vector<Row>& rows, std::vector<std::string>& notes) {
  const std::string name = m.at("name").get<std::string>();
  const auto it = timed.find(name);
  if (it == timed.end()) return;
  if (m.contains("error")) {
    notes.push_back("Pinocchio by its URDF parser, " + name + ": " + m.at("error").get<std::string>());
    return;
  }
  const Model<double>& model = *it->second->model;
  Data<double> data(model);
  const VectorX<double> q0 = neutral(model);
  const double trace = crba(model, data, q0).trace();
  const double gravity = nonLinearEffects(model, data, q0, VectorX<double>::Zero(model.nv())).norm();
  std::string mismatch;
  if (m.at("nv").get<Index>() != model.nv())
    mismatch = "nv " + std::to_string(m.at("nv").get<Index>()) + " against unidyn's " + std::to_string(model.nv());
  else if (!nearlyEqual(m.at("trace_M_neutral").get<double>(), trace, 1e-9))
    mismatch = "tr M(neutral) " + std::to_string(m.at("trace_M_neutral").get<double>()) + " against unidyn's " +
               std::to_string(trace);
  else if (!nearlyEqual(m.at("gravity_norm_neutral").get<double>(), gravity, 1e-9))
    mismatch = "|g(neutral)| " + std::to_string(m.at("gravity_norm_neutral").get<double>()) + " against unidyn's " +
               std::to_string(gravity);
  if (!mismatch.empty()) {
    notes.push_back("Pinocchio by its URDF parser, " + name + ": not the robot unidyn loaded (" + mismatch +
                    "): not compared");
    return;
  }
  const nlohmann::json& ns = m.at("ns");
  for (Row& r : rows) {
    if (r.model != name) continue;
    for (const char* variant : {"LOCAL", "WORLD", ""}) {
      const std::string key = r.algorithm + (*variant ? std::string("/") + variant : std::string());
      if (!ns.contains(key)) continue;
      const double t = ns.at(key).get<double>();
      if (r.pinocchio_urdf_ns < 0 || t < r.pinocchio_urdf_ns) r.pinocchio_urdf_ns = t, r.pinocchio_urdf_variant = variant;
    }
  }
}

}  // namespace

std::string pinocchioUrdfProgram() {
  namespace fs = std::filesystem;
  // a program named by the environment (another build of it; the tests' fabricated replies) comes first
  if (const char* env = std::getenv("UNIDYN_PINOCCHIO_URDF_PROGRAM"); env && *env) return env;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && ::access((self.parent_path() / kProgram).c_str(), X_OK) == 0) return (self.parent_path() / kProgram).string();
#ifdef UNIDYN_BENCH_PINOCCHIO_URDF
  if (::access(UNIDYN_BENCH_PINOCCHIO_URDF, X_OK) == 0) return UNIDYN_BENCH_PINOCCHIO_URDF;
#endif
  return "";
}

std::vector<std::string> addPinocchioUrdf(std::vector<Row>& rows, const std::vector<BenchModel>& models,
                                          const Options& options) {
  std::vector<std::string> notes;
  const std::string program = pinocchioUrdfProgram();
  if (program.empty()) {
    notes.push_back(std::string("Pinocchio by its URDF parser: not in this build (") + kProgram +
                    " is built with Pinocchio's parser, pinocchio::pinocchio_parsers)");
    return notes;
  }
  // what the child times, of what the rows hold (the rest, e.g. GJAC, have no URDF-loaded counterpart)
  std::string algorithms;
  for (Algorithm a : {Algorithm::ABA, Algorithm::RNEA, Algorithm::CRBA, Algorithm::Schur, Algorithm::FdReduced,
                      Algorithm::FdCrba})
    if (std::any_of(rows.begin(), rows.end(), [&](const Row& r) { return r.algorithm == toString(a); })) {
      std::string name = toString(a);
      std::transform(name.begin(), name.end(), name.begin(), [](unsigned char ch) { return std::tolower(ch); });
      algorithms += (algorithms.empty() ? "" : ",") + name;
    }
  if (algorithms.empty()) return notes;
  std::string command;
#ifdef UNIDYN_BENCH_PINOCCHIO_LIBRARY_PATH
  command += "LD_LIBRARY_PATH=" + shellQuote(UNIDYN_BENCH_PINOCCHIO_LIBRARY_PATH) + " ";
#endif
  command += "exec " + shellQuote(program) + " --states " + std::to_string(options.states) + " --seed " +
             std::to_string(options.seed);
  if (options.min_time > 0) command += " --min-time " + std::to_string(options.min_time);
  if (options.repetitions > 0) command += " --repetitions " + std::to_string(options.repetitions);
  command += " --algorithms " + algorithms;
  std::map<std::string, const BenchModel*> timed;
  for (const BenchModel& bm : models) {
    if (std::none_of(rows.begin(), rows.end(), [&](const Row& r) { return r.model == bm.name; })) continue;
    try {
      const auto [path, base] = urdfForPinocchio(bm);
      command += " " + shellQuote(bm.name) + " " + shellQuote(path) + " " + base;
      timed[bm.name] = &bm;
    } catch (const std::exception& e) {
      notes.push_back(std::string("Pinocchio by its URDF parser: ") + e.what());
    }
  }
  if (timed.empty()) return notes;
  static bool said = false;  // once: the runner calls this model by model, round by round
  if (!said) std::cerr << "unidyn bench: timing Pinocchio loaded by its URDF parser too (" << kProgram << ")...\n";
  said = true;
  nlohmann::json reply;
  try {
    reply = nlohmann::json::parse(run(command, program));
    if (!reply.is_object() || !reply.contains("models") || !reply.at("models").is_array())
      throw std::runtime_error(program + "'s reply has no \"models\" array");
  } catch (const nlohmann::json::exception& e) {
    notes.push_back("Pinocchio by its URDF parser: " + program + " replied with something other than JSON (" +
                    e.what() + "): not compared");
    return notes;
  } catch (const std::exception& e) {
    notes.push_back(std::string("Pinocchio by its URDF parser: ") + e.what() + ": not compared");
    return notes;
  }
  for (const nlohmann::json& m : reply.at("models")) {
    try {
      mergeReplyEntry(m, timed, rows, notes);
    } catch (const nlohmann::json::exception& e) {  // an entry without a field it needs, or of another type
      notes.push_back("Pinocchio by its URDF parser: an entry of " + program + "'s reply is not what it should be (" +
                      e.what() + "): not compared");
    }
  }
  return notes;
}

}  // namespace unidyn::bench
