// `qsphere fit SHAPE -o particle.json`: balls fitted to a closed triangle mesh or a voxel image on the exact
// symmetric difference, the particle in the mesh's frame and unit, the qsphere-fit/1 record and
// the error-against-N curve. Thread-safety: single-threaded CLI.
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "geometry/base/error.hpp"
#include "geometry/base/json_text.hpp"
#include "geometry/model/particle_io.hpp"
#include "tools/cmd_fit.hpp"
#include "tools/study/shape_fit.hpp"

namespace qsphere::cli {

void add_fit(CLI::App& app, const GlobalOptions& g, Action& action) {
  auto* cmd = app.add_subcommand("fit", "fit a multi-sphere particle to a closed triangle mesh or a voxel image, on the exact symmetric difference");
  cmd->footer(
      "Reads a closed triangle mesh (STL ASCII or binary, OBJ, OFF, PLY ASCII or binary; it must\n"
      "bound a solid: closed, 2-manifold, one orientation, no crossing faces, no nested shells;\n"
      "repairs applied are listed) or a binary voxel image (NRRD .nrrd/.nhdr, MetaImage .mha/.mhd,\n"
      "numpy .npy; a voxel is solid where its value is not 0, the solid is the voxel boxes' union,\n"
      "its boundary taken exactly; the voxel sides from the file or --voxel-size, needed for .npy,\n"
      "whose array index (i, j, k) is (x, y, z)) and fits N balls whose union U minimises |U △ M| / |M|, computed\n"
      "exactly (the divergence theorem over the parts of both boundaries inside the other, not a\n"
      "sampling). Start: inscribed balls on a grid of --candidates interior points, taken greedily\n"
      "by the points they cover and grown to the medial axis; each count is then refined by\n"
      "gradient descent on the exact gradient, then heuristic random optimisation, one ball\n"
      "(x, y, z, r) per step, for --evals-per-n evaluations (the same result on any machine)\n"
      "or --seconds-per-n. With --n the count is fixed (and --target, if given, stops early); with\n"
      "--target alone the count grows from 1, one ball at a time, until the error reaches it\n"
      "(--max-n at most), and the curve of the error against N is written (--curve, CSV;\n"
      "--curve-figure, SVG).\n"
      "Writes the particle (qsphere JSON, O at the mesh solid's centroid, meta.file_origin giving\n"
      "it in the mesh's frame, so props, mesh and export report in the mesh's frame) and prints the\n"
      "qsphere-fit/1 record (or writes it with --record): |U △ M|, |U ∩ M|, |U \\ M|, |M \\ U| over\n"
      "|M| with their bound, the union's volume, centroid offset (over the solid's equal-volume\n"
      "radius r_eq) and principal moments against the solid's, the angle between their principal\n"
      "frames, the two one-sided Hausdorff distances (sup over U of the distance to M, and over M to\n"
      "U, over r_eq, each bracketed by a branch and bound to 1e-3 r_eq or 1 %) and the fraction of\n"
      "∂M's area within --surface-tolerance of ∂U (bracketed: fraction, fraction + undecided).\n"
      "The particle carries the shape's own exact mass properties (meta.shape_mass) for props,\n"
      "export --mass shape and impact's mass = \"shape\".");
  struct Args {
    std::string shape, output, record, curve, figure;
    std::string voxel_size;  // "h" or "hx,hy,hz" (one token, so it cannot take the shape's name)
    optimize::SolidFitOptions o;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("shape", a->shape, "closed triangle mesh (.stl, .obj, .off, .ply) or voxel image (.nrrd, .nhdr, .mha, .mhd, .npy)")
      ->required();
  cmd->add_option("--voxel-size", a->voxel_size, "voxel side(s) in the length unit wanted: one number, or x,y,z (a voxel image; 1: voxel units)");
  cmd->add_option("-o,--output", a->output, "particle file to write (qsphere JSON)")->required();
  cmd->add_option("--n", a->o.n, "number of spheres (0: grow until --target; at most 10000)")->capture_default_str()->check(CLI::Range(0, 10000));
  cmd->add_option("--target", a->o.target, "stop at |U △ M| / |M| <= this (e.g. 0.02)")->capture_default_str()->check(CLI::Range(0.0, 1.9));
  cmd->add_option("--max-n", a->o.max_n, "largest count tried when growing")->capture_default_str()->check(CLI::Range(1, 10000));
  auto* evals = cmd->add_option("--evals-per-n", a->o.evals_per_n, "refinement evaluations per count (the same result on any machine)")
                    ->capture_default_str()
                    ->check(CLI::Range(std::uint64_t(1), std::uint64_t(1000000000)));
  cmd->add_option("--seconds-per-n", a->o.seconds_per_n, "refinement time per count instead (the result then depends on the machine)")
      ->check(CLI::Range(0.01, 1e6))
      ->excludes(evals);
  cmd->add_option("--seed", a->o.seed, "seed of the refinement")->capture_default_str();
  cmd->add_option("--candidates", a->o.candidates, "interior grid points that seed the inscribed balls")
      ->capture_default_str()
      ->check(CLI::Range(8, 10000));
  cmd->add_option("--surface-tolerance", a->o.surface_tolerance,
                  "the record's surface fraction: ∂M within this of ∂U (mesh units; 0: 1 % of the solid's equal-volume radius)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e300));
  cmd->add_option("--record", a->record, "write the qsphere-fit/1 record here (atomically) instead of printing it");
  cmd->add_option("--curve", a->curve, "write the error-against-N curve here (CSV: n, symmetric_difference, evaluations)");
  cmd->add_option("--curve-figure", a->figure, "and as a figure here (SVG: the error in % on a log scale against N, the target dashed)");
  cmd->callback([a, &g, &action, evals] {
    action = [a, &g, evals] {
      const StopOnSignal stop;
      if (a->o.n == 0 && !(a->o.target > 0))
        throw InputError("fit", "--n", "give a number of spheres (--n) or a target (--target), or both");
      if (a->o.seconds_per_n > 0) a->o.evals_per_n = 0;  // a time budget instead
      a->o.stop = &stop.flag();
      const bool quiet = g.quiet;
      a->o.on_count = [quiet](const optimize::SolidFitStep& s) {
        if (!quiet)
          std::fprintf(stderr, "fit: N = %zu, |U △ M| / |M| = %.4f %% (%llu evaluations)\n", s.n, 100 * s.symmetric_difference,
                       (unsigned long long)s.evaluations);
      };
      std::optional<Eigen::Vector3d> voxel_size;
      if (!a->voxel_size.empty()) {
        std::vector<double> h;
        std::stringstream in(a->voxel_size);
        for (std::string part; std::getline(in, part, ',');) {
          std::size_t used = 0;
          double v = 0;
          try {
            v = std::stod(part, &used);
          } catch (const std::exception&) {
            used = 0;
          }
          if (used == 0 || used != part.size()) throw InputError("--voxel-size", "", "'" + part + "' is not a number (give h or hx,hy,hz)");
          h.push_back(v);
        }
        if (h.size() == 1) voxel_size = Eigen::Vector3d::Constant(h[0]);
        else if (h.size() == 3) voxel_size = Eigen::Vector3d(h[0], h[1], h[2]);
        else throw InputError("--voxel-size", "", "give one side or three (hx,hy,hz), not " + std::to_string(h.size()));
      }
      const optimize::ShapeFitReport r = optimize::fit_shape_file(a->shape, a->o, voxel_size);
      write_file_atomic(a->output, particle_to_json(r.particle));
      if (!a->curve.empty()) write_file_atomic(a->curve, r.curve_csv);
      if (!a->figure.empty()) write_file_atomic(a->figure, r.curve_svg);
      const std::string record = json_text(r.record, 2) + "\n";
      if (!a->record.empty()) write_file_atomic(a->record, record);
      else write_stdout(record);
      if (r.interrupted) {
        std::fprintf(stderr, "qsphere: interrupted; the best balls so far written to %s, marked \"interrupted\"\n", a->output.c_str());
        return 130;
      }
      return 0;
    };
  });
}

}  // namespace qsphere::cli
