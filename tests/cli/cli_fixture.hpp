// The fixture of the command's end-to-end tests (tests/cli/, tests/study/): the built binary
// (QSPHERE_BIN) run in a scratch directory, its exit code, stdout and stderr; and the helpers of
// the tests that spawn, signal and watch processes. Thread-safety: one test at a time per process.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "geometry/model/particle_io.hpp"
#include "geometry/base/version.hpp"
#include "geometry/rays/radial_depth.hpp"
#include "study_compare.hpp"
#include "scratch_dir.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

using qsphere::test::slurp;

namespace {

using qsphere::test::Outcome;
using qsphere::test::expect_refused;

// Rows of a comma-separated text (no quoting), header first, empty last cells kept.
inline std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    auto& row = rows.emplace_back();
    std::size_t start = 0;
    for (std::size_t comma; (comma = line.find(',', start)) != std::string::npos; start = comma + 1)
      row.push_back(line.substr(start, comma - start));
    row.push_back(line.substr(start));
  }
  return rows;
}

class Cli : public qsphere::test::ScratchDirTest {
 protected:
  Cli() : ScratchDirTest("qsphere_cli_") {}

  Outcome run(const std::string& args, const std::string& stdin_text = "") {
    const fs::path in = dir_ / "stdin.txt", out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    std::ofstream(in) << stdin_text;
    const std::string cmd = "cd '" + dir_.string() + "' && '" QSPHERE_BIN "' --quiet " + args + " < '" +
                            in.string() + "' > '" + out.string() + "' 2> '" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    Outcome r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
    fs::remove(in);
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  // Only the files a command was meant to write may appear: no partial or temporary files.
  std::size_t files_in_dir() const {
    return std::distance(fs::directory_iterator(dir_), fs::directory_iterator());
  }

  static std::string invalid(const std::string& name) { return std::string(QSPHERE_DATA_DIR) + "/invalid/" + name; }
  /// run(args), expected to succeed (exit 0; else the failure names the command and its stderr).
  Outcome ok(const std::string& args) {
    Outcome r = run(args);
    EXPECT_EQ(r.code, 0) << args << "\n" << r.err;
    return r;
  }
  /// A file of data/: data("scenes/paper.toml").
  static std::string data(const std::string& name) { return std::string(QSPHERE_DATA_DIR) + "/" + name; }


  // Starts qsphere with `args` in the scratch directory, sends SIGTERM once it has used
  // `cpu_seconds` of CPU (a sign of progress, not a time), and expects a clean exit 130.
  void terminate_after_cpu(const std::string& args, double cpu_seconds);
};

// Waits (up to 30 s) until process p has used `seconds` of CPU in user mode, or has ended: a
// sign of progress that does not depend on the machine's speed.
// Runs `cmd` with /bin/sh in a child process (`exec` in cmd makes the child the command itself).
inline pid_t spawn_shell(const std::string& cmd) {
  const pid_t child = fork();
  if (child == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return child;
}

inline void wait_for_cpu(pid_t p, double seconds) {
  const double tick = double(sysconf(_SC_CLK_TCK));
  for (int i = 0; i < 3000; ++i) {
    const std::string stat = slurp("/proc/" + std::to_string(p) + "/stat");
    const std::size_t close = stat.rfind(')');
    if (close == std::string::npos) return;
    std::istringstream rest(stat.substr(close + 2));
    std::string field;
    long utime = 0;
    for (int f = 3; f <= 14 && rest >> field; ++f)  // field 14 of stat: utime, in clock ticks
      if (f == 14) utime = std::stol(field);
    if (double(utime) / tick >= seconds) return;
    usleep(10000);
  }
}

// The particle file without the fields a run may not reproduce (its wall time, the reference's
// path as given), as sorted JSON.
inline nlohmann::json without_run_fields(const fs::path& p) {
  nlohmann::json j = nlohmann::json::parse(slurp(p));
  j["meta"].erase("time_s");
  j["meta"].erase("reference");
  return j;
}

// The children of process `parent` (from /proc/*/stat) whose command line contains `word`.
inline std::vector<pid_t> children_of(pid_t parent, const std::string& word) {
  std::vector<pid_t> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string stat = slurp(e.path() / "stat");
    const std::size_t close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    std::string cmdline = slurp(e.path() / "cmdline");
    std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
    if (ppid == parent && cmdline.find(word) != std::string::npos) out.push_back(pid_t(std::stol(name)));
  }
  return out;
}

// Whether process p still runs (absent or a zombie: it does not).
inline bool alive(pid_t p) {
  const std::string stat = slurp("/proc/" + std::to_string(p) + "/stat");
  const std::size_t close = stat.rfind(')');
  return close != std::string::npos && stat.size() > close + 2 && stat[close + 2] != 'Z';
}

inline void Cli::terminate_after_cpu(const std::string& args, double cpu_seconds) {
  const pid_t child = spawn_shell("cd '" + dir_.string() + "' && exec '" QSPHERE_BIN "' " + args + " > /dev/null 2>&1");
  ASSERT_GT(child, 0);
  wait_for_cpu(child, cpu_seconds);
  kill(child, SIGTERM);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "ended by the signal, not cleanly";
  EXPECT_EQ(WEXITSTATUS(status), 130);
}

}  // namespace
