// `qsphere generate regular`: the paper's reference particle. Normalised units.
// Thread-safety: single-threaded CLI.
#include <memory>

#include "geometry/particle_io.hpp"
#include "geometry/regular_particle.hpp"
#include "tools/commands.hpp"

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
      write_file_atomic(*out, particle_to_json(generate_regular_particle(*o)));
      return 0;
    };
  });
}

}  // namespace qsphere::cli
