// A study as a plan: every step declared first with the files it reads and writes, so that the
// dependencies follow from outputs → inputs; a runner executes the ready steps concurrently on k
// slots (each child with threads/k), skips a step whose fingerprint (its parameters, its inputs'
// contents and this executable's bytes) is unchanged and whose outputs exist, and keeps every
// output atomic. Under MPI every rank has k slots: rank 0 runs the plan and starts children
// there and, through the other ranks (serve_plan_steps), on their nodes. Units: none.
// Thread-safety: a plan is built and run from one thread; children run as processes.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace qsphere::cli {

/// One step. Exactly one of `command` (a child process) and `make` (in-process work) is set.
struct PlanStep {
  std::string name;                           ///< unique; names its manifest OUT/.steps/NAME.json
  std::vector<std::filesystem::path> inputs;  ///< files whose contents the outputs depend on
  std::vector<std::filesystem::path> outputs; ///< files it writes (all must exist to skip it)
  /// The child's arguments, called when the step becomes ready (its inputs exist then), so they
  /// may depend on earlier results: a qsphere subcommand line, or `program`'s arguments.
  std::function<std::vector<std::string>()> command;
  std::string program;                        ///< empty: this qsphere executable (given threads)
  std::filesystem::path stdout_to;            ///< the child's stdout goes here (atomically), if set
  /// In-process work: the contents of each output; `params` joins its fingerprint.
  std::function<std::map<std::filesystem::path, std::string>()> make;
  std::string params;
};

/// A step running `args` (a qsphere subcommand line, or `program`'s arguments).
PlanStep child_step(std::string name, std::vector<std::string> args, std::vector<std::filesystem::path> inputs,
                    std::vector<std::filesystem::path> outputs, std::filesystem::path stdout_to = {},
                    std::string program = {});
/// An in-process step: `make` returns each output's contents; `params` joins its fingerprint.
PlanStep local_step(std::string name, std::vector<std::filesystem::path> inputs, std::string params,
                    std::vector<std::filesystem::path> outputs,
                    std::function<std::map<std::filesystem::path, std::string>()> make);

class StudyPlan {
 public:
  /// Adds a step; throws std::logic_error for a repeated name or an output another step writes.
  void add(PlanStep step);
  const std::vector<PlanStep>& steps() const { return steps_; }
  /// For each step, the steps that write its inputs (indices into steps(), ascending). Throws
  /// std::logic_error when a step depends on a later one (the plan lists steps in an order that
  /// respects their dependencies, which also rules out cycles).
  std::vector<std::vector<std::size_t>> dependencies() const;

 private:
  std::vector<PlanStep> steps_;
};

/// The environment variable a runner sets in each child to its own process id.
inline constexpr const char* kPlanParentVariable = "QSPHERE_PLAN_PARENT";

/// Called first by a qsphere child of a runner: the kernel sends it SIGTERM when the runner dies
/// (Linux PR_SET_PDEATHSIG; a SIGKILLed runner included), and a child whose runner is already
/// gone returns false (the caller exits). True outside a plan. The variable is removed, so what
/// the step starts does not inherit it.
bool follow_plan_parent();

struct RunnerOptions {
  std::filesystem::path out;  ///< the study directory (manifests in OUT/.steps/)
  int threads = 0;            ///< threads for the whole run (0: all cores)
  int jobs = 1;               ///< steps run at once; each child gets max(1, threads / jobs)
};

/// Runs the plan: ready steps start in plan order while a slot is free (with several ranks, on the
/// rank with the fewest steps running, rank 0 last: it also runs the in-process steps; the
/// others start the children their messages ask for, with their own threads / jobs, in rank 0's
/// directory, which every rank must see: a shared file system). Prints one line per step
/// to stderr ("done in", "unchanged, skipped"). When a step fails, the running ones are stopped
/// (SIGTERM) and waited for, and the failure is rethrown: a StepError with the child's exit code
/// (1 when it was killed by a signal), or the in-process step's own error; a SIGINT or SIGTERM to
/// this process does the same with Interrupted. The failed and stopped steps leave no manifest,
/// so a rerun redoes exactly them.
void run_plan(const StudyPlan& plan, const RunnerOptions& options);

/// On a rank other than 0: starts the children rank 0's runner sends, reports how each ended,
/// until release_plan_servers(); returns 0 then (130 when stopped by SIGINT or SIGTERM: its
/// children are stopped first). `threads` as --threads (0: this rank's cores).
int serve_plan_steps(int threads);

/// On rank 0, after the command: tells every other rank's serve_plan_steps to return.
void release_plan_servers();

}  // namespace qsphere::cli
