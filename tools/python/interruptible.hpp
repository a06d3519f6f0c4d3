// Heavy work of the Python module off the Python thread, interruptible by Ctrl-C, with progress.
// Thread-safety: run_interruptible is called with the GIL held; it releases it while `work` runs
// on a thread of its own, inside a TBB arena.
#pragma once

#include <pybind11/pybind11.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>

#include "geometry/base/error.hpp"

namespace qsphere::python {

namespace py = pybind11;

// Heavy work off the Python thread: `work` runs on a thread of its own inside a TBB arena of
// `threads`, while this thread waits with the GIL released, waking every 50 ms to run Python's
// signal handlers (Ctrl-C) and the progress callable. A KeyboardInterrupt, or an exception the
// progress callable raises, sets `stop`; work that checks it ends early (the others run to their
// bounded end), then the Python exception is raised here, a KeyboardInterrupt carrying
// `completed_fraction` (the fraction of the work done when it stopped; 1.0: it had finished).
// Library exceptions are re-raised.

struct Control {
  std::atomic<bool> stop{false};
  std::atomic<double> fraction{0};
  /// Set by work that returns a result although stop ended it early (the optimiser's best so far).
  std::atomic<bool> stopped_early{false};
  /// Throws qsphere::Interrupted once stop is set (for work that can stop between chunks).
  void check() const {
    if (stop.load(std::memory_order_relaxed)) throw Interrupted("interrupted");
  }
};

inline int arena_threads(int threads) {
  if (threads < 0) throw InputError("threads", std::to_string(threads), "must be >= 0 (0: all cores)");
  return threads > 0 ? threads : tbb::task_arena::automatic;
}

// `keep`, when given, sees a result the work returned although Ctrl-C stopped it (a stopped
// optimisation's best particle), with the KeyboardInterrupt about to be raised, to attach it.
template <class F, class K = std::nullptr_t>
auto run_interruptible(int threads, Control& control, const py::object& progress, F&& work, K keep = nullptr) {
  using R = decltype(work());
  const int concurrency = arena_threads(threads);
  std::optional<R> result;
  std::exception_ptr error;
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  std::optional<py::error_already_set> python_error;
  {
    std::thread worker([&] {
      try {
        tbb::task_arena arena(concurrency);
        arena.execute([&] { result.emplace(work()); });
      } catch (...) {
        error = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> l(m);
        done = true;
      }
      cv.notify_all();
    });
    // The worker is joined on every path out (it holds references to this frame).
    const auto wait_for_worker = [&] {
      py::gil_scoped_release nogil;
      worker.join();
    };
    try {
      for (;;) {
        {
          py::gil_scoped_release nogil;
          std::unique_lock<std::mutex> l(m);
          if (cv.wait_for(l, std::chrono::milliseconds(50), [&] { return done; })) break;
        }
        if (python_error) continue;  // stopping: wait for the worker (a second Ctrl-C is ignored)
        if (PyErr_CheckSignals() != 0) {
          python_error.emplace();
          control.stop = true;
        } else if (!progress.is_none()) {
          try {
            progress(control.fraction.load());
          } catch (py::error_already_set& e) {
            python_error.emplace(std::move(e));
            control.stop = true;
          }
        }
      }
    } catch (...) {
      control.stop = true;
      wait_for_worker();
      throw;
    }
    wait_for_worker();
  }
  if (python_error) {
    if constexpr (!std::is_same_v<K, std::nullptr_t>)
      if (result) keep(*result, *python_error);
    // How far the work got: 1.0 when it had finished, else the fraction done when it stopped.
    if (python_error->matches(PyExc_KeyboardInterrupt))
      python_error->value().attr("completed_fraction") = error || control.stopped_early ? control.fraction.load() : 1.0;
    throw std::move(*python_error);
  }
  if (error) std::rethrow_exception(error);
  if (!progress.is_none()) progress(1.0);
  return std::move(*result);
}

}  // namespace qsphere::python
