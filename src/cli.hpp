#pragma once
// Shared pieces of the `unidyn` command-line tool: the subcommand interface, the usage error, a small argument
// parser and the parsers of option values. Each subcommand lives in its own file (info.cpp, ...) and exports one
// `Subcommand`; main.cpp dispatches to it.

#include <cctype>
#include <map>
#include <optional>
#include <set>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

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

/// An option a subcommand accepts: `--name` alone (a flag) or with a value (`--name VALUE`, `--name=VALUE`).
struct OptionSpec {
  std::string name;  // with the dashes: "--base"
  bool takes_value = false;
};

/// The parsed command line of a subcommand.
struct ParsedArgs {
  std::vector<std::string> positional;
  std::map<std::string, std::string> values;  // options with a value; the last occurrence wins
  std::set<std::string> flags;                // flags given (repeating one changes nothing)

  bool has(const std::string& flag) const { return flags.count(flag) != 0; }
  std::optional<std::string> value(const std::string& option) const {
    const auto it = values.find(option);
    if (it == values.end()) return std::nullopt;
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
    if (!o->takes_value) {
      if (eq != std::string::npos) throw UsageError("option '" + name + "' takes no value");
      out.flags.insert(name);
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
