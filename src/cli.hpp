#pragma once
// Shared pieces of the `unidyn` command-line tool: the subcommand interface, the usage error, a small argument
// parser, the parsers of option values and the URDF loading every subcommand does the same way. Each subcommand
// lives in its own file (info.cpp, eval.cpp, ...) and exports one `Subcommand`; main.cpp dispatches to it.

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "unidyn/io/urdf.hpp"
#include "unidyn/model/model.hpp"

namespace unidyn::cli {

// Exit statuses.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;  // the command ran and failed (e.g. the model did not load)
constexpr int kExitUsage = 2;    // wrong command line

/// Wrong command-line arguments: main prints the message and the subcommand's usage to stderr, exit status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One subcommand: `unidyn <name> <args...>`.
struct Subcommand {
  const char* name;
  const char* summary;  // one line, for `unidyn --help`
  const char* usage;    // the full help text, for `unidyn <name> --help` and after usage errors
  /// Runs with the arguments after the subcommand's name and returns the exit status. Throws UsageError for
  /// wrong arguments; any other exception is reported by main as "unidyn <name>: error: <message>", status 1.
  /// `--help`/`-h` never reaches it (main answers it).
  int (*run)(const std::vector<std::string>& args);
};

extern const Subcommand info_command;
extern const Subcommand eval_command;
extern const Subcommand bench_command;
extern const Subcommand sim_command;  // built with the cvode component (UNIDYN_WITH_SIM)

/// An option a subcommand accepts: `--name` alone (a flag), with a value (`--name VALUE`, `--name=VALUE`), or
/// with several (`--name V1 V2 V3`: `count` values, never in the `=` form, and read as values even if they look
/// like options, so that `--gravity 0 0 -9.81` works).
struct OptionSpec {
  std::string name;  // with the dashes: "--base"
  bool takes_value = false;
  int count = 1;  // values per occurrence, when takes_value
};

/// The parsed command line of a subcommand.
struct ParsedArgs {
  std::vector<std::string> positional;
  std::map<std::string, std::string> values;  // options with a value; the last occurrence wins
  std::map<std::string, std::vector<std::string>> value_lists;  // options with several values; the last wins
  std::set<std::string> flags;                // flags given (repeating one changes nothing)
  std::map<std::string, int> occurrences;     // how often each option was given, flags included

  bool has(const std::string& flag) const { return flags.count(flag) != 0; }
  std::optional<std::string> value(const std::string& option) const {
    const auto it = values.find(option);
    if (it == values.end()) return std::nullopt;
    return it->second;
  }
  std::optional<std::vector<std::string>> valueList(const std::string& option) const {
    const auto it = value_lists.find(option);
    if (it == value_lists.end()) return std::nullopt;
    return it->second;
  }
};

/// Splits `args` into options (as declared in `spec`) and positional arguments. `--` ends the options; a lone
/// `-` and negative numbers (`-1.5`) are positional. Throws UsageError for an unknown option, a missing value or
/// a value given to a flag.
inline ParsedArgs parseArgs(const std::vector<std::string>& args, const std::vector<OptionSpec>& spec) {
  const auto find = [&](const std::string& name) -> const OptionSpec* {
    for (const OptionSpec& o : spec)
      if (o.name == name) return &o;
    return nullptr;
  };
  ParsedArgs out;
  bool options_done = false;
  for (size_t k = 0; k < args.size(); ++k) {
    const std::string& a = args[k];
    const bool negative_number =
        a.size() >= 2 && a[0] == '-' && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.');
    if (options_done || a.size() < 2 || a[0] != '-' || negative_number) {
      out.positional.push_back(a);
      continue;
    }
    if (a == "--") {
      options_done = true;
      continue;
    }
    const size_t eq = a.find('=');
    const std::string name = a.substr(0, eq);
    const OptionSpec* o = a.compare(0, 2, "--") == 0 ? find(name) : nullptr;
    if (!o) throw UsageError("unknown option '" + a + "'");
    ++out.occurrences[name];
    if (!o->takes_value) {
      if (eq != std::string::npos) throw UsageError("option '" + name + "' takes no value");
      out.flags.insert(name);
    } else if (o->count > 1) {
      const size_t n = static_cast<size_t>(o->count);
      if (eq != std::string::npos || k + n >= args.size())
        throw UsageError("option '" + name + "' needs " + std::to_string(n) + " values, given as separate arguments");
      out.value_lists[name].assign(args.begin() + static_cast<std::ptrdiff_t>(k + 1),
                                   args.begin() + static_cast<std::ptrdiff_t>(k + 1 + n));
      k += n;
    } else if (eq != std::string::npos) {
      out.values[name] = a.substr(eq + 1);
    } else {
      if (k + 1 >= args.size()) throw UsageError("option '" + name + "' needs a value");
      out.values[name] = args[++k];
    }
  }
  return out;
}

/// True if `args` asks for help (`-h` or `--help` before any `--`).
inline bool wantsHelp(const std::vector<std::string>& args) {
  for (const std::string& a : args) {
    if (a == "--") return false;
    if (a == "-h" || a == "--help") return true;
  }
  return false;
}

/// The message of a library exception without the library's own "unidyn: " prefix (we add our own).
inline std::string errorMessage(const std::exception& e) {
  std::string msg = e.what();
  const std::string prefix = "unidyn: ";
  if (msg.compare(0, prefix.size(), prefix) == 0) msg.erase(0, prefix.size());
  return msg;
}

/// Runs a subcommand as `unidyn <name>` does (main.cpp, and the benchmark runner's own main): `--help` prints its
/// usage; a UsageError prints the message and the usage to stderr (status 2), any other exception
/// "unidyn <name>: error: <message>" (status 1).
inline int runSubcommand(const Subcommand& cmd, const std::vector<std::string>& args) {
  const std::string who = std::string("unidyn ") + cmd.name;
  if (wantsHelp(args)) {
    std::cout << cmd.usage;
    return kExitOk;
  }
  try {
    return cmd.run(args);
  } catch (const UsageError& e) {
    std::cerr << who << ": " << e.what() << "\n\n" << cmd.usage;
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << who << ": error: " << errorMessage(e) << "\n";
  } catch (...) {
    std::cerr << who << ": error: unknown exception\n";
  }
  return kExitFailure;
}

/// The base modes by their command-line names (the names of unidyn::toString(BaseMode)).
inline const std::vector<BaseMode>& baseModes() {
  static const std::vector<BaseMode> modes{BaseMode::Fixed, BaseMode::FreeFloating, BaseMode::FreeFlying,
                                           BaseMode::Flexible, BaseMode::Mobile};
  return modes;
}

inline BaseMode parseBaseMode(const std::string& text) {
  std::string names;
  for (BaseMode m : baseModes()) {
    if (text == toString(m)) return m;
    names += (names.empty() ? "" : ", ") + std::string(toString(m));
  }
  throw UsageError("bad --base value '" + text + "' (expected one of: " + names + ")");
}

/// The loader's inertia policy by its command-line name (`--inertia keep|repair|reject`).
inline InertiaPolicy parseInertiaPolicy(const std::string& text) {
  for (InertiaPolicy p : {InertiaPolicy::Keep, InertiaPolicy::Repair, InertiaPolicy::Reject})
    if (text == toString(p)) return p;
  throw UsageError("bad --inertia value '" + text + "' (expected one of: keep, repair, reject)");
}

/// Rejects a repeated `option` where the last one winning would silently drop what the first one said.
inline void requireAtMostOnce(const ParsedArgs& p, const std::string& option) {
  const auto it = p.occurrences.find(option);
  if (it != p.occurrences.end() && it->second > 1) throw UsageError("option '" + option + "' given more than once");
}

/// The one positional argument of a subcommand that takes exactly one (`what`: "the URDF file").
inline const std::string& onePositional(const ParsedArgs& p, const std::string& what) {
  if (p.positional.empty()) throw UsageError("missing " + what + " argument");
  if (p.positional.size() > 1) throw UsageError("unexpected argument '" + p.positional[1] + "'");
  return p.positional[0];
}

/// A finite number given on the command line (`what` names it in the error: "--gravity value").
inline double parseNumber(const std::string& text, const std::string& what) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(begin, &end);
  const bool whole = !text.empty() && end == begin + text.size() && !std::isspace(static_cast<unsigned char>(text[0]));
  if (!whole) throw UsageError("bad " + what + " '" + text + "' (expected a number)");
  if (!std::isfinite(x) || (errno == ERANGE && std::abs(x) > 1.0))  // overflow; underflow to ~0 is fine
    throw UsageError("bad " + what + " '" + text + "' (not a finite number)");
  return x;
}

