// `qsphere render`: a ray-traced PNG of a particle (Embree, Lambert shading). Normalised units.
// Thread-safety: single-threaded driver (rows on TBB).
#include <memory>

#include "geometry/base/error.hpp"
#include "geometry/union/particle_geometry.hpp"
#include "geometry/model/clump_io.hpp"
#include "geometry/model/particle_io.hpp"
#include "geometry/export/render.hpp"
#include "tools/cmd_render.hpp"

namespace qsphere::cli {

void add_render(CLI::App& app, const GlobalOptions&, Action& action) {
  auto* cmd = app.add_subcommand("render", "ray-traced shaded PNG image of a particle");
  cmd->footer(
      "Orthographic view of the whole enveloping sphere from --view (a direction from O towards\n"
      "the viewer, particle frame), light from the upper right, white background, 2x2 rays per\n"
      "pixel. --colour radius colours subspheres by R_k (viridis, smallest dark), depth by the\n"
      "depth z = R - |point| of the surface point (0 to 0.1 R).");
  struct Args {
    std::string particle, output, colour = "plain";
    int size = 800;
    std::vector<double> view = {1.0, -1.3, 0.8};
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("particle", a->particle, "particle file (JSON)")->required();
  cmd->add_option("-o,--output", a->output, "PNG file")->required();
  cmd->add_option("--size", a->size, "width and height in pixels")->capture_default_str()->check(in_range(16, 8192));
  cmd->add_option("--view", a->view, "view direction x y z")->expected(3)->capture_default_str();
  cmd->add_option("--colour", a->colour, "plain | radius | depth")->capture_default_str()->check(CLI::IsMember({"plain", "radius", "depth"}));
  cmd->callback([a, &action] {
    action = [a] {
      const ParticleFile pf = read_any_clump(a->particle).file;
      RenderOptions o;
      o.size = a->size;
      o.view = Eigen::Vector3d(a->view[0], a->view[1], a->view[2]);
      if (!(o.view.norm() > 0)) throw InputError("--view", "", "the view direction must be non-zero");
      o.colour = a->colour == "radius" ? RenderColour::radius : a->colour == "depth" ? RenderColour::depth : RenderColour::plain;
      write_file_atomic(a->output, png_bytes(render_particle(ParticleGeometry(pf.particle, a->particle), o)));
      return 0;
    };
  });
}

}  // namespace qsphere::cli
