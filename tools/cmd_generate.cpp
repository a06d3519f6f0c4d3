// `qsphere generate regular`: the paper's reference particle. Normalised units.
// Thread-safety: single-threaded CLI.
#include <cmath>
#include <cstdio>
#include <memory>

#include "geometry/rays/embree_device.hpp"
#include "geometry/union/particle_geometry.hpp"
#include "geometry/model/particle_io.hpp"
#include "geometry/model/regular_particle.hpp"
#include "tools/cmd_generate.hpp"

namespace qsphere::cli {

void add_generate(CLI::App& app, const GlobalOptions&, Action& action) {
  auto* gen = app.add_subcommand("generate", "generate a particle file");
  gen->require_subcommand(1);
  auto* reg = gen->add_subcommand("regular", "the paper's regular (reference) particle");
  reg->footer(
      "N subspheres of radius --radius*R; centre k on the ray through grid node k at |X_k| =\n"
      "R - R_k - depth*R*U_k, U_k uniform in [0,1) from the seed, so R - depth*R <= |X_k|+R_k <= R.\n"
      "The file's meta records the generator, parameters, grid, seed, RNG and version.");
  auto o = std::make_shared<RegularParticleOptions>();
  auto out = std::make_shared<std::string>();
  auto grid = std::make_shared<std::string>("fibonacci");
  reg->add_option("--n", o->n, "number of subspheres")->capture_default_str()->check(in_range<std::size_t>(1, 10000000));
  reg->add_option("--radius", o->radius, "subsphere radius R_k/R")->capture_default_str();
  reg->add_option("--depth", o->depth, "depth band of |X_k|+R_k, /R")->capture_default_str();
  reg->add_option("--seed", o->seed, "random seed (written into the file)")->capture_default_str();
  reg->add_option("--grid", *grid, "node grid: fibonacci (any N) or icosphere (N = 10*4^L+2)")
      ->capture_default_str()
      ->check(CLI::IsMember({"fibonacci", "icosphere"}));
  reg->add_option("-o,--output", *out, "output particle file (JSON)")->required();
  reg->callback([o, out, grid, &action] {
    action = [o, out, grid] {
      o->grid = *grid == "icosphere" ? GridKind::Icosphere : GridKind::Fibonacci;
      const ParticleFile pf = generate_regular_particle(*o);
      write_file_atomic(*out, particle_to_json(pf));
      // A radius too small for N leaves holes between the subspheres: the exact commands refuse
      // such a particle later. Say so now, with the smallest radius (same N, depth, seed) that
      // closes the outer surface, found by bisection on the radial-graph check. Bounded: one check
      // costs ~3 s at N = 1e5 on 2 cores (not made above), the bisection ~6 s at N = 1e4 (not
      // made above: the warning then says so).
      constexpr std::size_t kCheckUpTo = 100000, kBisectUpTo = 10000;
      const EmbreeDevice device;
      auto closed = [&](double radius) {
        RegularParticleOptions t = *o;
        t.radius = radius;
        return ParticleGeometry(generate_regular_particle(t).particle, device, "generate").radial_graph().radial_graph;
      };
      if (o->n <= kCheckUpTo && !ParticleGeometry(pf.particle, device, *out).radial_graph().radial_graph) {
        double lo = o->radius, hi = 1 - o->depth;
        if (o->n > kBisectUpTo) {
          std::fprintf(stderr, "generate: warning: %s: --radius %g leaves holes between the %zu subspheres (the outer surface is "
                       "not a closed radial graph from O), which profile --exact, props' radial solid and mesh --surface outer "
                       "refuse; a larger --radius closes it (not searched above %zu subspheres)\n",
                       out->c_str(), o->radius, o->n, kBisectUpTo);
        } else if (!closed(hi)) {
          std::fprintf(stderr, "generate: warning: %s: the outer surface has holes or overhangs (not a closed radial graph from O), "
                       "which profile --exact, props' radial solid and mesh --surface outer refuse; no radius up to %g closes it "
                       "with --depth %g\n", out->c_str(), hi, o->depth);
        } else {
          while (hi - lo > 1e-4 * hi) {
            const double mid = 0.5 * (lo + hi);
            (closed(mid) ? hi : lo) = mid;
          }
          // Rounded up to 3 significant digits, and checked there.
          const double step = std::pow(10.0, std::floor(std::log10(hi)) - 2);
          double shown = std::ceil(hi / step) * step;
          while (!closed(shown)) shown += step;
          std::fprintf(stderr, "generate: warning: %s: --radius %g leaves holes between the %zu subspheres (the outer surface is "
                       "not a closed radial graph from O), which profile --exact, props' radial solid and mesh --surface outer "
                       "refuse; --radius %.3g closes it (same --n, --depth and --seed)\n", out->c_str(), o->radius, o->n, shown);
        }
      }
      return 0;
    };
  });
}

}  // namespace qsphere::cli
