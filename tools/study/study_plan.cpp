// The study plan's runner: dependency tracking, fingerprints, concurrent children on k slots per
// rank, manifests; and the loop by which ranks other than 0 serve its children (messages through
// tools/mpi_ranks). Units: none. Thread-safety: single-threaded scheduler; children are processes.
#include "tools/study/study_plan.hpp"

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

#include "geometry/base/error.hpp"
#include "tools/cli_support.hpp"
#include "tools/study/mpi_ranks.hpp"
#include "geometry/base/json_text.hpp"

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

// The messages between rank 0's runner and the other ranks (JSON texts).
enum Tag : int { kTask = 11, kResult = 12, kCancel = 13, kCancelled = 14, kStop = 15 };

// A child's command line: this executable (quiet, with threads / jobs threads when the run
// divides them) or `program`, then `args`. Thread counts never change a step's outputs, so they
// stay out of its fingerprint.
std::vector<std::string> child_argv(const std::string& program, const std::vector<std::string>& args, int threads, int jobs) {
  std::vector<std::string> argv;
  if (program.empty()) {
    argv = {"/proc/self/exe", "--quiet"};
    const int total = threads > 0 ? threads : tbb::info::default_concurrency();
    if (threads > 0 || jobs > 1) argv.insert(argv.end(), {"--threads", std::to_string(std::max(1, total / std::max(1, jobs)))});
  } else {
    argv = {program};
  }
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

// Starts argv[0] (this executable when `self`, else found on PATH) in `cwd` with stderr to `err`
// and stdout to `out` (/dev/null when empty). The child learns who its runner is
// (kPlanParentVariable), so that a qsphere child asks the kernel for SIGTERM when the runner
// dies, even by SIGKILL (tools/main.cpp); it does not see an MPI launcher's variables, or an
// MPI-linked child would try to join the run.
pid_t start_child(std::vector<std::string> argv, bool self, const fs::path& cwd, const fs::path& err, const fs::path& out,
                  const std::string& step) {
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (!cwd.empty()) posix_spawn_file_actions_addchdir_np(&fa, cwd.c_str());
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 1, out.empty() ? "/dev/null" : out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> env_text;
  const std::size_t plan_len = std::strlen(kPlanParentVariable);
  for (char** e = environ; *e; ++e)
    if (!(std::strncmp(*e, kPlanParentVariable, plan_len) == 0 && (*e)[plan_len] == '=') && !is_launcher_variable(*e))
      env_text.emplace_back(*e);
  env_text.push_back(std::string(kPlanParentVariable) + "=" + std::to_string(getpid()));
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = 0;
  const int rc = self ? posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, cargv.data(), envp.data())
                      : posix_spawnp(&pid, argv[0].c_str(), &fa, nullptr, cargv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw Error("step " + step + ": cannot start " + argv[0] + ": " + std::strerror(rc));
  return pid;
}

// A child that is running, here (key = its pid) or on another rank (key < 0): its step, its
// start, its capture files.
struct Running {
  std::size_t step;
  Clock::time_point start;
  fs::path err, out_tmp;
  std::string hash;
  std::vector<std::string> params;
  int rank = 0;
};

// The executable's own bytes: a rebuilt qsphere reruns everything, whatever its version string,
// and every rank must run the same bytes.
std::string executable_fingerprint() {
  Fnv f;
  f.add(read_text("/proc/self/exe"));
  return f.hex();
}

class Runner {
 public:
  Runner(const StudyPlan& plan, const RunnerOptions& o) : plan_(plan), o_(o), in_flight_(std::size_t(rank_count()), 0) {
    fs::create_directories(o_.out / ".steps");
    self_ = executable_fingerprint();
  }

  void run() {
    // SIGINT or SIGTERM stops the run: the running steps are stopped too (Interrupted, exit 130).
    const StopOnSignal stop;
    stop_ = &stop.flag();
    const auto& steps = plan_.steps();
    const auto deps = plan_.dependencies();
    enum class State { waiting, running, done };
    std::vector<State> state(steps.size(), State::waiting);
    std::size_t finished = 0;
    try {
      while (finished < steps.size()) {
        // Start the ready steps, in plan order, while a slot is free; skip the unchanged ones.
        bool started = false;
        int rank = free_rank();  // changes only when a child starts
        for (std::size_t i = 0; i < steps.size() && rank >= 0; ++i) {
          if (stop_->load()) throw Interrupted("interrupted: the running steps were stopped");
          if (state[i] != State::waiting) continue;
          if (!std::all_of(deps[i].begin(), deps[i].end(), [&](std::size_t d) { return state[d] == State::done; })) continue;
          if (begin(i, rank)) {
            state[i] = State::running;
            rank = free_rank();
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
  // The rank that takes the next child: the one with the fewest running, the highest on a tie
  // (rank 0 also runs the in-process steps and this loop); -1 when every slot is taken.
  int free_rank() const {
    int best = -1;
    for (int r = int(in_flight_.size()) - 1; r >= 0; --r)
      if (in_flight_[std::size_t(r)] < std::max(1, o_.jobs) && (best < 0 || in_flight_[std::size_t(r)] < in_flight_[std::size_t(best)]))
        best = r;
    return best;
  }

  // Prepares step i: a fingerprint match finishes it (false); otherwise in-process work runs now
  // (false) and a child is started on `rank` (true: it is running).
  bool begin(std::size_t i, int rank) {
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
        fresh = parse_json(read_text(manifest.string())).value("hash", "") == hash;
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
      finish(s, hash, params, t0, -1);
      return false;
    }
    spawn(i, std::vector<std::string>(params.begin() + 1, params.end()), hash, params, t0, rank);
    return true;
  }

  fs::path manifest_of(const PlanStep& s) const { return o_.out / ".steps" / (s.name + ".json"); }

  // Records step s as done; `rank` ran its child (-1: in-process work, here).
  void finish(const PlanStep& s, const std::string& hash, const std::vector<std::string>& params, Clock::time_point t0, int rank) {
    const double sec = std::chrono::duration<double>(Clock::now() - t0).count();
    nlohmann::json m{{"hash", hash}, {"params", params}, {"seconds", sec}};
    if (rank_count() > 1 && rank >= 0) m["rank"] = rank;
    write_file_atomic(manifest_of(s).string(), json_text(m, 2) + "\n");
    if (rank_count() > 1 && rank >= 0)
      std::fprintf(stderr, "%-30s done in %6.2f s (rank %d)\n", s.name.c_str(), sec, rank);
    else
      std::fprintf(stderr, "%-30s done in %6.2f s\n", s.name.c_str(), sec);
  }

  void spawn(std::size_t i, const std::vector<std::string>& args, const std::string& hash,
             const std::vector<std::string>& params, Clock::time_point t0, int rank) {
    const PlanStep& s = plan_.steps()[i];
    Running r{i, t0, o_.out / ".steps" / (s.name + ".stderr"), o_.out / ".steps" / (s.name + ".stdout.tmp"), hash, params, rank};
    const fs::path out = s.stdout_to.empty() ? fs::path() : r.out_tmp;
    long key = 0;
    if (rank == 0) {
      key = start_child(child_argv(s.program, args, o_.threads, o_.jobs), s.program.empty(), {}, r.err, out, s.name);
    } else {
      // Paths as rank 0 sees them, from rank 0's directory: the other ranks share its file system.
      key = -(++remote_tasks_);
      // With rank 0's executable fingerprint: a rank that runs other bytes refuses before starting.
      const nlohmann::json task{{"key", key},
                                {"step", s.name},
                                {"program", s.program},
                                {"exe", self_},
                                {"args", args},
                                {"jobs", o_.jobs},
                                {"cwd", fs::current_path().string()},
                                {"err", fs::absolute(r.err).string()},
                                {"out", out.empty() ? "" : fs::absolute(out).string()}};
      send_to_rank(rank, kTask, json_text(task));
    }
    ++in_flight_[std::size_t(rank)];
    running_.emplace(key, std::move(r));
  }

  // Waits (up to a minute) until every file another rank's step wrote is visible here: a network
  // file system may cache "no such file" for a while, and a directory that is not shared at
  // all must fail with a reason, not as a missing input of the next step.
  static void await_visible(const std::vector<fs::path>& files, const std::string& step) {
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    for (const auto& f : files) {
      std::error_code ec;
      while (!fs::exists(f, ec)) {
        if (Clock::now() > deadline)
          throw Error("step " + step + " finished, but rank 0 cannot see its output " + f.string() +
                      " after 60 s: the study directory must be on a file system every rank shares");
        for (auto it = fs::directory_iterator(f.parent_path(), ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
        }  // reading the directory revalidates a network file system's cached entries
        usleep(50000);
      }
    }
  }

  // Forgets a child stopped by an interrupt or a failure elsewhere: no manifest, no capture files.
  void drop(long key) {
    const auto it = running_.find(key);
    if (it == running_.end()) return;
    std::error_code ec;
    fs::remove(it->second.err, ec);
    fs::remove(it->second.out_tmp, ec);
    --in_flight_[std::size_t(it->second.rank)];
    running_.erase(it);
  }

  // Waits for any running child, here or on another rank; finishes its step and returns its
  // index, or throws when it failed.
  std::size_t wait_one() {
    int status = 0;
    for (;;) {
      if (rank_count() == 1) {
        // One process: block in waitpid (SIGINT or SIGTERM interrupts it, EINTR). Under MPI the
        // runner polls instead: the signal may be delivered to one of MPI's own threads.
        const pid_t pid = waitpid(-1, &status, 0);
        if (stop_->load()) {
          if (pid > 0) drop(pid);  // ended just now
          throw Interrupted("interrupted: the running steps were stopped");
        }
        if (pid > 0 && running_.count(pid)) return complete(pid, status, "");
        if (pid < 0 && errno != EINTR) throw Error(std::string("study runner: waitpid: ") + std::strerror(errno));
        continue;
      }
      // Several ranks: poll this process's children and the other ranks' messages (a step runs
      // for seconds; 2 ms costs nothing).
      const pid_t pid = waitpid(-1, &status, WNOHANG);
      if (pid > 0 && running_.count(pid)) {
        if (stop_->load()) drop(pid);
        else return complete(pid, status, "");
      }
      if (stop_->load()) throw Interrupted("interrupted: the running steps were stopped");
      if (const auto m = poll_rank_message()) {
        if (m->tag != kResult) throw std::logic_error("study runner: unexpected message " + std::to_string(m->tag));
        const auto j = parse_json(m->bytes);
        return complete(j.at("key").get<long>(), j.at("status").get<int>(), j.at("error").get<std::string>());
      }
      usleep(2000);
    }
  }

  // The end of child `key` with wait status `status` (or `error`: it could not start).
  std::size_t complete(long key, int status, const std::string& error) {
    const Running r = running_.at(key);
    running_.erase(key);
    --in_flight_[std::size_t(r.rank)];
    const PlanStep& s = plan_.steps()[r.step];
    const std::string where = rank_count() > 1 ? " on rank " + std::to_string(r.rank) : "";
    if (!error.empty()) throw Error(error + where);
    if (r.rank > 0) {
      // What the child wrote (its stderr capture always; on success its outputs, and its stdout's
      // capture, from which stdout_to is written here).
      std::vector<fs::path> files{r.err};
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        for (const auto& o : s.outputs)
          if (o != s.stdout_to) files.push_back(o);
        if (!s.stdout_to.empty()) files.push_back(r.out_tmp);
      }
      await_visible(files, s.name + where);
    }
    const std::string msg = fs::exists(r.err) ? read_text(r.err.string()) : "";
    fs::remove(r.err);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      fs::remove(r.out_tmp);
      std::fprintf(stderr, "%s", msg.c_str());
      if (WIFSIGNALED(status))
        throw StepError("step " + s.name + where + " killed by signal " + std::to_string(WTERMSIG(status)), 1);
      throw StepError("step " + s.name + where + " failed (exit " + std::to_string(WEXITSTATUS(status)) + ")", WEXITSTATUS(status));
    }
    if (!s.stdout_to.empty()) {  // through write_file_atomic: synced before the manifest says done
      write_file_atomic(s.stdout_to.string(), read_text(r.out_tmp.string()));
      fs::remove(r.out_tmp);
    }
    finish(s, r.hash, r.params, r.start, r.rank);
    return r.step;
  }

  // After a failure: the other children are stopped and reaped, here and (kCancel) on the other
  // ranks, which answer once theirs are; none of them leaves a manifest.
  void stop_all() {
    for (const auto& [key, r] : running_)
      if (key > 0) ::kill(pid_t(key), SIGTERM);
    std::vector<int> asked;
    for (std::size_t rank = 1; rank < in_flight_.size(); ++rank)
      if (in_flight_[rank] > 0) {
        send_to_rank(int(rank), kCancel, "{}");
        asked.push_back(int(rank));
      }
    std::vector<long> keys;
    for (const auto& [key, r] : running_) keys.push_back(key);
    for (long key : keys) {
      if (key > 0) {
        int status = 0;
        while (waitpid(pid_t(key), &status, 0) < 0 && errno == EINTR) {
        }
      }
      drop(key);
    }
    // Their answers, a bounded wait: a rank that does not answer is stopped by MPI_Abort anyway.
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    while (!asked.empty() && Clock::now() < deadline) {
      if (const auto m = poll_rank_message()) {
        if (m->tag == kCancelled) asked.erase(std::remove(asked.begin(), asked.end(), m->from), asked.end());
      } else {
        usleep(2000);
      }
    }
  }

  const StudyPlan& plan_;
  RunnerOptions o_;
  const std::atomic<bool>* stop_ = nullptr;
  std::string self_;
  std::vector<int> in_flight_;  // children running per rank
  long remote_tasks_ = 0;
  std::map<long, Running> running_;
};

}  // namespace

int serve_plan_steps(int threads) {
  const StopOnSignal stop;
  const std::string exe =
      executable_fingerprint();  // must be rank 0's: its bytes are in every fingerprint
  struct Task {
    long key;
    fs::path err, out;
  };
  std::map<pid_t, Task> running;
  auto stop_children = [&] {
    for (const auto& [pid, t] : running) ::kill(pid, SIGTERM);
    for (const auto& [pid, t] : running) {
      int status = 0;
      while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      std::error_code ec;
      fs::remove(t.err, ec);
      if (!t.out.empty()) fs::remove(t.out, ec);
    }
    running.clear();
  };
  for (;;) {
    if (stop.flag().load()) {
      stop_children();
      return 130;
    }
    int status = 0;
    for (pid_t pid; (pid = waitpid(-1, &status, WNOHANG)) > 0;)
      if (const auto it = running.find(pid); it != running.end()) {
        send_to_rank(
            0, kResult,
            json_text(nlohmann::json{{"key", it->second.key}, {"status", status}, {"error", ""}}));
        running.erase(it);
      }
    const auto m = poll_rank_message();
    if (!m) {
      usleep(2000);
      continue;
    }
    if (m->tag == kStop) {
      stop_children();
      return 0;
    }
    if (m->tag == kCancel) {
      stop_children();
      send_to_rank(0, kCancelled, "{}");
      continue;
    }
    if (m->tag != kTask) throw std::logic_error("plan server: unexpected message " + std::to_string(m->tag));
    const auto j = parse_json(m->bytes);
    const long key = j.at("key");
    const std::string program = j.at("program");
    const fs::path err = j.at("err").get<std::string>(), out = j.at("out").get<std::string>();
    try {
      if (j.at("exe").get<std::string>() != exe)
        throw Error("step " + j.at("step").get<std::string>() +
                    ": the qsphere executable differs from rank 0's (" + exe + " against " +
                    j.at("exe").get<std::string>() + "; install the same build on every node)");
      // This rank's threads (--threads, else its cores), divided among rank 0's jobs per rank.
      const auto argv = child_argv(program, j.at("args").get<std::vector<std::string>>(), threads, j.at("jobs").get<int>());
      const pid_t pid = start_child(argv, program.empty(), j.at("cwd").get<std::string>(), err, out, j.at("step"));
      running.emplace(pid, Task{key, err, out});
    } catch (const std::exception& e) {
      send_to_rank(0, kResult,
                   json_text(nlohmann::json{{"key", key}, {"status", 0}, {"error", e.what()}}));
    }
  }
}

void release_plan_servers() {
  for (int r = 1; r < rank_count(); ++r) send_to_rank(r, kStop, "{}");
}

void run_plan(const StudyPlan& plan, const RunnerOptions& options) { Runner(plan, options).run(); }

}  // namespace qsphere::cli