/// The closest of `names` to `name` by edit distance, if close enough to be a likely typo ("" if none).
inline std::string closestName(const std::string& name, const std::vector<std::string>& names) {
  const auto distance = [](const std::string& a, const std::string& b) {
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
      size_t diag = row[0];
      row[0] = i;
      for (size_t j = 1; j <= b.size(); ++j) {
        const size_t up = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
        diag = up;
      }
    }
    return row[b.size()];
  };
  std::string best;
  size_t best_d = std::max<size_t>(2, name.size() / 3) + 1;  // a few typos, more for long names
  for (const std::string& n : names) {
    const size_t d = distance(name, n);
    if (d < best_d) best_d = d, best = n;
  }
  return best;
}

// ---- the model -----------------------------------------------------------------------------------------------

struct LoadedModel {
  Model<double> model;
  urdf::LoadReport report;
};

/// A URDF file as every subcommand loads it: the root link joined to the world by `base`, inertias under the policy
/// `inertia` (`--inertia`), the warnings kept in the report (each subcommand decides where they go) rather than
/// printed by the loader.
inline LoadedModel loadUrdf(const std::string& path, BaseMode base,
                            const Vector3<double>& gravity = Vector3<double>::Zero(),
                            InertiaPolicy inertia = InertiaPolicy::Keep) {
  urdf::LoadOptions options;
  options.base = base;
  options.gravity = gravity;
  options.inertia = inertia;
  options.warning = [](const std::string&) {};
  urdf::LoadReport report;
  Model<double> model = urdf::loadModel(path, options, &report);
  return {std::move(model), std::move(report)};
}

// ---- output helpers ---------------------------------------------------------------------------------------

/// A number for people: `precision` significant digits, no "-0".
inline std::string formatNumber(double x, int precision = 6) {
  std::ostringstream os;
  os.precision(precision);
  os << (x == 0.0 ? 0.0 : x);
  return os.str();
}

/// A plain-text table: every column padded to its widest cell, columns two spaces apart, no trailing blanks.
class Table {
 public:
  explicit Table(std::vector<std::string> header) : rows_{std::move(header)} {}
  void addRow(std::vector<std::string> row) { rows_.push_back(std::move(row)); }

  void print(std::ostream& os, const std::string& indent = "  ") const {
    std::vector<size_t> width;
    for (const auto& row : rows_) {
      if (width.size() < row.size()) width.resize(row.size(), 0);
      for (size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
    }
    for (const auto& row : rows_) {
      std::string line = indent;
      for (size_t c = 0; c < row.size(); ++c) {
        line += row[c];
        if (c + 1 < row.size()) line += std::string(width[c] - row[c].size() + 2, ' ');
      }
      while (!line.empty() && line.back() == ' ') line.pop_back();
      os << line << "\n";
    }
  }

 private:
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace unidyn::cli
