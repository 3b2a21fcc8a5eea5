// `unidyn`: the command-line tool. Dispatches `unidyn <subcommand> [args...]` to the subcommand's file.
//
// Exit status: 0 success, 1 the command failed (e.g. the model did not load), 2 wrong command line.

#include <exception>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include "cli.hpp"

namespace {

using unidyn::cli::Subcommand;

const std::vector<const Subcommand*>& subcommands() {
  static const std::vector<const Subcommand*> all{&unidyn::cli::info_command, &unidyn::cli::eval_command,
                                                 &unidyn::cli::bench_command};
  return all;
}

const Subcommand* findSubcommand(const std::string& name) {
  for (const Subcommand* c : subcommands())
    if (name == c->name) return c;
  return nullptr;
}

void printUsage(std::ostream& os) {
  os << "usage: unidyn <command> [options] [arguments]\n"
        "       unidyn <command> --help      (or: unidyn help <command>)\n"
        "\n"
        "commands:\n";
  for (const Subcommand* c : subcommands()) os << "  " << std::left << std::setw(10) << c->name << c->summary << "\n";
  os << "\n"
        "exit status: 0 success, 1 the command failed, 2 wrong command line\n";
}

// The message of a library exception without the library's own "unidyn: " prefix (we add our own).
std::string message(const std::exception& e) {
  std::string msg = e.what();
  const std::string prefix = "unidyn: ";
  if (msg.compare(0, prefix.size(), prefix) == 0) msg.erase(0, prefix.size());
  return msg;
}

int runSubcommand(const Subcommand& cmd, const std::vector<std::string>& args) {
  const std::string who = std::string("unidyn ") + cmd.name;
  if (unidyn::cli::wantsHelp(args)) {
    std::cout << cmd.usage;
    return unidyn::cli::kExitOk;
  }
  try {
    return cmd.run(args);
  } catch (const unidyn::cli::UsageError& e) {
    std::cerr << who << ": " << e.what() << "\n\n" << cmd.usage;
    return unidyn::cli::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << who << ": error: " << message(e) << "\n";
  } catch (...) {
    std::cerr << who << ": error: unknown exception\n";
  }
  return unidyn::cli::kExitFailure;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + (argc > 0 ? 1 : 0), argv + (argc > 0 ? argc : 0));
  if (args.empty()) {
    std::cerr << "unidyn: no command given\n\n";
    printUsage(std::cerr);
    return unidyn::cli::kExitUsage;
  }
  const std::string& name = args[0];
  if (name == "-h" || name == "--help") {
    printUsage(std::cout);
    return unidyn::cli::kExitOk;
  }
  if (name == "help") {  // `unidyn help [command]`
    if (args.size() == 1) {
      printUsage(std::cout);
      return unidyn::cli::kExitOk;
    }
    if (const Subcommand* cmd = findSubcommand(args[1]); cmd && args.size() == 2) {
      std::cout << cmd->usage;
      return unidyn::cli::kExitOk;
    }
    std::cerr << "unidyn help: expected one command name\n\n";
    printUsage(std::cerr);
    return unidyn::cli::kExitUsage;
  }
  if (const Subcommand* cmd = findSubcommand(name))
    return runSubcommand(*cmd, std::vector<std::string>(args.begin() + 1, args.end()));
  std::cerr << "unidyn: unknown command '" << name << "'\n\n";
  printUsage(std::cerr);
  return unidyn::cli::kExitUsage;
}
