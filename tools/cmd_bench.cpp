// `qsphere bench accuracy`: what each digit of z_mean and of the histogram costs in time, per
// method and resolution, against the exact method at a tight tolerance. Depths /R, times in s.
// Thread-safety: single-threaded driver (methods run on TBB).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <sstream>

#include "geometry/statistics/depth_profile.hpp"
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/mesh/mesh_integrals.hpp"
#include "geometry/model/clump_io.hpp"
#include "geometry/model/particle_io.hpp"
#include "geometry/mesh/surface_mesh.hpp"
#include "tools/cmd_bench.hpp"
#include "tools/cmd_bench_dem.hpp"

namespace qsphere::cli {

namespace {

struct Row {
  std::string method, resolution;
  double n = 0, z_err = 0, hist_l1 = 0, seconds = 0;
};

// Least-squares slope of log(err) against log(x) over rows with err above the rounding floor.
double slope(const std::vector<Row>& rows, const std::string& method, bool vs_time) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int k = 0;
  for (const auto& r : rows) {
    if (r.method != method || !(r.z_err > 1e-14)) continue;
    const double x = std::log10(vs_time ? r.seconds : r.n), y = std::log10(r.z_err);
    sx += x; sy += y; sxx += x * x; sxy += x * y; ++k;
  }
  if (k < 2) return std::nan("");
  return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

}  // namespace

void add_bench(CLI::App& app, const GlobalOptions& g, Action& action) {
  auto* bench = app.add_subcommand("bench", "measurements of accuracy against time");
  bench->require_subcommand(1);
  auto* acc = bench->add_subcommand("accuracy", "z_mean and histogram error vs wall time, per method");
  acc->footer(
      "Methods: exact (outer-surface arrangement, tolerance 1e-4 ... 1e-12); fibonacci and random\n"
      "rays (1e3 ... 1e7); flat-icosphere (icosphere levels 2-7 moved radially onto the surface,\n"
      "flat triangles, centroid rule: not crease-conforming); crease-mesh-flat and crease-mesh-curved\n"
      "(the crease-conforming mesh at chord tolerances 3e-2 ... 1e-4, flat centroid rule or curved\n"
      "triangles with the degree-5 rule). Errors against the exact method at tolerance 1e-13; the\n"
      "histogram is 30 bins over [0, z_max] under the solid-angle measure (L1 distance; mesh methods\n"
      "bin their quadrature points). Also prints the observed order p of err ~ n^-p.");
  struct Args {
    std::string particle, csv, output;
  };
  auto a = std::make_shared<Args>();
  acc->add_option("particle", a->particle, "particle file (JSON)")->required();
  acc->add_option("--csv", a->csv, "also write the table as CSV");
  acc->add_option("-o,--output", a->output, "write the table to this file (atomically) instead of stdout");
  acc->callback([a, &g, &action] {
    action = [a, &g] {
      const Particle p = read_any_clump(a->particle).file.particle;
      using clock = std::chrono::steady_clock;
      auto since = [](clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); };
      ExactOptions ref_o;
      ref_o.tol = 1e-13;
      const ExactProfile ref = exact_profile(p, ref_o);
      const std::vector<double>& edges = ref.edges;
      std::vector<Row> rows;
      Progress bar("bench accuracy", g);
      const int total_steps = 5 + 5 + 5 + 6 + 6 + 6;
      int step = 0;
      auto tick = [&] { bar.update(++step, total_steps); };
      for (double tol : {1e-4, 1e-6, 1e-8, 1e-10, 1e-12}) {
        ExactOptions o;
        o.tol = tol;
        const auto t0 = clock::now();
        const ExactProfile e = exact_profile(p, o);
        char res[32];
        std::snprintf(res, sizeof res, "tol %.0e", tol);
        rows.push_back({"exact", res, 1 / tol, std::abs(e.solid_angle.z_mean - ref.solid_angle.z_mean),
                        histogram_l1(e.solid_angle.p, ref.solid_angle.p), since(t0)});
        tick();
      }
      const RayCaster caster(p);
      for (bool random : {false, true})
        for (std::uint64_t m : {1000ull, 10000ull, 100000ull, 1000000ull, 10000000ull}) {
          ProfileOptions o;
          o.rays = m;
          o.random = random;
          o.seed = 1;
          o.range = std::make_pair(edges.front(), edges.back());
          const auto t0 = clock::now();
          const DepthProfile d = depth_profile(caster, o);
          rows.push_back({random ? "random" : "fibonacci", std::to_string(m) + " rays", double(m),
                          std::abs(d.z_mean - ref.solid_angle.z_mean), histogram_l1(d.p, ref.solid_angle.p), since(t0)});
          tick();
        }
      for (int level = 2; level <= 7; ++level) {
        const auto t0 = clock::now();
        const TriangleMesh m = radial_icosphere_mesh(p, level);
        const MeshIntegrals r = integrate_mesh(m, p, MeshQuadrature::FlatCentroid, edges);
        rows.push_back({"flat-icosphere", "level " + std::to_string(level), double(m.triangles.size()),
                        std::abs(r.z_mean_solid_angle - ref.solid_angle.z_mean), histogram_l1(r.p_solid_angle, ref.solid_angle.p),
                        since(t0)});
        tick();
      }
      for (bool curved : {false, true})
        for (double eps : {3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4}) {
          const auto t0 = clock::now();
          const TriangleMesh m = mesh_outer_surface(p, {eps});
          const MeshIntegrals r = integrate_mesh(m, p, curved ? MeshQuadrature::CurvedDegree5 : MeshQuadrature::FlatCentroid, edges);
          char res[32];
          std::snprintf(res, sizeof res, "chord %.0e", eps);
          rows.push_back({curved ? "crease-mesh-curved" : "crease-mesh-flat", res, double(m.triangles.size()),
                          std::abs(r.z_mean_solid_angle - ref.solid_angle.z_mean), histogram_l1(r.p_solid_angle, ref.solid_angle.p),
                          since(t0)});
          tick();
        }
      std::ostringstream out, csv;
      char buf[256];
      out << "particle " << a->particle << ": exact z_mean " << format_double(ref.solid_angle.z_mean)
          << " (solid angle), reference tolerance 1e-13\n";
      out << "method               resolution      n            z_mean error  hist L1      seconds\n";
      csv << "method,resolution,n,z_mean_error,hist_l1,seconds\n";
      for (const auto& r : rows) {
        std::snprintf(buf, sizeof buf, "%-20s %-15s %-12.4g %-13.3e %-12.3e %.4f\n", r.method.c_str(),
                      r.resolution.c_str(), r.n, r.z_err, r.hist_l1, r.seconds);
        out << buf;
        csv << r.method << "," << r.resolution << "," << format_double(r.n) << "," << format_double(r.z_err) << ","
            << format_double(r.hist_l1) << "," << format_double(r.seconds) << "\n";
      }
      out << "observed order p (z_mean error ~ n^-p; n = rays, triangles, or 1/tol for exact):\n";
      for (const char* m : {"exact", "fibonacci", "random", "flat-icosphere", "crease-mesh-flat", "crease-mesh-curved"}) {
        const double p_n = -slope(rows, m, false), p_t = -slope(rows, m, true);
        if (std::isnan(p_n)) std::snprintf(buf, sizeof buf, "  %-20s at the rounding floor (< 1e-14) at every setting\n", m);
        else std::snprintf(buf, sizeof buf, "  %-20s p = %.2f   (vs time: %.2f)\n", m, p_n, p_t);
        out << buf;
      }
      if (!a->csv.empty()) write_file_atomic(a->csv, csv.str());
      write_result(out.str(), a->output);
      return 0;
    };
  });
  add_bench_dem(*bench, g, action);
}

}  // namespace qsphere::cli
