// `qsphere props`, `qsphere mesh`, `qsphere export`: exact mass properties, crease-conforming
// meshes and clump files. Particle units unless --scale (to metres) and --density (kg/m³) are
// given. Thread-safety: single-threaded CLI.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "geometry/clump_export.hpp"
#include "geometry/error.hpp"
#include "geometry/exact_statistics.hpp"
#include "geometry/particle_geometry.hpp"
#include "geometry/particle_io.hpp"
#include "geometry/statistics_json.hpp"
#include "geometry/surface_mesh.hpp"
#include "geometry/version.hpp"
#include "tools/commands.hpp"

namespace qsphere::cli {

void add_props(CLI::App& app, const GlobalOptions&, Action& action) {
  auto* cmd = app.add_subcommand("props", "exact mass properties of the particle solid");
  cmd->footer(
      "The particle solid is the star-shaped region under the outer surface (it includes any core\n"
      "the subspheres enclose, as the paper's use of the enveloping sphere's mass implies). Volume,\n"
      "surface area, centroid, inertia tensor about the centroid, principal moments and axes\n"
      "(columns), computed exactly from the outer-surface patches, beside the union of the\n"
      "subspheres (exact from the union's whole boundary: enclosed cavities such as the core empty;\n"
      "the difference is the cavities' volume) and the enveloping sphere's values. Lengths are\n"
      "multiplied by --scale (e.g. 0.0025 for R = 2.5 mm in metres), masses use --density (default\n"
      "1: inertia per unit density).");
  struct Args {
    std::string particle, output;
    double density = 1.0, scale = 1.0;
    bool json = false, force = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("particle", a->particle, "particle file (JSON)")->required();
  cmd->add_option("-o,--output", a->output, "write to this file (atomically) instead of stdout");
  cmd->add_option("--density", a->density, "mass density (kg/m^3 with --scale in metres)")->capture_default_str()->check(at_least_zero(false));
  cmd->add_option("--scale", a->scale, "output length per particle length unit")->capture_default_str()->check(at_least_zero(false));
  cmd->add_flag("--json", a->json, "JSON output");
  cmd->add_flag("--force", a->force, "print values even when the outer boundary is not a closed radial graph");
  cmd->callback([a, &action] {
    action = [a] {
      const ParticleGeometry geometry(read_particle(a->particle).particle, EmbreeDevice(), a->particle);
      if (!a->force) geometry.require_radial_graph("exact values need a closed radial graph (--force prints them anyway)");
      const MassProperties m = mass_properties(geometry);
      const MassProperties e = enveloping_sphere_properties(geometry.enveloping_radius());
      const MassProperties un = union_mass_properties(geometry.particle());
      auto emit = [&](const std::string& text) {
        write_result(text, a->output);
      };
      nlohmann::json solid = mass_properties_json(m, a->scale, a->density), env = mass_properties_json(e, a->scale, a->density),
                     uni = mass_properties_json(un, a->scale, a->density);
      if (a->json) {
        nlohmann::json j = props_json(m, e, a->scale, a->density, &un);
        j["particle"] = a->particle;
        emit(j.dump(2) + "\n");
        return 0;
      }
      std::ostringstream o;
      char buf[256];
      o << "particle " << a->particle << "  (scale " << a->scale << ", density " << a->density << "; "
        << m.graph.summary() << ")\n";
      o << "                      particle solid           union of subspheres      enveloping sphere\n";
      auto row = [&](const char* name, double x, double u, double y) {
        std::snprintf(buf, sizeof buf, "%-20s  %-23.15g  %-23.15g  %-23.15g\n", name, x, u, y);
        o << buf;
      };
      row("volume", solid["volume"], uni["volume"], env["volume"]);
      row("area", solid["area"], uni["area"], env["area"]);
      row("mass", solid["mass"], uni["mass"], env["mass"]);
      for (int i = 0; i < 3; ++i)
        row((std::string("centroid ") + "xyz"[i]).c_str(), solid["centroid"][i], uni["centroid"][i], env["centroid"][i]);
      for (int i = 0; i < 3; ++i)
        row((std::string("principal moment ") + char('1' + i)).c_str(), solid["principal_moments"][i],
            uni["principal_moments"][i], env["principal_moments"][i]);
      std::snprintf(buf, sizeof buf, "cavities (solid - union): volume %.15g\n",
                    double(solid["volume"]) - double(uni["volume"]));
      o << buf;
      o << "inertia about the centroid:\n";
      for (int i = 0; i < 3; ++i) {
        std::snprintf(buf, sizeof buf, "  %23.15g %23.15g %23.15g\n", double(solid["inertia"][i][0]),
                      double(solid["inertia"][i][1]), double(solid["inertia"][i][2]));
        o << buf;
      }
      o << "principal axes (columns):\n";
      for (int i = 0; i < 3; ++i) {
        std::snprintf(buf, sizeof buf, "  %10.6f %10.6f %10.6f\n", m.axes(i, 0), m.axes(i, 1), m.axes(i, 2));
        o << buf;
      }
      emit(o.str());
      return 0;
    };
  });
}

void add_mesh(CLI::App& app, const GlobalOptions&, Action& action) {
  auto* cmd = app.add_subcommand("mesh", "crease-conforming triangle mesh of the outer surface");
  cmd->footer(
      "Writes a closed, 2-manifold, outward-oriented mesh (format from the extension: off, obj,\n"
      "ply, stl ASCII via CGAL; vtp VTK XML) whose vertices lie on the true surface, whose creases\n"
      "are chains of edges with vertices on both subspheres and whose corners are vertices.\n"
      "--tolerance bounds the chord error (triangle to surface) relative to R. Prints CGAL's checks\n"
      "and the measured errors. Particles whose outer boundary is not a closed radial graph (holes,\n"
      "cliffs, overhangs) are rejected.");
  struct Args {
    std::string particle, output;
    double tolerance = 1e-3;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("particle", a->particle, "particle file (JSON)")->required();
  cmd->add_option("-o,--output", a->output, "output mesh file (.off .obj .ply .stl .vtp)")->required();
  cmd->add_option("--tolerance", a->tolerance, "chord error bound /R")->capture_default_str()->check(in_range(1e-5, 0.1));
  cmd->callback([a, &action] {
    action = [a] {
      const std::string ext = mesh_file_extension(a->output);
      const ParticleGeometry geometry(read_particle(a->particle).particle, EmbreeDevice(), a->particle);
      const auto t0 = std::chrono::steady_clock::now();
      const TriangleMesh m = mesh_outer_surface(geometry, {a->tolerance});
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const MeshReport r = check_mesh(m, geometry);
      const std::string text = mesh_to_string(m, ext);
      write_file_atomic(a->output, text);
      const double R = geometry.enveloping_radius();
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "wrote %s: %zu vertices (%zu on creases, %zu corners), %zu triangles in %.3f s\n"
                    "checks: closed %s, 2-manifold %s, outward %s, self-intersections %s\n"
                    "area %.12g R^2, volume %.12g R^3 (flat triangles)\n"
                    "max vertex distance to the surface %.2e R, crease vertices to their subspheres %.2e R,\n"
                    "max chord error %.3e R (tolerance %.1e)\n",
                    a->output.c_str(), r.vertices, r.crease_vertices, r.corners, r.triangles, secs,
                    r.closed ? "yes" : "NO", r.manifold ? "yes" : "NO", r.outward ? "yes" : "NO",
                    r.self_intersecting ? "FOUND" : "none", r.area / (R * R), r.volume / (R * R * R),
                    r.max_vertex_error / R, r.max_crease_error / R, r.max_chord_error / R, a->tolerance);
      write_stdout(buf);
      return r.closed && r.manifold && r.outward && !r.self_intersecting ? 0 : 1;
    };
  });
}

void add_export(CLI::App& app, const GlobalOptions&, Action& action) {
  auto* cmd = app.add_subcommand("export", "write the subspheres in a DEM code's clump format");
  cmd->footer(
      "Formats: xyzr (x y z r lines with a # header); liggghts (x y z r lines for\n"
      "fix particletemplate/multisphere ... spheres file F); yade (ymport.textClumps, x_y_z_r_clumpId);\n"
      "lammps (molecule file: Coords, Types, Diameters, Masses, with the exact solid's mass, com and\n"
      "inertia in the header); deme (Chrono DEM-Engine clump CSV x,y,z,r in the principal frame about\n"
      "the centroid, plus FILE.props.txt with mass and principal moments for LoadClumpType); vtp\n"
      "(VTK PolyData of the centres with a radius array, for ParaView's sphere glyphs).\n"
      "--scale multiplies lengths (e.g. 0.0025 for R = 2.5 mm in metres); --density gives masses.");
  struct Args {
    std::string particle, output, format = "xyzr";
    double scale = 1.0, density = 2200.0;
    bool force = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("particle", a->particle, "particle file (JSON)")->required();
  cmd->add_option("--format", a->format, "xyzr | liggghts | yade | lammps | deme | vtp")
      ->capture_default_str()
      ->check(CLI::IsMember({"xyzr", "liggghts", "yade", "lammps", "deme", "vtp"}));
  cmd->add_option("-o,--output", a->output, "output file")->required();
  cmd->add_option("--scale", a->scale, "output length per particle length unit")->capture_default_str()->check(at_least_zero(false));
  cmd->add_option("--density", a->density, "mass density in output units (kg/m^3: fused silica 2200)")->capture_default_str()->check(at_least_zero(false));
  cmd->add_flag("--force", a->force, "lammps, deme: write masses even when the outer boundary is not a closed radial graph");
  cmd->callback([a, &action] {
    action = [a] {
      const ParticleGeometry geometry(read_particle(a->particle).particle, EmbreeDevice(), a->particle);
      ExportOptions o;
      o.format = parse_clump_format(a->format);
      o.scale = a->scale;
      o.density = a->density;
      const bool needs_mass = o.format == ClumpFormat::LammpsMolecule || o.format == ClumpFormat::DemeCsv;
      if (needs_mass && !a->force)
        geometry.require_radial_graph("its mass properties are not exact (--force writes them anyway)");
      const MassProperties m = needs_mass ? mass_properties(geometry) : MassProperties{};
      const auto files = export_clump(geometry.particle(), m, o);
      for (const auto& f : files) write_file_atomic(a->output + f.suffix, f.content);
      return 0;
    };
  });
}

}  // namespace qsphere::cli
