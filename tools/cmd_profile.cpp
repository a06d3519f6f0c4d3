// `qsphere profile`: sampling estimates of the depth statistics (depths /R). Writes text or JSON
// to stdout or, atomically, to -o. Thread-safety: single-threaded CLI (casting runs on TBB).
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "geometry/statistics/depth_profile.hpp"
#include "geometry/base/error.hpp"
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/union/particle_geometry.hpp"
#include "geometry/model/clump_io.hpp"
#include "geometry/model/particle_io.hpp"
#include "geometry/arrangement/sphere_neighbours.hpp"
#include "geometry/statistics/statistics_json.hpp"
#include "geometry/base/version.hpp"
#include "tools/cmd_profile.hpp"
#include "geometry/base/json_text.hpp"

namespace qsphere::cli {

namespace {

struct ProfileArgs {
  std::string particle, output, measure = "uniform";
  std::vector<double> range;
  bool json = false, exact = false, force = false;
  double tol = ExactOptions{}.tol;  // the library's default, written once there
  ProfileOptions o;
};

std::string render_exact_json(const ProfileArgs& a, const ExactProfile& e, double secs) {
  nlohmann::json j = exact_profile_json(e, a.tol);
  j["particle"] = a.particle;
  j["wall_time_s"] = secs;
  return json_text(j, 2) + "\n";
}

std::string render_exact_text(const ProfileArgs& a, const ExactProfile& e, double secs) {
  std::ostringstream o;
  char buf[256];
  o << "particle      " << a.particle << "  (exact, tol " << a.tol << ", " << e.patches << " patches, "
    << e.arcs << " arcs, " << e.vertices << " corners, " << secs << " s)\n";
  o << "geometry      " << e.graph.summary() << "; hole fraction " << e.hole_fraction << "\n";
  std::snprintf(buf, sizeof buf, "depth /R      min %.12f  max %.12f\n", e.z_min, e.z_max);
  o << buf;
  for (const auto* m : {&e.solid_angle, &e.surface}) {
    const char* name = m == &e.solid_angle ? "uniform" : "surface";
    std::snprintf(buf, sizeof buf, "%-13s mean %.12f (± %.1e)  median %.12f  std %.12f\n", name, m->z_mean,
                  m->z_mean_error, m->z_median, m->z_std);
    o << buf;
    std::snprintf(buf, sizeof buf, "  ISO 25178   Sa %.8f  Sq %.8f  Ssk %.6f  Sku %.6f  Sp %.8f  Sv %.8f  Sz %.8f\n",
                  m->iso.Sa, m->iso.Sq, m->iso.Ssk, m->iso.Sku, m->iso.Sp, m->iso.Sv, m->iso.Sz);
    o << buf;
  }
  o << "histogram     z_lo/R     z_hi/R     p(solid-angle)  p(surface)\n";
  for (std::size_t j = 0; j < e.solid_angle.p.size(); ++j) {
    std::snprintf(buf, sizeof buf, "              %.6f   %.6f   %.10f    %.10f\n", e.edges[j], e.edges[j + 1],
                  e.solid_angle.p[j], e.surface.p[j]);
    o << buf;
  }
  return o.str();
}

std::string render_json(const ProfileArgs& a, const DepthProfile& r, double secs) {
  nlohmann::json j = profile_json(r, a.o);
  j["particle"] = a.particle;
  j["wall_time_s"] = secs;
  return json_text(j, 2) + "\n";
}

std::string render_text(const ProfileArgs& a, const DepthProfile& r, double secs) {
  std::ostringstream o;
  char buf[256];
  o << "particle      " << a.particle << "\n";
  o << "measure       " << to_string(a.o.measure) << (a.o.random ? " (random, seed " + std::to_string(a.o.seed) + ")" : " (deterministic lattice)") << "\n";
  std::snprintf(buf, sizeof buf, "rays          %llu   holes %llu (fraction %.3g)   %.3f s\n",
                (unsigned long long)r.rays, (unsigned long long)r.holes, r.hole_fraction, secs);
  o << buf;
  std::snprintf(buf, sizeof buf,
                "depth /R      mean %.6f  median %.6f  std %.6f  min %.6f  max %.6f (sampled %.6f)\n",
                r.z_mean, r.z_median, r.z_std, r.z_min, r.z_max, r.z_max_sampled);
  o << buf;
  std::snprintf(buf, sizeof buf,
                "ISO 25178 /R  Sa %.6f  Sq %.6f  Ssk %.4f  Sku %.4f  Sp %.6f  Sv %.6f  Sz %.6f\n",
                r.iso.Sa, r.iso.Sq, r.iso.Ssk, r.iso.Sku, r.iso.Sp, r.iso.Sv, r.iso.Sz);
  o << buf << "histogram     z_lo/R     z_hi/R     p\n";
  double pmax = 0;
  for (double p : r.p) pmax = std::max(pmax, p);
  for (std::size_t j = 0; j < r.p.size(); ++j) {
    const int bar = pmax > 0 ? int(40.0 * r.p[j] / pmax + 0.5) : 0;
    std::snprintf(buf, sizeof buf, "              %.6f   %.6f   %.6f %s\n", r.edges[j], r.edges[j + 1],
                  r.p[j], std::string(bar, '#').c_str());
    o << buf;
  }
  if (r.outside_range) o << "outside range " << r.outside_range << " directions\n";
  return o.str();
}

}  // namespace

void add_profile(CLI::App& app, const GlobalOptions& g, Action& action) {
  auto* cmd = app.add_subcommand("profile", "depth statistics z = R - rho by exact ray sampling");
  cmd->footer(
      "Sampling estimates of the surface depth z = R - rho (normalised by R): mean, median, std,\n"
      "min (exact), max (sampled and the exact deepest corner/crease point), histogram p_j on\n"
      "--bins equal bins over [0, z_max], hole fraction, ISO 25178 Sa Sq Ssk Sku Sp Sv Sz of the\n"
      "height eta = z_mean - z.\n"
      "Measures: uniform weights directions by solid angle (the paper's Eq. 2 with A = 4 pi R^2;\n"
      "deterministic spherical Fibonacci set, or uniform random with --random); paper-angles takes\n"
      "phi in [0,pi], psi in [0,2pi] uniformly as the paper's white-noise angles (over-weights the\n"
      "poles; deterministic rank-1 lattice in (phi, psi), or uniform random with --random).\n"
      "z_max is exact where the outer boundary is a radial graph from O (every subsphere's\n"
      "silhouette hidden, as for the paper's particles); otherwise it is the larger of the sampled\n"
      "maximum and the geometric candidates. Statistics exclude holes.");
  auto a = std::make_shared<ProfileArgs>();
  cmd->add_option("particle", a->particle, "particle file (JSON)")->required();
  auto* rays = cmd->add_option("--rays", a->o.rays, "number of directions (at most 1e9: 8 bytes each are kept for the median)")
      ->capture_default_str()->check(in_range<std::uint64_t>(1, kMaxProfileRays));
  cmd->add_option("--bins", a->o.bins, "histogram bins")->capture_default_str()->check(in_range(1, 100000));
  cmd->add_option("--measure", a->measure, "uniform | paper-angles (sampling; --exact gives both)")
      ->capture_default_str()
      ->check(CLI::IsMember({"uniform", "paper-angles", "solid-angle"}));
  auto* random = cmd->add_flag("--random", a->o.random, "Monte Carlo directions from --seed instead of a lattice");
  cmd->add_option("--seed", a->o.seed, "seed for --random")->capture_default_str()->needs(random);
  cmd->add_option("--range", a->range, "histogram range lo hi (/R) instead of [0, z_max]")->expected(2);
  cmd->add_flag("--json", a->json, "JSON output");
  auto* exact = cmd->add_flag("--exact", a->exact,
                "exact values from the outer-surface arrangement (both measures, exact histogram\n"
                "bands, medians and ISO parameters, with an error estimate) instead of sampling");
  // Flags of the other mode would be ignored: refused, naming both.
  rays->excludes(exact);
  random->excludes(exact);
  cmd->add_flag("--force", a->force, "--exact: print values even when the outer boundary is not a closed radial graph")->needs(exact);
  cmd->add_option("--tolerance", a->tol, "--exact: target absolute error of z_mean /R")->capture_default_str()->check(at_least_zero(false))
      ->needs(exact);
  former_name(cmd, "--tol", "--tolerance", a->tol)->check(at_least_zero(false))->needs(exact);
  cmd->add_option("-o,--output", a->output, "write to this file (atomically) instead of stdout");
  cmd->callback([a, &g, &action] {
    action = [a, &g] {
      const auto t0 = std::chrono::steady_clock::now();
      if (a->measure == "solid-angle") std::fprintf(stderr, "qsphere: warning: --measure solid-angle is now uniform (docs/vocabulary.md)\n");
      a->o.measure = a->measure == "paper-angles" ? Measure::PaperAngles : Measure::SolidAngle;
      if (a->range.size() == 2) a->o.range = std::make_pair(a->range[0], a->range[1]);
      const ParticleGeometry geometry(read_any_clump(a->particle).file.particle, EmbreeDevice(), a->particle);
      if (a->exact) {
        ExactOptions eo;
        eo.tol = a->tol;
        eo.bins = a->o.bins;
        eo.range = a->o.range;
        // The deepest point casts its candidates: refused before the radial check casts its probes.
        require_overlap_bound(geometry.particle().spheres, a->particle);
        if (!a->force) geometry.require_radial_graph("exact values need a closed radial graph (--force prints them anyway)");
        const ExactProfile e = exact_profile(geometry, eo);
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const std::string text = a->json ? render_exact_json(*a, e, secs) : render_exact_text(*a, e, secs);
        write_result(text, a->output);
        return 0;
      }
      const StopOnSignal stop;  // Ctrl-C stops between chunks of rays
      Progress bar("profile", g, "rays");
      a->o.progress = [&bar, &stop](std::uint64_t d, std::uint64_t t) {
        bar.update(d, t);
        if (stop.flag()) throw Interrupted("profile: interrupted after " + std::to_string(d) + " of " + std::to_string(t) + " rays; nothing written");
      };
      const DepthProfile r = depth_profile(geometry, a->o);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::string text = a->json ? render_json(*a, r, secs) : render_text(*a, r, secs);
      write_result(text, a->output);
      return 0;
    };
  });
}

}  // namespace qsphere::cli
