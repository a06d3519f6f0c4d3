// The study plan's runner: dependency tracking, fingerprints, concurrent children on k slots,
// manifests. Units: none. Thread-safety: single-threaded scheduler; children are processes.
#include "tools/study_plan.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <tbb/info.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "geometry/error.hpp"
#include "tools/cli_support.hpp"

extern char** environ;

namespace qsphere::cli {

namespace fs = std::filesystem;

bool follow_plan_parent() {
  const char* v = std::getenv(kPlanParentVariable);
  if (!v) return true;
  const pid_t parent = pid_t(std::strtol(v, nullptr, 10));
  unsetenv(kPlanParentVariable);  // for this step only: not for what it starts (a script's qsphere)
  // Not the runner's child while the runner lives (a stale variable in a shell): nothing to
  // follow. The runner gone before this check: the step was orphaned, so it does nothing.
  if (getppid() != parent) return parent > 0 && kill(parent, 0) == 0;
  if (prctl(PR_SET_PDEATHSIG, SIGTERM) != 0) return true;  // not fatal: the runner still stops us on failure
  // The runner may have died between the check above and the request: then nobody signals us.
  return getppid() == parent;
}

PlanStep child_step(std::string name, std::vector<std::string> args, std::vector<std::filesystem::path> inputs,
                    std::vector<std::filesystem::path> outputs, std::filesystem::path stdout_to, std::string program) {
  PlanStep st;
  st.name = std::move(name);
  st.inputs = std::move(inputs);
  st.outputs = std::move(outputs);
  st.command = [args = std::move(args)] { return args; };
  st.stdout_to = std::move(stdout_to);
  st.program = std::move(program);
  return st;
}

PlanStep local_step(std::string name, std::vector<std::filesystem::path> inputs, std::string params,
                    std::vector<std::filesystem::path> outputs,
                    std::function<std::map<std::filesystem::path, std::string>()> make) {
  PlanStep st;
  st.name = std::move(name);
  st.inputs = std::move(inputs);
  st.outputs = std::move(outputs);
  st.make = std::move(make);
  st.params = std::move(params);
  return st;
}

void StudyPlan::add(PlanStep step) {
  if (!step.command == !step.make) throw std::logic_error("plan step " + step.name + ": give a command or in-process work");
  for (const auto& s : steps_) {
    if (s.name == step.name) throw std::logic_error("plan step " + step.name + " added twice");
    for (const auto& o : s.outputs)
      if (std::find(step.outputs.begin(), step.outputs.end(), o) != step.outputs.end())
        throw std::logic_error("plan steps " + s.name + " and " + step.name + " both write " + o.string());
  }
  steps_.push_back(std::move(step));
}

std::vector<std::vector<std::size_t>> StudyPlan::dependencies() const {
  std::map<fs::path, std::size_t> writer;
  for (std::size_t i = 0; i < steps_.size(); ++i)
    for (const auto& o : steps_[i].outputs) writer[o] = i;
  std::vector<std::vector<std::size_t>> deps(steps_.size());
  for (std::size_t i = 0; i < steps_.size(); ++i) {
    for (const auto& in : steps_[i].inputs) {
      const auto it = writer.find(in);
      if (it == writer.end()) continue;  // a file from outside the plan
      if (it->second >= i)
        throw std::logic_error("plan step " + steps_[i].name + " reads " + in.string() + ", written by the later step " +
                               steps_[it->second].name);
      deps[i].push_back(it->second);
    }
    std::sort(deps[i].begin(), deps[i].end());
    deps[i].erase(std::unique(deps[i].begin(), deps[i].end()), deps[i].end());
  }
  return deps;
}

namespace {

// FNV-1a, 64 bit: a content fingerprint for skipping unchanged steps (not a security hash).
struct Fnv {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void add(std::string_view s) {
    for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
    h = (h ^ 0xff) * 0x100000001b3ull;  // separator, so ("ab","c") ≠ ("a","bc")
  }
  std::string hex() const {
    char b[17];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
    return b;
  }
};

using Clock = std::chrono::steady_clock;

// A child that is running: its step, its start, its capture files.
struct Running {
  std::size_t step;
  Clock::time_point start;
  fs::path err, out_tmp;
  std::string hash;
  std::vector<std::string> params;
};

class Runner {
 public:
  Runner(const StudyPlan& plan, const RunnerOptions& o) : plan_(plan), o_(o) {
    fs::create_directories(o_.out / ".steps");
    // The executable's own bytes: a rebuilt qsphere reruns everything, whatever its version string.
    Fnv f;
    f.add(read_text("/proc/self/exe"));
    self_ = f.hex();
    const int total = o_.threads > 0 ? o_.threads : tbb::info::default_concurrency();
    child_threads_ = std::max(1, total / std::max(1, o_.jobs));
  }

