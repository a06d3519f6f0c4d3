// `qsphere support`: where a wall meets the particle — its support-function owner regions, the
// support-depth and contact-radius distributions, and the single-contact impacts a scene predicts
// from them, exact (or sampled with --normals). Geometry /R, forces N, times s. Thread-safety:
// single-threaded CLI (the statistics run on TBB).
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dem/scene.hpp"
#include "dem/single_contact.hpp"
#include "geometry/counter_rng.hpp"
#include "geometry/error.hpp"
#include "geometry/particle_io.hpp"
#include "geometry/support.hpp"
#include "geometry/version.hpp"
#include "optimize/contact_statistics.hpp"
#include "tools/commands.hpp"
#include "tools/impact_setup.hpp"

namespace qsphere::cli {

namespace {

nlohmann::json histogram(const std::vector<double>& edges, const std::vector<double>& p) {
  return {{"edges", edges}, {"p", p}};
}

}  // namespace

void add_support(CLI::App& app, const GlobalOptions&, Action& action) {
  auto* cmd = app.add_subcommand("support", "where a wall meets the particle: support-function statistics and predicted single contacts");
  cmd->footer(
      "A wall touches the particle at its support point: for the body direction d facing the wall,\n"
      "h(d) = max_k (X_k.d + R_k), on the owner subsphere k. The owner regions tile the sphere of\n"
      "directions (only subspheres on the convex hull own one); their probabilities under the\n"
      "orientation measure (the scene's by default: uniform = solid angle, paper-angles = phi, psi\n"
      "uniform), the support depth R - h(d), the owner (contact) radius, and the single-contact\n"
      "impact each direction predicts for the scene: a Hertz impact through the owner with its\n"
      "stiffness 4/3 E* sqrt(R_k) and the body's effective mass at that contact,\n"
      "1/m_eff = 1/m + (r x d)^T I^-1 (r x d) for the scene's mass and rotation models (elastic,\n"
      "frictionless: damping and friction are not in the prediction). A second subsphere is\n"
      "predicted to touch when its support gap is within the reach of the first contact (its\n"
      "overlap and the turn it gives the body, to first order); that probability is sampled on the\n"
      "measure's lattice. --exact (default) integrates the owner regions exactly; --normals M\n"
      "samples M directions instead. Geometry /R, forces in N, times in s.");
  struct Args {
    std::string particle, scene, measure, output;
    std::uint64_t normals = 0, multi = 200000, seed = 0;
    bool random = false;
    int bins = 40;
    double tol = 1e-10;
    bool json = false, exact = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("particle", a->particle, "particle file (JSON)")->required();
  cmd->add_option("--scene", a->scene, "impact scene (TOML): materials, v0, mass and rotation models")->required();
  cmd->add_option("--measure", a->measure, "uniform | paper-angles (default: the scene's orientation sampling)")
      ->check(CLI::IsMember({"uniform", "paper-angles"}));
  auto* ex = cmd->add_flag("--exact", a->exact, "exact integrals over the owner regions (the default)");
  // The sampled statistics hold 20 bytes per direction (owner, support, depth): 10⁸ is 2 GB.
  auto* normals = cmd->add_option("--normals", a->normals, "sample this many directions of the measure's lattice instead (at most 1e8)")
                      ->check(in_range(std::uint64_t(1), std::uint64_t(100000000)))->excludes(ex);
  auto* random = cmd->add_flag("--random", a->random, "--normals: Monte Carlo directions from --seed instead of the lattice")
                     ->needs(normals);
  cmd->add_option("--seed", a->seed, "seed for --random")->capture_default_str()->needs(random);
  cmd->add_option("--bins", a->bins, "histogram bins")->capture_default_str()->check(in_range(1, 100000));
  cmd->add_option("--tol", a->tol, "error budget of the exact integrals")->capture_default_str()->check(at_least_zero(false))
      ->excludes(normals);
  cmd->add_option("--multi-contact-directions", a->multi, "lattice directions for the multi-contact probability (exact mode)")
      ->capture_default_str()->check(in_range(std::uint64_t(1), std::uint64_t(1000000000)))->excludes(normals);
  cmd->add_flag("--json", a->json, "JSON output (format qsphere-support/1)");
  cmd->add_option("-o,--output", a->output, "write to this file (atomically) instead of stdout");
  cmd->callback([a, &action] {
    action = [a] {
      const auto t0 = std::chrono::steady_clock::now();
      const dem::Scene scene = dem::load_scene(a->scene);
      const Particle p = normalised(read_particle(a->particle).particle);
      const dem::ImpactOptions engine = scene_impact_options(scene, p, a->particle);
      const bool paper = a->measure.empty() ? scene.orientation == dem::OrientationSampling::paper_angles : a->measure == "paper-angles";
      optimize::ContactStatisticsOptions o;
      o.measure = paper ? Measure::PaperAngles : Measure::SolidAngle;
      o.bins = a->bins;
      o.tol = a->tol;
      o.multi_contact_directions = a->multi;
      const bool sampled = a->normals > 0;
      SupportRegions regions;
      optimize::ContactStatistics c;
      if (sampled) {
        if (a->random) c = optimize::sampled_contact_statistics(p, engine, o, a->normals, a->seed);
        else c = optimize::sampled_contact_statistics(p, engine, o, a->normals);
      } else {
        regions = support_regions(p);
        c = optimize::contact_statistics(regions, engine, o);
      }
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const SupportStatistics& s = c.support;
      const dem::ContactBody body = dem::contact_body(engine);
      std::string text;
      if (a->json) {
        nlohmann::json owners = nlohmann::json::array();
        for (const auto& w : s.owners)
          owners.push_back({{"index", w.index}, {"radius", w.radius}, {"solid_angle", sampled && paper ? nlohmann::json() : nlohmann::json(w.solid_angle)},
                            {"probability", w.probability}});
        const auto& I = engine.mass.inertia;
        nlohmann::json j = {
            {"format", "qsphere-support/1"},
            {"version", kVersion},
            {"particle", a->particle},
            {"measure", paper ? "paper-angles" : "uniform"},
            {"method", sampled ? "sampled" : "exact"},
            {"hull_subspheres", s.owners.size()},
            {"owners", owners},
            {"support_depth",
             {{"mean", s.depth_mean}, {"median", s.depth_median}, {"min", s.depth_min}, {"max", s.depth_max},
              {"histogram", histogram(s.depth_edges, s.depth_p)}}},
            {"contact_radius", {{"mean", s.radius_mean}, {"histogram", histogram(c.radius_edges, c.radius_p)}}},
            {"predicted",
             {{"model", "elastic frictionless Hertz impact through the owner subsphere, effective mass of the rotation model"},
              {"f_max_mean", c.f_max_mean},
              {"f_max_std", c.f_max_std},
              {"t_contact_mean", c.t_contact_mean},
              {"t_contact_std", c.t_contact_std},
              {"f_max_histogram", {{"edges", c.f_max_edges}, {"p", c.f_max_p}, {"exact", c.f_max_histogram_exact}}},
              {"multi_contact_probability", c.multi_contact_probability},
              {"multi_contact_method", "first-order reach criterion on " + std::to_string(c.multi_contact_directions) +
                                           " directions of the measure's lattice"}}},
            {"scene",
             {{"file", a->scene},
              {"scale_m", scene.scale},
              {"mass_model", dem::name(scene.mass_model)},
              {"rotation", dem::name(scene.effects.rotation)},
              {"mass_kg", engine.mass.mass},
              {"inertia_kg_m2", std::vector<double>{I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)}},
              {"effective_modulus_Pa", body.E_eff},
              {"v0", engine.v0}}},
            {"units", "geometry /R; forces N; times s; solid angles sr"},
            {"wall_time_s", secs}};
        if (sampled) {
          j["normals"] = a->normals;
          j["directions"] = a->random ? "random" : "lattice";
          if (a->random) {
            j["seed"] = a->seed;
            j["rng"] = kCounterRngName;
          }
        }
        else {
          j["tol"] = a->tol;
          j["error"] = s.error;
          j["arcs"] = s.arcs;
          j["vertices"] = s.vertices;
          j["dominated_subspheres"] = regions.dominated;
        }
        text = j.dump(2) + "\n";
      } else {
        std::ostringstream out;
        char buf[512];
        std::snprintf(buf, sizeof buf, "particle      %s  (%s, %s measure, %.3f s)\n", a->particle.c_str(),
                      sampled ? ("sampled, " + std::to_string(a->normals) + " directions").c_str() : "exact",
                      paper ? "paper-angles" : "uniform", secs);
        out << buf;
        std::snprintf(buf, sizeof buf, "owners        %zu of %zu subspheres own the support (probabilities sum to %.15f)\n",
                      s.owners.size(), p.spheres.size(), s.probability_total);
        out << buf;
        std::snprintf(buf, sizeof buf, "support depth mean %.8f  median %.8f  min %.8f  max %.8f (/R)\n", s.depth_mean,
                      s.depth_median, s.depth_min, s.depth_max);
        out << buf;
        std::snprintf(buf, sizeof buf, "contact radius mean %.6f R\n", s.radius_mean);
        out << buf;
        std::snprintf(buf, sizeof buf,
                      "predicted     F_max %.4f +- %.4f N, T_c %.4f +- %.4f us (mean +- sd), multi-contact probability %.4f\n",
                      c.f_max_mean, c.f_max_std, 1e6 * c.t_contact_mean, 1e6 * c.t_contact_std, c.multi_contact_probability);
        out << buf;
        text = out.str();
      }
      write_result(text, a->output);
      return 0;
    };
  });
}

}  // namespace qsphere::cli
