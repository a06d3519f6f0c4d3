// `qsphere impact`: an impact ensemble from a TOML scene, written as DIR/impacts.csv and
// DIR/summary.json. SI units. Thread-safety: single-threaded driver over the parallel ensemble.
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "dem/ensemble.hpp"
#include "dem/impact_summary.hpp"
#include "dem/impact_table.hpp"
#include "dem/scene.hpp"
#include "geometry/counter_rng.hpp"
#include "geometry/error.hpp"
#include "geometry/version.hpp"
#include "tools/commands.hpp"
#include "optimize/scene_impact.hpp"

namespace qsphere::cli {

void add_impact(CLI::App& app, const GlobalOptions& g, Action& action) {
  auto* cmd = app.add_subcommand("impact", "an ensemble of wall impacts of a particle, from a TOML scene");
  cmd->footer(
      "Writes DIR/impacts.csv (one row per impact) and DIR/summary.json (means, standard\n"
      "deviations, 95 % confidence intervals of the means, histograms, the scene, seed, version;\n"
      "its \"run\" block holds the wall time and thread count). World frame: wall z = 0, normal +z;\n"
      "quaternions (qw,qx,qy,qz) map body to world; the particle touches the wall at t = 0 moving\n"
      "at (0, 0, -v0) without spin. SI units. The same seed gives byte-identical impacts.csv at any\n"
      "--threads. Each row also holds the single-contact prediction made from the shape before the\n"
      "impact is simulated (first_subsphere, f_max_single, t_contact_single, multi_contact_predicted;\n"
      "elastic, frictionless), and summary.json's \"prediction\" block compares it with the\n"
      "simulation. Scene format: data/scenes/paper.toml and the README.");
  struct Args {
    std::string scene, particle, out;
    std::uint64_t count = 0, seed = 0;
    bool seed_given = false;
    std::string orientation, mass, rotation;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("scene", a->scene, "scene file (TOML)")->required();
  cmd->add_option("--particle", a->particle, "particle file (overrides the scene's particle.file)");
  cmd->add_option("--count", a->count, "number of impacts (overrides impacts.count)")->check(in_range(std::uint64_t(1), std::uint64_t(100'000'000)));
  auto* seed_opt = cmd->add_option("--seed", a->seed, "orientation seed (overrides impacts.seed)");
  cmd->add_option("--orientation", a->orientation, "uniform | paper-angles (overrides impacts.orientation)")
      ->check(CLI::IsMember({"uniform", "paper-angles"}));
  cmd->add_option("--mass", a->mass, "enveloping-sphere | solid (overrides particle.mass)")
      ->check(CLI::IsMember({"enveloping-sphere", "solid"}));
  cmd->add_option("--rotation", a->rotation, "none | isotropic | full (overrides effects.rotation)")
      ->check(CLI::IsMember({"none", "isotropic", "full"}));
  cmd->add_option("-o,--output", a->out, "output directory")->required();
  cmd->callback([a, seed_opt, &g, &action] {
    a->seed_given = seed_opt->count() > 0;
    action = [a, &g] {
      dem::Scene s = dem::load_scene(a->scene);
      dem::apply_overrides(s, {a->orientation, a->mass, a->rotation});
      const dem::ImpactOptions o = optimize::scene_impact_options(s, a->particle);
      const std::string particle = a->particle.empty() ? s.particle_file : a->particle;
      dem::ImpactEngine engine = dem::make_engine(s, o, particle);
      if (a->seed_given && !s.orientation_file.empty())
        throw InputError("--seed", "", "not used: the scene reads its orientations from " + s.orientation_file);
      const std::uint64_t seed = a->seed_given ? a->seed : s.seed;
      const std::uint64_t count = a->count ? a->count : (s.orientation_file.empty() ? s.count : 0);
      const auto q = dem::impact_orientations(s, count, seed);
      if (std::filesystem::exists(a->out) && !std::filesystem::is_directory(a->out))
        throw InputError(a->out, "", "exists and is not a directory");  // this much before the run
      Progress bar("impact", g);
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = dem::run_ensemble(engine, q, [&](std::size_t done, std::size_t total) { bar.update(done, total); });
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      nlohmann::json summary = dem::impact_summary(s, o, engine, particle, seed, r, kVersion);
      const auto threads = int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
      summary["run"] = {{"wall_time_s", wall}, {"threads", threads},
                        {"impacts_per_s", double(r.size()) / wall}};
      write_files_atomic(a->out, {{"impacts.csv", dem::impacts_csv(q, r)}, {"summary.json", summary.dump(2) + "\n"}});
      const auto& st = summary["statistics"];
      std::fprintf(stderr, "impact: %zu impacts in %.2f s (%.0f /s, %d threads); F_max %.4g ± %.2g N, T_c %.5g ± %.2g us, contacts %.3g\n",
                   r.size(), wall, double(r.size()) / wall, threads,
                   st["f_max"]["mean"].get<double>(), st["f_max"]["ci95"].get<double>(),
                   1e6 * st["t_contact"]["mean"].get<double>(), 1e6 * st["t_contact"]["ci95"].get<double>(),
                   st["contacts_max"]["mean"].get<double>());
      return 0;
    };
  });
}

}  // namespace qsphere::cli
