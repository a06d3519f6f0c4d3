// `qsphere bench dem`: what the impact accuracy costs in time. For a scene, steps from 5e-6 s down
// to 1e-9 s plus `auto`: errors of f_max, t_contact (against dt = 1e-10 s) and energy, and the time
// per impact. SI units. Thread-safety: single-threaded driver over parallel ensembles.
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "dem/ensemble.hpp"
#include "dem/scene.hpp"
#include "dem/time_step.hpp"
#include "tools/study/data_dir.hpp"
#include "tools/cmd_bench_dem.hpp"
#include "tools/study/scene_impact.hpp"

namespace qsphere::cli {

void add_bench_dem(CLI::App& bench, const GlobalOptions& g, Action& action) {
  auto* cmd = bench.add_subcommand("dem", "impact accuracy (f_max, t_contact, energy) against time per impact, per dt");
  cmd->footer(
      "Errors are relative, per impact against the same orientation at dt = 1e-10 s, over\n"
      "--impacts orientations of the scene (mean and max); energy is |dE|/E of the run itself, with\n"
      "the scene's endpoint correction and (plain) without it.\n"
      "Time per impact is the wall time of --timing impacts divided by their number, on all threads.");
  struct Args {
    std::string scene = (data_dir() / "scenes/paper.toml").string(), particle, csv, output;
    std::uint64_t count = 100, timing = 10000;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("scene", a->scene, "scene file (TOML)")->capture_default_str();
  cmd->add_option("--particle", a->particle, "particle file (overrides the scene's)");
  cmd->add_option("--impacts", a->count, "impacts (orientations) compared with the converged run")->capture_default_str()->check(in_range(1, 100000));
  former_name(cmd, "--count", "--impacts", a->count)->check(in_range(1, 100000));
  cmd->add_option("--timing", a->timing, "impacts timed per step size")->capture_default_str()->check(in_range(1, 10000000));
  cmd->add_option("--csv", a->csv, "also write the table as CSV");
  cmd->add_option("-o,--output", a->output, "write the table to this file (atomically) instead of stdout");
  cmd->callback([a, &g, &action] {
    action = [a, &g] {
      const dem::Scene s = dem::load_scene(a->scene);
      dem::ImpactOptions base = optimize::scene_impact_options(s, a->particle);
      const auto q = dem::impact_orientations(s, s.orientation_file.empty() ? std::max(a->count, a->timing) : 0, s.seed);
      const std::vector<Eigen::Quaterniond> qc(q.begin(), q.begin() + std::min<std::size_t>(a->count, q.size()));
      const std::vector<Eigen::Quaterniond> qt(q.begin(), q.begin() + std::min<std::size_t>(a->timing, q.size()));
      Progress bar("bench dem", g);
      const std::vector<double> dts = {5e-6, 2e-6, 1e-6, 4e-7, 2e-7, 1e-7, 5e-8, 2e-8, 1e-8, 1e-9, 0.0};
      std::size_t done = 0;
      auto engine_at = [&](double dt, bool endpoint) {
        dem::ImpactOptions o = base;
        o.integrator.dt = dt;
        o.integrator.endpoint_correction = endpoint;
        o.integrator.max_time = 0;
        return dem::make_engine(s, o, "particle", /*guard_step=*/false);  // the sweep goes past the guard on purpose
      };
      const auto converged = dem::run_ensemble(engine_at(1e-10, base.integrator.endpoint_correction), qc);
      bar.update(++done, dts.size() + 1);
      std::ostringstream out, csv;
      out << "bench dem: " << a->scene << ", " << qc.size() << " orientations against dt = 1e-10 s, "
          << qt.size() << " impacts timed, " << tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)
          << " threads\n";
      char buf[256];
      // The guard's measure (time_step.hpp): steps per the shortest contact the particle can have.
      const double t_shortest = dem::contact_time_scale(base).t_contact;
      const dem::TimeStepBounds guard;
      out << "shortest contact the particle can have: " << t_shortest << " s (the time-step guard refuses below "
          << guard.refuse_below << " steps per contact and warns below " << guard.warn_below << "; with damping or friction "
          << guard.dissipative_refuse_below << " and " << guard.dissipative_warn_below << ")\n";
      std::snprintf(buf, sizeof buf, "%-10s %9s %10s %12s %12s %12s %12s %12s %12s %10s %12s\n", "dt", "/contact", "steps", "f_max mean",
                    "f_max max", "t_c mean", "t_c max", "|dE/E| max", "plain max", "us/impact", "impacts/s");
      out << buf;
      csv << "dt,steps_per_shortest_contact,steps_mean,f_max_err_mean,f_max_err_max,t_contact_err_mean,t_contact_err_max,energy_err_max,"
             "energy_err_max_plain,us_per_impact,impacts_per_s\n";
      for (double dt : dts) {
        const dem::ImpactEngine e = engine_at(dt, base.integrator.endpoint_correction);
        const auto r = dem::run_ensemble(e, qc);
        double fm = 0, fx = 0, tm = 0, tx = 0, ex = 0, ep = 0, steps = 0;
        for (const auto& x : dem::run_ensemble(engine_at(dt, false), qc)) ep = std::max(ep, std::abs(x.energy_error));
        for (std::size_t i = 0; i < r.size(); ++i) {
          const double ef = std::abs(r[i].f_max / converged[i].f_max - 1);
          const double et = std::abs(r[i].t_contact / converged[i].t_contact - 1);
          fm += ef / double(r.size());
          tm += et / double(r.size());
          fx = std::max(fx, ef);
          tx = std::max(tx, et);
          ex = std::max(ex, std::abs(r[i].energy_error));
          steps += double(r[i].steps) / double(r.size());
        }
        const auto t0 = std::chrono::steady_clock::now();
        const auto rt = dem::run_ensemble(e, qt);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double us = 1e6 * wall / double(rt.size());
        char label[32];
        if (dt > 0) std::snprintf(label, sizeof label, "%.0e", dt);
        else std::snprintf(label, sizeof label, "auto %.2g", e.dt());
        std::snprintf(buf, sizeof buf, "%-10s %9.1f %10.1f %12.2e %12.2e %12.2e %12.2e %12.2e %12.2e %10.2f %12.0f\n", label,
                      t_shortest / e.dt(), steps, fm,
                      fx, tm, tx, ex, ep, us, 1e6 / us);
        out << buf;
        std::snprintf(buf, sizeof buf, "%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", e.dt(), t_shortest / e.dt(), steps, fm, fx, tm, tx, ex, ep, us,
                      1e6 / us);
        csv << buf;
        bar.update(++done, dts.size() + 1);
      }
      if (!a->csv.empty()) write_file_atomic(a->csv, csv.str());
      write_result(out.str(), a->output);
      return 0;
    };
  });
}

}  // namespace qsphere::cli
