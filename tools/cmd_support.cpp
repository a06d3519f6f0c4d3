// `qsphere support`: where a wall meets the particle — its support-function owner regions, the
// support-depth and contact-radius distributions, and the single-contact impacts a scene predicts
// from them, exact (or sampled with --rays). Geometry /R, forces N, times s. Thread-safety:
// single-threaded CLI (the statistics run on TBB).
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dem/scene.hpp"
#include "dem/single_contact.hpp"
#include "geometry/base/counter_rng.hpp"
#include "geometry/base/error.hpp"
#include "geometry/model/clump_io.hpp"
#include "geometry/model/particle_io.hpp"
#include "geometry/statistics/support_statistics.hpp"
#include "geometry/base/version.hpp"
#include "tools/study/support_report.hpp"
#include "tools/cmd_support.hpp"
#include "tools/study/scene_impact.hpp"
#include "geometry/base/json_text.hpp"

namespace qsphere::cli {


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
      "measure's lattice. --exact (default) integrates the owner regions exactly; --rays M\n"
      "samples M directions instead. Geometry /R, forces in N, times in s.");
  // The defaults are the library's (SupportReportOptions), written once there.
  struct Args {
    std::string particle, scene, measure, output;
    optimize::SupportReportOptions o;
    bool json = false, exact = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("particle", a->particle, "particle file (JSON)")->required();
  cmd->add_option("--scene", a->scene, "impact scene (TOML): materials, v0, mass and rotation models")->required();
  cmd->add_option("--measure", a->measure, "uniform | paper-angles (default: the scene's orientation sampling)")
      ->check(CLI::IsMember({"uniform", "paper-angles"}));
  auto* ex = cmd->add_flag("--exact", a->exact, "exact integrals over the owner regions (the default)");
  // The sampled statistics hold 20 bytes per direction (owner, support, depth): 10⁸ is 2 GB.
  auto* normals = cmd->add_option("--rays", a->o.normals, "sample this many directions of the measure's lattice instead (at most 1e8)")
                      ->check(in_range(std::uint64_t(1), std::uint64_t(100000000)))->excludes(ex);
  former_name(cmd, "--normals", "--rays", a->o.normals)->check(in_range(std::uint64_t(1), std::uint64_t(100000000)))->excludes(ex);
  auto* random = cmd->add_flag("--random", a->o.random, "--rays: Monte Carlo directions from --seed instead of the lattice");
  cmd->add_option("--seed", a->o.seed, "seed for --random")->capture_default_str()->needs(random);
  cmd->add_option("--bins", a->o.bins, "histogram bins")->capture_default_str()->check(in_range(1, 100000));
  cmd->add_option("--tolerance", a->o.tol, "error budget of the exact integrals")->capture_default_str()->check(at_least_zero(false))
      ->excludes(normals);
  former_name(cmd, "--tol", "--tolerance", a->o.tol)->check(at_least_zero(false))->excludes(normals);
  cmd->add_option("--multi-contact-directions", a->o.multi_contact_directions, "lattice directions for the multi-contact probability (exact mode)")
      ->capture_default_str()->check(in_range(std::uint64_t(1), std::uint64_t(1000000000)))->excludes(normals);
  cmd->add_flag("--json", a->json, "JSON output (format qsphere-support/1)");
  cmd->add_option("-o,--output", a->output, "write to this file (atomically) instead of stdout");
  cmd->callback([a, &action] {
    action = [a] {
      const auto t0 = std::chrono::steady_clock::now();
      if (a->o.random && a->o.normals == 0) throw InputError("--random", "", "needs --rays: it draws the sampled directions");
      const dem::Scene scene = dem::load_scene(a->scene);
      const ParticleFile file = read_any_clump(a->particle).file;
      const Particle p = normalised(file.particle);
      optimize::SupportReportOptions o = a->o;
      o.measure = a->measure;
      const optimize::SupportReport report = optimize::support_report(p, a->particle, scene, o, &file);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const bool sampled = report.sampled, paper = report.paper;
      const optimize::ContactStatistics& c = report.contact;
      const SupportStatistics& s = c.support;
      std::string text;
      if (a->json) {
        nlohmann::json j = report.json;
        j["wall_time_s"] = secs;
        text = json_text(j, 2) + "\n";
      } else {
        std::ostringstream out;
        char buf[512];
        std::snprintf(buf, sizeof buf, "particle      %s  (%s, %s measure, %.3f s)\n", a->particle.c_str(),
                      sampled ? ("sampled, " + std::to_string(a->o.normals) + " directions").c_str() : "exact",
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