  void run() {
    // SIGINT or SIGTERM stops the run: the running steps are stopped too (Interrupted, exit 130).
    const StopOnSignal stop;
    stop_ = &stop.flag();
    const auto& steps = plan_.steps();
    const auto deps = plan_.dependencies();
    enum class State { waiting, running, done };
    std::vector<State> state(steps.size(), State::waiting);
    const std::size_t slots = std::size_t(std::max(1, o_.jobs));
    std::size_t finished = 0;
    try {
      while (finished < steps.size()) {
        // Start the ready steps, in plan order, while a slot is free; skip the unchanged ones.
        bool started = false;
        for (std::size_t i = 0; i < steps.size() && running_.size() < slots; ++i) {
          if (stop_->load()) throw Interrupted("interrupted: the running steps were stopped");
          if (state[i] != State::waiting) continue;
          if (!std::all_of(deps[i].begin(), deps[i].end(), [&](std::size_t d) { return state[d] == State::done; })) continue;
          if (begin(i)) {
            state[i] = State::running;
          } else {
            state[i] = State::done;
            ++finished;
          }
          started = true;
        }
        if (running_.empty()) {
          if (!started && finished < steps.size()) throw std::logic_error("study plan: no step can start");
          continue;
        }
        if (started) continue;  // look again for ready steps before waiting
        const std::size_t i = wait_one();
        state[i] = State::done;
        ++finished;
      }
    } catch (...) {
      stop_all();
      throw;
    }
  }

 private:
  // Prepares step i: a fingerprint match finishes it (false); otherwise in-process work runs now
  // (false) and a child is started (true: it is running).
  bool begin(std::size_t i) {
    const PlanStep& s = plan_.steps()[i];
    std::vector<std::string> params;
    if (s.command) {
      params = {s.program};
      const auto args = s.command();
      params.insert(params.end(), args.begin(), args.end());
    } else {
      params = {s.params};
    }
    Fnv f;
    f.add(self_);
    for (const auto& a : params) f.add(a);
    for (const auto& in : s.inputs) f.add(read_text(in.string()));
    const std::string hash = f.hex();
    const fs::path manifest = manifest_of(s);
    bool fresh = fs::exists(manifest);
    if (fresh) {
      try {
        fresh = nlohmann::json::parse(read_text(manifest.string())).value("hash", "") == hash;
      } catch (const nlohmann::json::exception&) {
        fresh = false;
      }
    }
    for (const auto& o : s.outputs) fresh = fresh && fs::exists(o);
    if (fresh) {
      std::fprintf(stderr, "%-30s unchanged, skipped\n", s.name.c_str());
      return false;
    }
    // The old manifest goes first: a step that dies half-way must not look done next time.
    fs::remove(manifest);
    const auto t0 = Clock::now();
    if (s.make) {
      for (const auto& [path, text] : s.make()) write_file_atomic(path.string(), text);
      finish(s, hash, params, t0);
      return false;
    }
    spawn(i, std::vector<std::string>(params.begin() + 1, params.end()), hash, params, t0);
    return true;
  }

  fs::path manifest_of(const PlanStep& s) const { return o_.out / ".steps" / (s.name + ".json"); }

  void finish(const PlanStep& s, const std::string& hash, const std::vector<std::string>& params, Clock::time_point t0) {
    const double sec = std::chrono::duration<double>(Clock::now() - t0).count();
    write_file_atomic(manifest_of(s).string(),
                      nlohmann::json{{"hash", hash}, {"params", params}, {"seconds", sec}}.dump(2) + "\n");
    std::fprintf(stderr, "%-30s done in %6.2f s\n", s.name.c_str(), sec);
  }

