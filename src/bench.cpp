// `unidyn bench`: runs the benchmark runner `unidyn-bench` (bench_runner.cpp) as a child process, passing the
// arguments through and its exit status back. The runner is compiled with -O3 -march=native (a benchmark measures
// the CPU it runs on); `unidyn` itself is not, so that a package built on one machine runs on another.
//
// Where the runner is: beside this executable (the build tree, or an install with both in bin/), else at the
// install-relative libexec path (UNIDYN_BENCH_RUNNER_FROM_BIN, e.g. ../libexec/unidyn).

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "bench_usage.hpp"
#include "cli.hpp"

namespace unidyn::cli {
int runSimBenchmark(const std::vector<std::string>& args);  // bench_sim.cpp
}  // namespace unidyn::cli

extern char** environ;

namespace unidyn::cli {

namespace {

// `--sim` times a simulation in this process (bench_sim.cpp): the build `unidyn sim` runs, not the runner's
bool wantsSim(const std::vector<std::string>& args) {
  const auto end = std::find(args.begin(), args.end(), "--");
  return std::find(args.begin(), end, "--sim") != end;
}

int runSim(const std::vector<std::string>& args) {
#if defined(UNIDYN_WITH_SIM_BENCH)
  return runSimBenchmark(args);
#else
  (void)args;
  throw std::runtime_error("this build of unidyn cannot time simulations (--sim needs the cvode component and Google "
                           "Benchmark at configure time; Debian: libsundials-dev, libbenchmark-dev)");
#endif
}

#if defined(UNIDYN_BENCH_RUNNER)

namespace fs = std::filesystem;

/// The runner's path; throws naming every place looked at when it is in none of them.
std::string findRunner() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the benchmark runner: /proc/self/exe is unreadable (" + ec.message() + ")");
  const fs::path dir = self.parent_path();
  const std::vector<fs::path> candidates{dir / UNIDYN_BENCH_RUNNER,
                                         (dir / UNIDYN_BENCH_RUNNER_FROM_BIN / UNIDYN_BENCH_RUNNER).lexically_normal()};
  std::string looked;
  for (const fs::path& p : candidates) {
    if (fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0) return p.string();
    looked += (looked.empty() ? "" : ", ") + p.string();
  }
  throw std::runtime_error("the benchmark runner " + std::string(UNIDYN_BENCH_RUNNER) + " is missing (looked for " +
                           looked + "); it is built and installed with unidyn when Google Benchmark is found "
                           "(the CMake target unidyn_bench_runner)");
}

int runBench(const std::vector<std::string>& args) {
  if (wantsSim(args)) return runSim(args);
  const std::string runner = findRunner();
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(runner.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::cout.flush();
  std::cerr.flush();
  pid_t pid = 0;
  if (const int e = posix_spawn(&pid, runner.c_str(), nullptr, nullptr, argv.data(), environ))
    throw std::runtime_error("cannot run the benchmark runner " + runner + ": " + std::strerror(e));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error("waiting for the benchmark runner failed: " + std::string(std::strerror(errno)));
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  const int sig = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  std::cerr << "unidyn bench: error: the benchmark runner " << runner << " was killed by signal " << sig << " ("
            << strsignal(sig) << ")"
            << (sig == SIGILL ? ": it was compiled with -march=native for another CPU; rebuild it on this machine" : "")
            << "\n";
  return 128 + sig;
}

#else

int runBench(const std::vector<std::string>& args) {
  if (wantsSim(args)) return runSim(args);
  throw std::runtime_error("this build of unidyn has no benchmark runner (Google Benchmark was not found at "
                           "configure time; Debian: libbenchmark-dev)");
}

#endif

}  // namespace

const Subcommand bench_command{"bench",
                               "time ABA, RNEA, CRBA and the Schur-complement solve (beside Pinocchio when built with it)",
                               kBenchUsage, &runBench};

}  // namespace unidyn::cli
