// Support shared by the qsphere subcommands: atomic file output, input reading, CSV tables by
// column name, the stderr progress bar, the signal-to-stop-flag bridge and global options.
// Thread-safety: Progress and StopOnSignal are used from one thread (StopOnSignal changes the
// process's signal dispositions); the rest are pure functions and immutable values.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "geometry/base/csv_table.hpp"
#include "geometry/base/files.hpp"
#include "geometry/base/histogram.hpp"

namespace qsphere::cli {

struct GlobalOptions {
  int threads = 0;  ///< 0: all cores
  bool quiet = false;
};

using qsphere::write_file_atomic;
using qsphere::write_files_atomic;
using qsphere::read_text;

/// Writes to stdout and flushes; throws InputError ("<stdout>") when the stream fails (disk
/// full, closed pipe), so a truncated output never exits 0.
void write_stdout(const std::string& content);

/// The printed result of a command: to `output` (atomically, write_file_atomic) when it is given,
/// else to stdout (write_stdout).
void write_result(const std::string& content, const std::string& output);

using qsphere::parse_csv;  // geometry/base/csv_table.hpp
using qsphere::CsvTable;

using qsphere::histogram_l1;  // geometry/base/histogram.hpp

/// While alive, SIGINT and SIGTERM set flag() instead of killing the process, so long work can
/// stop cleanly (the library polls the flag); the previous handlers come back on destruction.
/// Signals are process-wide, so this is the one place a static flag lives. One at a time.
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
  const std::atomic<bool>& flag() const;
};

/// Progress on stderr, silenced by --quiet: on a terminal a one-line bar with the elapsed and the
/// remaining time; otherwise (a log file, SLURM, `| tee`) a plain line after 2 s, then at most
/// every QSPHERE_PROGRESS_SECONDS seconds (default 10), and one when the work ends. `unit` (e.g.
/// "impacts") shows the counts and their rate; without it, only the fraction.
class Progress {
 public:
  Progress(std::string label, const GlobalOptions& g, std::string unit = "");
  ~Progress();
  void update(std::uint64_t done, std::uint64_t total);
  /// The current figure shown after the counts ("best 1.23 %"), from the next update on.
  void figure(std::string text) { figure_ = std::move(text); }

 private:
  std::string label_, unit_, figure_;
  bool tty_ = false, log_ = false;
  double interval_ = 10;
  int last_permille_ = -1;
  std::uint64_t done_ = 0, total_ = 0;
  double last_log_ = 0;
  bool logged_ = false, done_final_ = false;
  std::chrono::steady_clock::time_point start_;
  std::string line(double secs) const;
};

}  // namespace qsphere::cli