  void spawn(std::size_t i, const std::vector<std::string>& args, const std::string& hash,
             const std::vector<std::string>& params, Clock::time_point t0) {
    const PlanStep& s = plan_.steps()[i];
    std::vector<std::string> argv;
    if (s.program.empty()) {
      argv = {"/proc/self/exe", "--quiet"};
      // Thread counts never change a step's outputs, so they stay out of its fingerprint.
      if (o_.threads > 0 || o_.jobs > 1) argv.insert(argv.end(), {"--threads", std::to_string(child_threads_)});
    } else {
      argv = {s.program};
    }
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    Running r{i, t0, o_.out / ".steps" / (s.name + ".stderr"), o_.out / ".steps" / (s.name + ".stdout.tmp"), hash, params};
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, r.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 1, s.stdout_to.empty() ? "/dev/null" : r.out_tmp.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    // The child learns who its runner is (kPlanParentVariable), so that a qsphere child asks the
    // kernel for SIGTERM when the runner dies, even by SIGKILL (tools/main.cpp).
    std::vector<std::string> env_text;
    for (char** e = environ; *e; ++e)
      if (std::strncmp(*e, kPlanParentVariable, std::strlen(kPlanParentVariable)) != 0 ||
          (*e)[std::strlen(kPlanParentVariable)] != '=')
        env_text.emplace_back(*e);
    env_text.push_back(std::string(kPlanParentVariable) + "=" + std::to_string(getpid()));
    std::vector<char*> envp;
    for (auto& e : env_text) envp.push_back(e.data());
    envp.push_back(nullptr);
    pid_t pid = 0;
    const int rc = s.program.empty() ? posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, cargv.data(), envp.data())
                                     : posix_spawnp(&pid, s.program.c_str(), &fa, nullptr, cargv.data(), envp.data());
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) throw Error("step " + s.name + ": cannot start " + argv[0] + ": " + std::strerror(rc));
    running_.emplace(pid, std::move(r));
  }

  // Waits for any running child; finishes its step and returns its index, or throws when it failed.
  std::size_t wait_one() {
    int status = 0;
    pid_t pid;
    for (;;) {
      pid = waitpid(-1, &status, 0);
      if (stop_->load()) {
        if (const auto it = running_.find(pid); pid >= 0 && it != running_.end()) {  // ended just now
          std::error_code ec;
          fs::remove(it->second.err, ec);
          fs::remove(it->second.out_tmp, ec);
          running_.erase(it);
        }
        throw Interrupted("interrupted: the running steps were stopped");
      }
      if (pid >= 0 && running_.count(pid)) break;
      if (pid < 0 && errno != EINTR) throw Error(std::string("study runner: waitpid: ") + std::strerror(errno));
    }
    const Running r = running_.at(pid);
    running_.erase(pid);
    const PlanStep& s = plan_.steps()[r.step];
    const std::string msg = fs::exists(r.err) ? read_text(r.err.string()) : "";
    fs::remove(r.err);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      fs::remove(r.out_tmp);
      std::fprintf(stderr, "%s", msg.c_str());
      if (WIFSIGNALED(status)) throw StepError("step " + s.name + " killed by signal " + std::to_string(WTERMSIG(status)), 1);
      throw StepError("step " + s.name + " failed (exit " + std::to_string(WEXITSTATUS(status)) + ")", WEXITSTATUS(status));
    }
    if (!s.stdout_to.empty()) {  // through write_file_atomic: synced before the manifest says done
      write_file_atomic(s.stdout_to.string(), read_text(r.out_tmp.string()));
      fs::remove(r.out_tmp);
    }
    finish(s, r.hash, r.params, r.start);
    return r.step;
  }

  // After a failure: the other children are stopped and reaped; none of them leaves a manifest.
  void stop_all() {
    for (const auto& [pid, r] : running_) ::kill(pid, SIGTERM);
    for (const auto& [pid, r] : running_) {
      int status = 0;
      while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      std::error_code ec;
      fs::remove(r.err, ec);
      fs::remove(r.out_tmp, ec);
    }
    running_.clear();
  }

  const StudyPlan& plan_;
  RunnerOptions o_;
  const std::atomic<bool>* stop_ = nullptr;
  std::string self_;
  int child_threads_ = 1;
  std::map<pid_t, Running> running_;
};

}  // namespace

void run_plan(const StudyPlan& plan, const RunnerOptions& options) { Runner(plan, options).run(); }

}  // namespace qsphere::cli
