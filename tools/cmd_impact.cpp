// `qsphere impact`: an impact ensemble from a TOML scene, written as DIR/impacts.csv and
// DIR/summary.json. Under MPI each rank runs its block of the orientations and rank 0 gathers
// and writes. SI units. Thread-safety: single-threaded driver over the parallel ensemble.
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <span>
#include <type_traits>

#include "dem/ensemble.hpp"
#include "dem/impact_summary.hpp"
#include "dem/impact_table.hpp"
#include "dem/scene.hpp"
#include "dem/time_step.hpp"
#include "geometry/base/counter_rng.hpp"
#include "geometry/base/error.hpp"
#include "geometry/base/version.hpp"
#include "tools/cmd_impact.hpp"
#include "tools/study/mpi_ranks.hpp"
#include "tools/study/scene_impact.hpp"
#include "geometry/base/json_text.hpp"

namespace qsphere::cli {

namespace {

// Impact results as bytes for the gather at rank 0, field by field (every rank runs this binary,
// so the representation is the same; bit-exact doubles keep the output byte-identical). The
// fields are listed once, in `each_field`. A new field that the size check misses (one fitting
// into padding) shows up in the test comparing 2 ranks with one process, if it is written out.
static_assert(sizeof(dem::ImpactResult) == 152,
              "ImpactResult changed: list the new field in each_field");
template <class R, class F>
void each_field(R& r, F&& f) {
  f(r.contacts_max), f(r.contacts_distinct), f(r.contact_phases);
  f(r.f_max), f(r.t_contact), f(r.t_in_contact);
  for (int k = 0; k < 3; ++k) f(r.v[k]), f(r.w[k]);
  f(r.restitution), f(r.rotational_energy_fraction), f(r.energy_error), f(r.steps);
  f(r.complete), f(r.first_subsphere), f(r.f_max_single), f(r.t_contact_single);
  f(r.multi_contact_predicted);
}
std::string pack(std::span<const dem::ImpactResult> rs) {
  std::string b;
  for (const auto& r : rs)
    each_field(r, [&](const auto& v) {
      static_assert(std::is_arithmetic_v<std::remove_cvref_t<decltype(v)>>);
      b.append(reinterpret_cast<const char*>(&v), sizeof v);
    });
  return b;
}
void unpack(const std::string& b, std::vector<dem::ImpactResult>& out) {
  for (std::size_t at = 0; at < b.size();) {
    dem::ImpactResult r;
    each_field(r, [&](auto& v) {
      if (at + sizeof v > b.size()) throw std::logic_error("impact: a gathered block is truncated");
      std::memcpy(&v, b.data() + at, sizeof v);
      at += sizeof v;
    });
    out.push_back(r);
  }
}

}  // namespace

void add_impact(CLI::App& app, const GlobalOptions& g, Action& action) {
  auto* cmd = app.add_subcommand("impact", "an ensemble of wall impacts of a particle, from a TOML scene");
  cmd->footer(
      "Writes DIR/impacts.csv (one row per impact) and DIR/summary.json (means, standard\n"
      "deviations, 95 % confidence intervals of the means, histograms, the scene, seed, version;\n"
      "its \"run\" block holds the wall time, ranks and threads per rank). World frame: wall z = 0, normal +z;\n"
      "quaternions (qw,qx,qy,qz) map body to world; the particle touches the wall at t = 0 moving\n"
      "at (0, 0, -v0) without spin. SI units. The same seed gives byte-identical impacts.csv at any\n"
      "--threads and on any number of MPI ranks (mpirun -np P: each rank its block of the\n"
      "orientations with its threads; rank 0 writes). Each row also holds the single-contact prediction made from the shape before the\n"
      "impact is simulated (first_subsphere, f_max_single, t_contact_single, multi_contact_predicted;\n"
      "elastic, frictionless), and summary.json's \"prediction\" block compares it with the\n"
      "simulation. Scene format: data/scenes/paper.toml and docs/commands.md; the time-step guard and unit\n"
      "checks: docs/physics.md.");
  struct Args {
    std::string scene, particle, out;
    std::uint64_t count = 0, seed = 0;
    bool seed_given = false;
    std::string orientation, mass, rotation;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("scene", a->scene, "scene file (TOML)")->required();
  cmd->add_option("--particle", a->particle, "particle file (overrides the scene's particle.file)");
  cmd->add_option("--impacts", a->count, "number of impacts (overrides impacts.count)")->check(in_range(std::uint64_t(1), std::uint64_t(100'000'000)));
  former_name(cmd, "--count", "--impacts", a->count)->check(in_range(std::uint64_t(1), std::uint64_t(100'000'000)));
  auto* seed_opt = cmd->add_option("--seed", a->seed, "orientation seed (overrides impacts.seed)");
  cmd->add_option("--orientation", a->orientation, "uniform | paper-angles (overrides impacts.orientation)")
      ->check(CLI::IsMember({"uniform", "paper-angles"}));
  cmd->add_option("--mass", a->mass, "enveloping-sphere | solid | shape (a fitted particle's carried shape; overrides particle.mass)")
      ->check(CLI::IsMember({"enveloping-sphere", "solid", "shape"}));
  cmd->add_option("--rotation", a->rotation, "none | isotropic | full (overrides effects.rotation)")
      ->check(CLI::IsMember({"none", "isotropic", "full"}));
  cmd->add_option("-o,--output", a->out, "output directory")->required();
  cmd->callback([a, seed_opt, &g, &action] {
    a->seed_given = seed_opt->count() > 0;
    action = [a, &g] {
      dem::Scene s = dem::load_scene(a->scene);
      // Values in implausible units first: they may be why the step is refused below.
      if (this_rank() == 0)
        for (const std::string& w : s.warnings) std::fprintf(stderr, "qsphere: warning: %s: %s\n", s.source.c_str(), w.c_str());
      dem::apply_overrides(s, {a->orientation, a->mass, a->rotation});
      const dem::ImpactOptions o = optimize::scene_impact_options(s, a->particle);
      const std::string particle = a->particle.empty() ? s.particle_file : a->particle;
      dem::ImpactEngine engine = dem::make_engine(s, o, particle);
      if (const std::string w = dem::step_warning(s, o, engine); this_rank() == 0 && !w.empty())
        std::fprintf(stderr, "qsphere: warning: %s: %s\n", s.source.c_str(), w.c_str());
      if (a->seed_given && !s.orientation_file.empty())
        throw InputError("--seed", "", "not used: the scene reads its orientations from " + s.orientation_file);
      const std::uint64_t seed = a->seed_given ? a->seed : s.seed;
      const std::uint64_t count = a->count ? a->count : (s.orientation_file.empty() ? s.count : 0);
      const auto q = dem::impact_orientations(s, count, seed);
      if (std::filesystem::exists(a->out) && !std::filesystem::is_directory(a->out))
        throw InputError(a->out, "", "exists and is not a directory");  // this much before the run
      // Ctrl-C stops between chunks of impacts, says how far it got and writes nothing.
      const StopOnSignal stop;
      Progress bar("impact", g, "impacts");
      const auto t0 = std::chrono::steady_clock::now();
      // This rank's block of the orientations (all of them for one rank); orientation i's impact
      // depends on i alone, so the gathered blocks are the single process's results.
      const int ranks = rank_count(), rank = this_rank();
      const std::size_t lo = q.size() * std::size_t(rank) / std::size_t(ranks), hi = q.size() * std::size_t(rank + 1) / std::size_t(ranks);
      auto r = dem::run_ensemble(engine, std::span(q).subspan(lo, hi - lo),
                                 [&](std::size_t done, std::size_t total) {
                                   bar.update(done, total);
                                   if (stop.flag())
                                     throw Interrupted("impact: interrupted after " + std::to_string(done) + " of " + std::to_string(total) +
                                                       " impacts; nothing written");
                                 });
      if (ranks > 1) {
        // Rank 0's block is the first: the others' follow in rank order, unpacked as they come.
        if (rank == 0) r.reserve(q.size());
        gather_at_rank0(rank == 0 ? std::string() : pack(r), [&](int, std::string block) { unpack(block, r); });
        if (rank > 0) return 0;  // rank 0 writes
        if (r.size() != q.size()) throw std::logic_error("impact: the gathered blocks do not hold every impact");
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      nlohmann::json summary = dem::impact_summary(s, o, engine, particle, seed, r, kVersion);
      const auto threads = int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
      summary["run"] = {{"wall_time_s", wall}, {"ranks", ranks}, {"threads", threads},
                        {"impacts_per_s", double(r.size()) / wall}};
      write_files_atomic(a->out, {{"impacts.csv", dem::impacts_csv(q, r)}, {"summary.json", json_text(summary, 2) + "\n"}});
      const auto& st = summary["statistics"];
      std::fprintf(stderr, "impact: %zu impacts in %.2f s (%.0f /s, %d rank%s x %d thread%s); F_max %.4g ± %.2g N, T_c %.5g ± %.2g us, contacts %.3g\n",
                   r.size(), wall, double(r.size()) / wall, ranks, ranks > 1 ? "s" : "", threads, threads > 1 ? "s" : "",
                   st["f_max"]["mean"].get<double>(), st["f_max"]["ci95"].get<double>(),
                   1e6 * st["t_contact"]["mean"].get<double>(), 1e6 * st["t_contact"]["ci95"].get<double>(),
                   st["contacts_max"]["mean"].get<double>());
      // The energy balance is the integration's own error bar: say where it is beyond the flag.
      {
        double worst = 0;
        std::size_t worst_i = 0, flagged = 0;
        for (std::size_t i = 0; i < r.size(); ++i) {
          const double e = std::abs(r[i].energy_error);
          if (!(e <= dem::kEnergyErrorFlag)) ++flagged;  // NaN counts
          if (!(e <= worst)) worst = e, worst_i = i;
        }
        std::fprintf(stderr, "impact: worst |dE/E| %.2g (impact %zu)", worst, worst_i);
        if (flagged > 0)
          std::fprintf(stderr, "; warning: %zu of %zu impacts beyond %.0e, the step is too coarse for them (integrator.dt)\n", flagged,
                       r.size(), dem::kEnergyErrorFlag);
        else
          std::fprintf(stderr, ", every impact within %.0e\n", dem::kEnergyErrorFlag);
      }
      // Those statistics cover only the impacts that ended: say so where some did not (a particle
      // damped to near-sticking creeps off the wall for many contact times).
      if (const auto incomplete = summary["incomplete"].get<std::uint64_t>(); incomplete > 0)
        std::fprintf(
            stderr,
            "impact: %llu of %zu impacts reached the time limit (%.4g s) before the particle left; "
            "the "
            "statistics are over the %llu that ended (integrator.max_time raises the limit)\n",
            static_cast<unsigned long long>(incomplete), r.size(), engine.max_time(),
            static_cast<unsigned long long>(r.size() - incomplete));
      return 0;
    };
  });
}

}  // namespace qsphere::cli
