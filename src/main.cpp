// `unidyn`: the command-line tool. Dispatches `unidyn <subcommand> [args...]` to the subcommand's file.
//
// Exit status: 0 success, 1 the command failed (e.g. the model did not load), 2 wrong command line.

#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include "cli.hpp"

namespace {

using unidyn::cli::Subcommand;

const std::vector<const Subcommand*>& subcommands() {
  static const std::vector<const Subcommand*> all{&unidyn::cli::info_command, &unidyn::cli::eval_command,
#ifdef UNIDYN_WITH_SIM
                                                 &unidyn::cli::sim_command,
#endif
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
    return unidyn::cli::runSubcommand(*cmd, std::vector<std::string>(args.begin() + 1, args.end()));
  std::cerr << "unidyn: unknown command '" << name << "'\n\n";
  printUsage(std::cerr);
  return unidyn::cli::kExitUsage;
}
