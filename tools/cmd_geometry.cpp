// `qsphere props`, `qsphere mesh`, `qsphere export`: exact mass properties, crease-conforming
// meshes and clump files. Particle units unless --scale (to metres) and --density (kg/m³) are
// given. Thread-safety: single-threaded CLI.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "geometry/export/clump_export.hpp"
#include "geometry/model/clump_io.hpp"
#include "geometry/base/error.hpp"
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/union/particle_geometry.hpp"
#include "geometry/model/particle_io.hpp"
#include "geometry/arrangement/sphere_neighbours.hpp"
#include "geometry/statistics/statistics_json.hpp"
#include "geometry/mesh/surface_mesh.hpp"
#include "geometry/mesh/mesh_check.hpp"
#include "geometry/mesh/mesh_file.hpp"
#include "geometry/base/version.hpp"
#include "tools/cmd_geometry.hpp"
#include "geometry/base/json_text.hpp"

namespace qsphere::cli {

namespace {

// The particle inputs the geometry commands share: any clump file (qsphere JSON, or another
// tool's by --input-format or the extension) and, for files of several clumps, --clump.
struct ClumpInput {
  std::string path, format, clump;
  void add(CLI::App* cmd) {
    cmd->add_option("particle", path, "particle or clump file (.json, .xyzr/.txt, .csv, .mol; see --input-format)")->required();
    cmd->add_option("--input-format", format, "particle | xyzr | csv | yade | liggghts | lammps (default: by the content, else the extension)")
        ->check(CLI::IsMember({"particle", "xyzr", "csv", "yade", "liggghts", "lammps"}));
    cmd->add_option("--clump", clump, "the clump id, for files holding several (Yade textClumps, CSV with a clump column)");
  }
  std::optional<InputFormat> input_format() const {
    return format.empty() ? std::optional<InputFormat>() : parse_input_format(format);
  }
  std::vector<ClumpRecord> all() const {
    std::vector<ClumpRecord> r = read_any_clumps(path, input_format());
    if (!clump.empty()) {
      for (auto& c : r)
        if (c.id == clump) return {std::move(c)};
      throw InputError(path, "clump " + clump, "no clump with this id");
    }
    return r;
  }
  ClumpRecord one() const { return read_any_clump(path, input_format(), clump); }
  // The name of a clump in output: the file, and its id when it has one.
  std::string name(const ClumpRecord& c) const { return c.id.empty() ? path : path + " (clump " + c.id + ")"; }
};

}  // namespace

void add_props(CLI::App& app, const GlobalOptions&, Action& action) {
  auto* cmd = app.add_subcommand("props", "exact mass properties of any clump: its solid and the union of its subspheres");
  cmd->footer(
      "Volume, surface area, centroid, inertia tensor about the centroid, principal moments and axes\n"
      "(columns), exact, of three bodies: the particle solid (every enclosed cavity filled: for a\n"
      "closed radial graph from O the region under the outer surface, as the paper's use of the\n"
      "enveloping sphere's mass implies; for any other clump the union with its cavities filled),\n"
      "the union of the subspheres (cavities such as the reference's core empty, as LIGGGHTS' Monte\n"
      "Carlo and Yade's voxel estimate see it), and the enveloping sphere. Pieces and each cavity\n"
      "are listed. Any clump file: qsphere JSON, x y z r text, CSV, Yade textClumps (one result per\n"
      "clump id), LIGGGHTS sphere files, LAMMPS molecule files; other tools' clumps are moved so\n"
      "that O is their bounding box's centre (file_origin gives it in the file's frame). Lengths\n"
      "are multiplied by --scale (e.g. 0.0025 for R = 2.5 mm in metres), masses use --density\n"
      "(default 1: inertia per unit density).");
  struct Args {
    ClumpInput in;
    std::string output;
    double density = 1.0, scale = 1.0;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  a->in.add(cmd);
  cmd->add_option("-o,--output", a->output, "write to this file (atomically) instead of stdout");
  cmd->add_option("--density", a->density, "mass density (kg/m^3 with --scale in metres)")->capture_default_str()->check(at_least_zero(false));
  cmd->add_option("--scale", a->scale, "output length per particle length unit")->capture_default_str()->check(at_least_zero(false));
  cmd->add_flag("--json", a->json, "JSON output (a file of several clumps: qsphere-props-set/1, one record each)");
  cmd->callback([a, &action] {
    action = [a] {
      const std::vector<ClumpRecord> clumps = a->in.all();
      nlohmann::json records = nlohmann::json::array();
      std::ostringstream o;
      for (const ClumpRecord& c : clumps) {
        const ParticleGeometry geometry(c.file.particle, EmbreeDevice(), a->in.name(c));
        const ClumpProperties cp = clump_properties(geometry);
        const MassProperties& m = cp.solid;
        const MassProperties e = enveloping_sphere_properties(geometry.enveloping_radius());
        nlohmann::json j = props_json(cp, e, a->scale, a->density);
        j["particle"] = a->in.path;
        if (!c.id.empty()) j["clump"] = c.id;
        add_shape_mass(j, c.file.meta, a->in.name(c), a->scale, a->density);
        if (c.file.meta.contains("file_origin")) {
          // Computed about the clump's bounding-box centre O, reported in the file's frame.
          props_in_file_frame(j, file_origin(c.file) * a->scale);
        }
        if (a->json) {
          records.push_back(std::move(j));
          continue;
        }
        const nlohmann::json& solid = j;
        const nlohmann::json &uni = j["union"], &env = j["enveloping_sphere"];
        char buf[256];
        o << "particle " << a->in.name(c) << "  (scale " << a->scale << ", density " << a->density << "; "
          << m.graph.summary() << ")\n";
        o << "solid: " << (cp.solid_is_radial ? "the region under the outer surface" : "the union with its cavities filled")
          << "\n";
        // The fitted shape's own values (meta.shape_mass, from `fit`), a fourth column when carried.
        const bool shape = j.contains("shape");
        const nlohmann::json& sh = shape ? j["shape"] : env;
        o << "                      particle solid           union of subspheres      enveloping sphere"
          << (shape ? "        fitted shape (mesh or voxels)" : "") << "\n";
        auto row = [&](const char* name, const char* key, int i) {
          const auto v = [&](const nlohmann::json& x) { return double(i < 0 ? x[key] : x[key][i]); };
          std::snprintf(buf, sizeof buf, "%-20s  %-23.15g  %-23.15g  %-23.15g", name, v(solid), v(uni), v(env));
          o << buf;
          if (shape) std::snprintf(buf, sizeof buf, "  %-23.15g", v(sh)), o << buf;
          o << "\n";
        };
        row("volume", "volume", -1);
        row("area", "area", -1);
        row("mass", "mass", -1);
        for (int i = 0; i < 3; ++i) row((std::string("centroid ") + "xyz"[i]).c_str(), "centroid", i);
        for (int i = 0; i < 3; ++i) row((std::string("principal moment ") + char('1' + i)).c_str(), "principal_moments", i);
        std::snprintf(buf, sizeof buf, "pieces %zu, cavities %zu (volume %.15g)\n", cp.union_body.pieces,
                      cp.union_body.cavities, double(j["cavity_volume"]));
        o << buf;
        for (const auto& cv : j["cavities"]) {
          std::snprintf(buf, sizeof buf, "  cavity: volume %.15g, area %.15g, centroid %.15g %.15g %.15g\n",
                        double(cv["volume"]), double(cv["area"]), double(cv["centroid"][0]), double(cv["centroid"][1]),
                        double(cv["centroid"][2]));
          o << buf;
        }
        if (j.contains("file_origin")) {
          std::snprintf(buf, sizeof buf,
                        "centroids in the file's frame; O (about which rho is measured) in it: %.17g %.17g %.17g\n",
                        double(j["file_origin"][0]), double(j["file_origin"][1]), double(j["file_origin"][2]));
          o << buf;
        }
        o << "inertia of the solid about its centroid:\n";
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
      }
      if (a->json) {
        nlohmann::json out = records.size() == 1
                                 ? records[0]
                                 : nlohmann::json{{"format", "qsphere-props-set/1"}, {"particle", a->in.path}, {"clumps", records}};
        write_result(json_text(out, 2) + "\n", a->output);
      } else {
        write_result(o.str(), a->output);
      }
      return 0;
    };
  });
}

void add_mesh(CLI::App& app, const GlobalOptions&, Action& action) {
  auto* cmd = app.add_subcommand("mesh", "crease-conforming triangle mesh of the outer surface or of any union");
  cmd->footer(
      "Writes a closed, 2-manifold, outward-oriented mesh (format from the extension: off, obj,\n"
      "ply, stl ASCII via CGAL; vtp VTK XML, zlib-compressed binary unless --ascii) whose vertices lie on the true surface, whose creases\n"
      "are chains of edges with vertices on both subspheres and whose corners are vertices.\n"
      "--tolerance bounds the chord error (triangle to surface) relative to R. Prints CGAL's checks\n"
      "and the measured errors. --surface outer meshes the outer surface (a closed radial graph from\n"
      "O is needed: holes, cliffs and overhangs are refused); union the whole boundary of the union\n"
      "of the subspheres, for any clump: one closed shell per piece and per enclosed cavity (the\n"
      "cavities' walls face into them; vtp flags them in the cell arrays shell and cavity); auto\n"
      "(default) is outer for a closed radial graph, union otherwise.");
  struct Args {
    ClumpInput in;
    std::string output, surface = "auto";
    double tolerance = MeshOptions{}.tolerance;  // the library's default
    bool ascii = false;
  };
  auto a = std::make_shared<Args>();
  a->in.add(cmd);
  cmd->add_option("--surface", a->surface, "auto | outer | union")->capture_default_str()->check(CLI::IsMember({"auto", "outer", "union"}));
  cmd->add_option("-o,--output", a->output, "output mesh file (.off .obj .ply .stl .vtp)")->required();
  cmd->add_option("--tolerance", a->tolerance, "chord error bound /R")->capture_default_str()->check(in_range(1e-5, 0.1));
  cmd->add_flag("--ascii", a->ascii, ".vtp: ASCII arrays instead of zlib-compressed binary (the other formats are ASCII)");
  cmd->callback([a, &action] {
    action = [a] {
      const std::string ext = mesh_file_extension(a->output);
      const ClumpRecord c = a->in.one();
      // Both checks test each vertex against the balls (the outer one by casting): refused at once
      // where rays meet thousands of them, before the radial-graph check casts its probes.
      require_overlap_bound(c.file.particle.spheres, a->in.name(c));
      const ParticleGeometry geometry(c.file.particle, EmbreeDevice(), a->in.name(c));
      const bool outer = a->surface == "outer" || (a->surface == "auto" && geometry.radial_graph().radial_graph);
      const auto t0 = std::chrono::steady_clock::now();
      const TriangleMesh m = outer ? mesh_outer_surface(geometry, {a->tolerance}) : mesh_union(geometry.particle(), {a->tolerance});
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const MeshReport r = outer ? check_mesh(m, geometry) : check_union_mesh(m, geometry.particle());
      // Built about the clump's O, written in the file's frame (0 for qsphere particle files).
      TriangleMesh in_file = m;
      for (auto& v : in_file.vertices) v += file_origin(c.file);
      if (a->ascii && ext != "vtp") throw InputError("--ascii", "", "only for .vtp (the other formats are ASCII already)");
      const std::string text = mesh_to_string(in_file, ext, a->ascii);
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
      if (!outer) {
        const auto cavities = std::size_t(std::count(m.shell_cavity.begin(), m.shell_cavity.end(), true));
        std::snprintf(buf, sizeof buf, "surface: the union's whole boundary, %zu shells (%zu pieces, %zu cavities)\n",
                      m.shell_cavity.size(), m.shell_cavity.size() - cavities, cavities);
        write_stdout(buf);
      }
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
      "(VTK PolyData of the centres with a radius array, for ParaView's sphere glyphs). The solid's\n"
      "mass properties are exact for any clump (props: its cavities filled); --mass shape writes\n"
      "instead the fitted shape's own (the mesh or voxel solid's, which fit carries in the particle).\n"
      "The input is any clump file props reads, so this converts between the codes' formats.\n"
      "--scale multiplies lengths (e.g. 0.0025 for R = 2.5 mm in metres); --density gives masses. Beside\n"
      "the file, a ready command or script (unless --no-snippet): LIGGGHTS FILE.in (fix\n"
      "particletemplate/multisphere with the exact mass and inertia_tensor), Yade FILE.py (the clump\n"
      "with its exact mass and principal moments), LAMMPS FILE.in (molecule, create_atoms, fix\n"
      "rigid/small), DEM-Engine FILE.cpp (LoadClumpType). xyzr, liggghts, yade and vtp keep the input's\n"
      "frame; lammps and deme are in the principal frame about the centroid (printed).");
  struct Args {
    ClumpInput in;
    std::string output, format = "xyzr";
    ExportOptions o;
    std::string mass = "solid";
    bool no_snippet = false;
  };
  auto a = std::make_shared<Args>();
  a->in.add(cmd);
  cmd->add_option("--format", a->format, "xyzr | liggghts | yade | lammps | deme | vtp")
      ->capture_default_str()
      ->check(CLI::IsMember({"xyzr", "liggghts", "yade", "lammps", "deme", "vtp"}));
  cmd->add_option("-o,--output", a->output, "output file")->required();
  auto* scale = cmd->add_option("--scale", a->o.scale, "output length per particle length unit")->capture_default_str()->check(at_least_zero(false));
  auto* density = cmd->add_option("--density", a->o.density, "mass density in output units (kg/m^3 with --scale in m; 1: per unit density)")
                      ->capture_default_str()->check(at_least_zero(false));
  cmd->add_option("--mass", a->mass, "whose mass and inertia: solid (the clump's exact solid) or shape (the fitted shape's own, which `fit` writes)")
      ->capture_default_str()
      ->check(CLI::IsMember({"solid", "shape"}));
  cmd->add_flag("--no-snippet", a->no_snippet, "do not write the ready command or script beside the file");
  cmd->callback([a, scale, density, &action] {
    action = [a, scale, density] {
      const ClumpRecord c = a->in.one();
      const ParticleGeometry geometry(c.file.particle, EmbreeDevice(), a->in.name(c));
      ExportOptions o = a->o;
      o.format = parse_clump_format(a->format);
      o.origin = file_origin(c.file);  // the file's frame, for a clump read from another tool
      o.file_name = std::filesystem::path(a->output).filename().string();
      o.snippets = !a->no_snippet;
      const bool needs_mass = export_needs_mass(o.format);
      // The solid of any clump (the radial solid, or the union with its cavities filled), or the
      // shape's own that a fitted particle carries.
      MassProperties m;
      if (a->mass == "shape") {
        const std::optional<MassProperties> s = carried_shape_mass(c.file.meta, a->in.name(c));
        if (!s) throw InputError(a->in.name(c), "meta.shape_mass", "--mass shape needs the fitted shape's mass properties, which `qsphere fit` writes; this particle carries none");
        if (!needs_mass) throw InputError("--mass", "", "the " + a->format + " format carries no mass");
        m = *s;
        o.mass_source = "the fitted shape's own";
      } else if (needs_mass) {
        m = clump_properties(geometry).solid;
      }
      const auto files = export_clump(geometry.particle(), m, o);
      for (const auto& f : files) write_file_atomic(a->output + f.suffix, f.content);
      if (needs_mass && (scale->count() == 0 || density->count() == 0))
        std::fprintf(stderr,
                     "export: the mass and inertia written use %s%s%s: a particle of radius %g output units; give --scale (m per "
                     "particle unit) and --density (kg/m^3) for a DEM input\n",
                     scale->count() ? "" : "the default --scale 1", scale->count() || density->count() ? "" : " and ",
                     density->count() ? "" : "the default --density 1 (per unit density)", geometry.enveloping_radius() * o.scale);
      if (o.format == ClumpFormat::LammpsMolecule || o.format == ClumpFormat::DemeCsv) {
        const Eigen::Vector3d at = (m.centroid + o.origin) * o.scale;
        std::fprintf(stderr,
                     "export: %s coordinates are in the principal frame about the centroid, which is at %.17g %.17g %.17g in the "
                     "input's frame (output units); principal axes (columns):\n",
                     a->format.c_str(), at.x(), at.y(), at.z());
        for (int i = 0; i < 3; ++i) std::fprintf(stderr, "  %.17g %.17g %.17g\n", m.axes(i, 0), m.axes(i, 1), m.axes(i, 2));
      }
      for (const auto& f : files)
        if (!f.suffix.empty() && f.suffix != ".props.txt") std::fprintf(stderr, "export: ready command in %s%s\n", a->output.c_str(), f.suffix.c_str());
      return 0;
    };
  });
}

}  // namespace qsphere::cli
