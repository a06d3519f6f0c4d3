// Atomic output, input reading, CSV tables, the progress bar and the stop-on-signal bridge for
// the qsphere command. Thread-safety: see the header.
#include "tools/cli_support.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include "geometry/base/error.hpp"

namespace qsphere::cli {


void write_stdout(const std::string& content) {
  if (std::fwrite(content.data(), 1, content.size(), stdout) != content.size() ||
      std::fflush(stdout) != 0 || std::ferror(stdout))
    throw InputError("<stdout>", "", std::string("write failed: ") + std::strerror(errno));
}

void write_result(const std::string& content, const std::string& output) {
  if (output.empty()) write_stdout(content);
  else write_file_atomic(output, content);
}


namespace {
std::atomic<bool> g_stop_requested{false};
struct sigaction g_previous[2];
extern "C" void on_stop_signal(int) { g_stop_requested.store(true); }
}  // namespace

StopOnSignal::StopOnSignal() {
  g_stop_requested.store(false);
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking wait (waitpid) returns EINTR and sees the flag
  ::sigaction(SIGINT, &sa, &g_previous[0]);
  ::sigaction(SIGTERM, &sa, &g_previous[1]);
}

StopOnSignal::~StopOnSignal() {
  ::sigaction(SIGINT, &g_previous[0], nullptr);
  ::sigaction(SIGTERM, &g_previous[1], nullptr);
}

const std::atomic<bool>& StopOnSignal::flag() const { return g_stop_requested; }

Progress::Progress(std::string label, const GlobalOptions& g, std::string unit)
    : label_(std::move(label)), unit_(std::move(unit)), start_(std::chrono::steady_clock::now()) {
  if (g.quiet) return;
  tty_ = ::isatty(STDERR_FILENO);
  log_ = !tty_;
  if (const char* e = std::getenv("QSPHERE_PROGRESS_SECONDS")) {
    char* end = nullptr;
    const double v = std::strtod(e, &end);
    if (end != e && *end == '\0' && v >= 0 && std::isfinite(v)) interval_ = v;
  }
}

Progress::~Progress() {
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (tty_ && last_permille_ >= 0) std::fprintf(stderr, "\n");
  // In a log, where the work stopped short of its end (an interrupt, an error).
  if (log_ && logged_ && done_ < total_) std::fprintf(stderr, "%s: %s, stopped\n", label_.c_str(), line(secs).c_str());
}

// "45.2 % (452000/1000000 impacts, 37k impacts/s), 12.3 s, ~15 s left[, figure]": the state,
// without the label.
std::string Progress::line(double secs) const {
  const double f = total_ ? double(done_) / double(total_) : 0.0;
  char buf[256];
  int n = std::snprintf(buf, sizeof buf, "%5.1f%%", 100 * f);
  if (!unit_.empty())
    n += std::snprintf(buf + n, sizeof buf - std::size_t(n), " (%llu/%llu %s, %.0f %s/s)", (unsigned long long)done_,
                       (unsigned long long)total_, unit_.c_str(), secs > 0 ? double(done_) / secs : 0.0, unit_.c_str());
  n += std::snprintf(buf + n, sizeof buf - std::size_t(n), " %6.1f s", secs);
  if (f > 0.01 && f < 1) std::snprintf(buf + n, sizeof buf - std::size_t(n), ", ~%.0f s left", secs * (1 - f) / f);
  return buf + (figure_.empty() ? "" : ", " + figure_);
}

void Progress::update(std::uint64_t done, std::uint64_t total) {
  if ((!tty_ && !log_) || total == 0) return;
  done_ = done, total_ = total;
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (log_) {
    // The first line after 2 s (or the interval, if shorter: a run that long says it is alive),
    // then every interval, and the end once where a line was written before (a short run stays
    // quiet).
    const double due = logged_ ? last_log_ + interval_ : std::min(2.0, interval_);
    if (!done_final_ && (secs >= due || (done == total && logged_))) {
      done_final_ = done == total;
      last_log_ = secs;
      logged_ = true;
      std::fprintf(stderr, "%s: %s\n", label_.c_str(), line(secs).c_str());
      std::fflush(stderr);
    }
    return;
  }
  const int permille = static_cast<int>(1000.0 * double(done) / double(total));
  if (permille == last_permille_) return;
  last_permille_ = permille;
  constexpr int width = 30;
  const int fill = permille * width / 1000;
  std::fprintf(stderr, "\r\033[K%s [%.*s%*s] %s", label_.c_str(), fill, "##############################", width - fill, "",
               line(secs).c_str());
  std::fflush(stderr);
}


}  // namespace qsphere::cli
