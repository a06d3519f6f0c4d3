// `qsphere impact`: an impact ensemble from a TOML scene, written as DIR/impacts.csv and
// DIR/summary.json. SI units. Thread-safety: single-threaded driver over the parallel ensemble.
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "dem/ensemble.hpp"
#include "dem/impact_table.hpp"
#include "dem/scene.hpp"
#include "geometry/counter_rng.hpp"
#include "geometry/error.hpp"
#include "geometry/version.hpp"
#include "tools/commands.hpp"
#include "tools/impact_setup.hpp"

namespace qsphere::cli {

namespace {

nlohmann::json material_json(const dem::Material& m) {
  if (m.rigid) return {{"rigid", true}};
  nlohmann::json j = {{"E", m.E}, {"nu", m.nu}};
  if (m.density > 0) j["density"] = m.density;
  return j;
}

nlohmann::json stat_json(const dem::Statistic& s) {
  return {{"mean", s.mean}, {"sd", s.sd}, {"ci95", s.ci95}, {"min", s.min}, {"max", s.max}, {"n", s.n}};
}

nlohmann::json impact_summary(const dem::Scene& s, const dem::ImpactOptions& o, const dem::ImpactEngine& engine,
                              const std::string& particle, std::uint64_t seed,
                              std::span<const dem::ImpactResult> all) {
  // Statistics over the impacts that ended (an incomplete one hit the time limit mid-flight:
  // its durations are not final); their number is reported.
  std::vector<dem::ImpactResult> r;
  for (const auto& x : all)
    if (x.complete) r.push_back(x);
  std::vector<double> col(r.size());
  auto column = [&](auto get) {
    for (std::size_t i = 0; i < r.size(); ++i) col[i] = double(get(r[i]));
    return dem::describe(col);
  };
  nlohmann::json stats;
  stats["contacts_max"] = stat_json(column([](const auto& x) { return x.contacts_max; }));
  stats["contacts_distinct"] = stat_json(column([](const auto& x) { return x.contacts_distinct; }));
  stats["contact_phases"] = stat_json(column([](const auto& x) { return x.contact_phases; }));
  stats["f_max"] = stat_json(column([](const auto& x) { return x.f_max; }));
  stats["t_contact"] = stat_json(column([](const auto& x) { return x.t_contact; }));
  stats["t_in_contact"] = stat_json(column([](const auto& x) { return x.t_in_contact; }));
  stats["restitution"] = stat_json(column([](const auto& x) { return x.restitution; }));
  stats["rotational_energy_fraction"] = stat_json(column([](const auto& x) { return x.rotational_energy_fraction; }));
  stats["abs_energy_error"] = stat_json(column([](const auto& x) { return std::abs(x.energy_error); }));
  stats["steps"] = stat_json(column([](const auto& x) { return x.steps; }));

  nlohmann::json hist;
  {
    int cmax = 0;
    for (const auto& x : r) cmax = std::max(cmax, x.contacts_max);
    std::vector<std::uint64_t> counts(cmax + 1, 0);
    for (const auto& x : r) counts[x.contacts_max]++;
    std::vector<int> values(cmax + 1);
    for (int i = 0; i <= cmax; ++i) values[i] = i;
    hist["contacts_max"] = {{"values", values}, {"counts", counts}};
  }
  auto hist_of = [&](auto get) {
    for (std::size_t i = 0; i < r.size(); ++i) col[i] = get(r[i]);
    const auto d = dem::describe(col);
    const auto h = dem::histogram(col, d.min, d.max, s.histogram_bins);
    return nlohmann::json{{"edges", h.edges}, {"counts", h.counts}};
  };
  hist["f_max"] = hist_of([](const auto& x) { return x.f_max; });
  hist["t_contact"] = hist_of([](const auto& x) { return x.t_contact; });
  const std::uint64_t incomplete = all.size() - r.size();

  // The single-contact prediction against the simulation, over the complete impacts: relative
  // errors where one subsphere touched at a time, and the multi-contact criterion's record.
  nlohmann::json prediction;
  {
    std::size_t single = 0, sequential = 0, predicted = 0, observed = 0, both = 0;
    double ef = 0, et = 0, f_single = 0, t_single = 0;
    for (const auto& x : r) {
      const bool multi = x.contacts_max >= 2;
      observed += multi;
      predicted += x.multi_contact_predicted;
      both += multi && x.multi_contact_predicted;
      f_single += x.f_max_single / double(r.size());
      t_single += x.t_contact_single / double(r.size());
      if (x.contacts_max != 1) continue;
      ++single;
      sequential += x.contacts_distinct > 1;  // one at a time, but more than one in turn
      ef = std::max(ef, std::abs(x.f_max_single / x.f_max - 1));
      et = std::max(et, std::abs(x.t_contact_single / x.t_contact - 1));
    }
    const double n = double(std::max<std::size_t>(1, r.size()));
    prediction = {{"model", "elastic frictionless Hertz impact through the first subsphere, effective mass of the rotation model"},
                  {"single_contact_fraction", double(single) / n},
                  {"single_contact_sequential", sequential},
                  {"f_max_rel_error_max", ef},
                  {"t_contact_rel_error_max", et},
                  {"predicted_multi_contact_fraction", double(predicted) / n},
                  {"observed_multi_contact_fraction", double(observed) / n},
                  {"multi_contact_predicted_and_observed", both},
                  {"multi_contact_predicted_only", predicted - both},
                  {"multi_contact_observed_only", observed - both},
                  {"f_max_single_mean", f_single},
                  {"t_contact_single_mean", t_single}};
  }

  const auto& e = s.effects;
  nlohmann::json effects = {{"normal", "hertz"}, {"damping", dem::name(e.damping)}, {"tangential", dem::name(e.tangential)},
                            {"rotation", dem::name(e.rotation)}, {"gravity", e.gravity ? nlohmann::json(std::vector<double>{e.g.x(), e.g.y(), e.g.z()}) : nlohmann::json(nullptr)}};
  if (e.damping == dem::Damping::viscoelastic) effects["restitution"] = e.restitution;
  if (e.tangential == dem::Tangential::coulomb) effects["friction"] = e.friction;
  const nlohmann::json scene = {
      {"file", s.source},
      {"particle", particle},
      {"scale_m", s.scale},
      {"mass_model", dem::name(s.mass_model)},
      {"mass_kg", o.mass.mass},
      {"inertia_kg_m2", std::vector<double>{o.mass.inertia(0, 0), o.mass.inertia(1, 1), o.mass.inertia(2, 2),
                                            o.mass.inertia(0, 1), o.mass.inertia(0, 2), o.mass.inertia(1, 2)}},
      {"particle_material", material_json(s.particle)},
      {"wall_material", material_json(s.wall)},
      {"v0", s.v0},
      {"orientation", s.orientation_file.empty() ? nlohmann::json(dem::name(s.orientation)) : nlohmann::json(s.orientation_file)},
      {"effects", effects},
      {"integrator", {{"scheme", "velocity-verlet"}, {"dt", engine.dt()}, {"dt_auto", s.integrator.dt == 0}, {"max_time", engine.max_time()}, {"endpoint_correction", s.integrator.endpoint_correction}}},
  };
  return {{"format", "qsphere-impacts/1"},
          {"version", kVersion},
          {"seed", seed},
          {"rng", kCounterRngName},
          {"count", all.size()},
          {"incomplete", incomplete},
          {"scene", scene},
          {"statistics", stats},
          {"histograms", hist},
          {"prediction", prediction}};
}

}  // namespace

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
      if (!a->orientation.empty()) {
        if (!s.orientation_file.empty()) throw InputError("--orientation", "", "the scene reads its orientations from a file");
        s.orientation = *dem::from_name<dem::OrientationSampling>(a->orientation);  // checked by CLI11
        s.override_by("impacts.orientation", "--orientation");
      }
      if (!a->mass.empty()) {
        if (s.mass_model == dem::MassModel::given) throw InputError("--mass", "", "the scene gives its own mass properties");
        s.mass_model = *dem::from_name<dem::MassModel>(a->mass);
        s.override_by("particle.mass", "--mass");
      }
      if (!a->rotation.empty()) {
        s.effects.rotation = *dem::from_name<dem::Rotation>(a->rotation);
        s.override_by("effects.rotation", "--rotation");
      }
      const dem::ImpactOptions o = scene_impact_options(s, a->particle);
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
      nlohmann::json summary = impact_summary(s, o, engine, particle, seed, r);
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
