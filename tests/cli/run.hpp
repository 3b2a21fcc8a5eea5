#pragma once
// Running the `unidyn` binary from a test: a separate process, stdout and stderr captured apart, and a scratch
// directory for the files it reads. Shared by test_cli.cpp and test_eval.cpp. Needs UNIDYN_CLI (the binary).
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace unidyn_cli_test {

namespace fs = std::filesystem;

// ---- running the binary ------------------------------------------------------------------------------------

struct Run {
  int status = -1;  // exit status; 128 + signal if it was killed
  std::string out, err;
};

inline std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// A scratch directory, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "unidyn-cli-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name, const std::string& contents) const {
    const std::string p = (path_ / name).string();
    std::ofstream(p, std::ios::binary) << contents;
    return p;
  }
  std::string path() const { return path_.string(); }

 private:
  fs::path path_;
};

inline std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs `unidyn args...` with stdout and stderr captured separately.
inline Run runCli(const std::vector<std::string>& args) {
  const TempDir tmp;
  const std::string err_path = tmp.path() + "/stderr";
  std::string cmd = shellQuote(UNIDYN_CLI);
  for (const std::string& a : args) cmd += " " + shellQuote(a);
  cmd += " 2>" + shellQuote(err_path) + " </dev/null";
  Run r;
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int ws = pclose(p);
  r.status = WIFEXITED(ws) ? WEXITSTATUS(ws) : WIFSIGNALED(ws) ? 128 + WTERMSIG(ws) : -1;
  r.err = readFile(err_path);
  return r;
}

inline std::string show(const std::vector<std::string>& args, const Run& r) {
  std::string s = "unidyn";
  for (const std::string& a : args) s += " " + a;
  return s + "\n  status " + std::to_string(r.status) + "\n  stdout: " + r.out.substr(0, 2000) + "\n  stderr: " + r.err;
}

}  // namespace unidyn_cli_test
