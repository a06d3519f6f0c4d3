// `qsphere rho`: exact ρ for directions read from a file or stdin, one "%.17g" (or "nan") per
// line. Particle length unit. Thread-safety: single-threaded CLI (casting runs on TBB).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string_view>
#include <vector>

#include "geometry/model/direction_lines.hpp"
#include "geometry/base/error.hpp"
#include "geometry/model/clump_io.hpp"
#include "geometry/model/particle_io.hpp"
#include "geometry/rays/radial_depth.hpp"
#include "tools/cmd_rho.hpp"

namespace qsphere::cli {

void add_rho(CLI::App& app, const GlobalOptions&, Action& action) {
  auto* cmd = app.add_subcommand("rho", "exact radial distance rho(u) along given directions");
  cmd->footer(
      "Directions: lines 'x y z' (normalised here), or with --angles 'phi psi' in radians,\n"
      "u = (sin phi cos psi, sin phi sin psi, cos phi). Blank lines and '#' lines are skipped.\n"
      "Prints one rho per line with %.17g (the particle's length unit), 'nan' where the ray meets\n"
      "no subsphere (a hole). rho is the outermost point of the union of subspheres along the ray\n"
      "from O, decided in double precision: identical to a brute-force evaluation.");
  auto particle = std::make_shared<std::string>();
  auto dir_file = std::make_shared<std::string>("-");
  auto angles = std::make_shared<bool>(false);
  auto output = std::make_shared<std::string>();
  cmd->add_option("particle", *particle, "particle file (JSON)")->required();
  cmd->add_option("--directions", *dir_file, "direction file ('-' = stdin)")->capture_default_str();
  cmd->add_flag("--angles", *angles, "lines are 'phi psi' (radians) instead of 'x y z'");
  cmd->add_option("-o,--output", *output, "write to this file (atomically) instead of stdout");
  cmd->callback([=, &action] {
    action = [=] {
      const ParticleFile pf = read_any_clump(*particle).file;
      const std::string text = read_text(*dir_file);
      const auto dirs = parse_direction_lines(text, *dir_file == "-" ? "<stdin>" : *dir_file, *angles);
      RayCaster caster(pf.particle);
      std::vector<double> rho(dirs.size());
      caster.cast(dirs, rho);
      std::string out;
      out.reserve(rho.size() * 24);
      for (double r : rho) {
        out += format_double(r);
        out += '\n';
      }
      write_result(out, *output);
      return 0;
    };
  });
}

}  // namespace qsphere::cli
