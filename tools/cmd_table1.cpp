// `qsphere table1`: the paper's Table 1 (N, z_max, z_mean, z_median, histogram error) recomputed
// from particle files with the exact statistics. Normalised units (R = 1). Thread-safety:
// single-threaded CLI.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "dem/scene.hpp"
#include "geometry/base/error.hpp"
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/model/clump_io.hpp"
#include "geometry/model/particle_io.hpp"
#include "geometry/base/version.hpp"
#include "geometry/union/particle_geometry.hpp"
#include "tools/study/particle_optimize.hpp"
#include "optimize/shape_checkpoint.hpp"
#include "optimize/shape_optimizer.hpp"
#include "tools/study/data_dir.hpp"
#include "tools/cmd_table1.hpp"
#include "tools/cli_options.hpp"

namespace qsphere::cli {

void add_table1(CLI::App& app, const GlobalOptions&, Action& action) {
  auto* cmd = app.add_subcommand("table1", "the paper's Table 1, recomputed from particle files");
  cmd->footer(
      "Columns: N, z_max, z_mean and z_median (x1e-2 R, exact), and the histogram error 100 g %\n"
      "against the first file (the reference), exact, on its bins (--bins, or the bin edges stored\n"
      "by `optimize` in the second file). The paper's published values (data/paper/table1.csv) are\n"
      "printed beside ours.");
  struct Args {
    std::vector<std::string> files;
    std::string format = "md", paper = (data_dir() / "paper/table1.csv").string(), csv, names, output;
    int bins = 0;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("files", a->files, "reference then a, b, c, d")->required()->expected(1, 26);
  cmd->add_option("--format", a->format, "md | csv")->capture_default_str()->check(CLI::IsMember({"md", "csv"}));
  cmd->add_option("--bins", a->bins, "histogram bins (default: the optimiser's, else 20)");
  cmd->add_option("--paper", a->paper, "published values (CSV)")->capture_default_str();
  cmd->add_option("--csv", a->csv, "also write the table as CSV to this file (one exact computation for both)");
  cmd->add_option("-o,--output", a->output, "write the table to this file (atomically) instead of stdout");
  cmd->add_option("--names", a->names, "comma-separated row names, one per file (default: reference, a, b, ...)");
  cmd->callback([a, &action] {
    action = [a] {
      std::vector<std::string> row_names;
      if (!a->names.empty()) {
        std::stringstream ns(a->names);
        for (std::string n; std::getline(ns, n, ',');) row_names.push_back(n);
        if (row_names.size() != a->files.size())
          throw InputError("--names", a->names, "give one name per file (" + std::to_string(a->files.size()) + ")");
      }
      std::vector<ParticleFile> pf;
      for (const auto& f : a->files) pf.push_back(read_any_clump(f).file);
      int bins = a->bins;
      if (bins <= 0 && pf.size() > 1 && pf[1].meta.contains("parameters") && pf[1].meta["parameters"].contains("bins"))
        bins = pf[1].meta["parameters"]["bins"];
      if (bins <= 0) bins = 20;
      // Published values by sample: z_max_1e2, z_mean_1e2, z_median_1e2, histogram_error_percent.
      const CsvTable published(read_text(a->paper), a->paper);
      std::map<std::string, std::vector<std::string>> paper;
      for (std::size_t r = 0; r < published.rows(); ++r)
        for (const char* c : {"z_max_1e2", "z_mean_1e2", "z_median_1e2", "histogram_error_percent"})
          paper[published.cell(r, "sample")].push_back(published.cell(r, c));
      std::vector<double> ref_p, edges;
      std::ostringstream md, csv;
      md << "| sample | N | z_max ×10⁻² (ours / paper) | z_mean ×10⁻² (ours / paper) | z_median ×10⁻² (ours / paper) | histogram error % (ours / paper) |\n"
         << "|---|---:|---:|---:|---:|---:|\n";
      csv << "sample,file,n,z_max_1e2,z_mean_1e2,z_median_1e2,histogram_error_percent,paper_z_max_1e2,paper_z_mean_1e2,paper_z_median_1e2,paper_histogram_error_percent\n";
      const EmbreeDevice device;
      for (std::size_t i = 0; i < pf.size(); ++i) {
        const ParticleGeometry g(normalised(pf[i].particle), device, a->files[i]);
        const Particle& p = g.normalised();
        ExactOptions eo;
        eo.bins = bins;
        if (i > 0) eo.range = std::make_pair(edges.front(), edges.back());
        g.require_radial_graph("Table 1 needs exact values");
        const ExactProfile e = exact_profile(g, eo);
        if (i == 0) {
          ref_p = e.solid_angle.p;
          edges = e.edges;
        }
        const std::string name = !row_names.empty() ? row_names[i] : i == 0 ? "reference" : std::string(1, char('a' + i - 1));
        const std::vector<std::string> none(4, "");
        const std::vector<std::string>& pp = paper.count(name) ? paper[name] : none;
        char buf[512];
        const double herr = i == 0 ? NAN : 100 * histogram_l1(ref_p, e.solid_angle.p);
        auto ours = [](double v) {
          char b[32];
          std::snprintf(b, sizeof b, std::isnan(v) ? "–" : "%.2f", v);
          return std::string(b);
        };
        auto theirs = [](const std::string& s) { return s.empty() ? std::string("–") : s; };
        std::snprintf(buf, sizeof buf, "| %s | %zu | %s / %s | %s / %s | %s / %s | %s / %s |\n", name.c_str(),
                        p.spheres.size(), ours(100 * e.z_max).c_str(), theirs(pp[0]).c_str(),
                        ours(100 * e.solid_angle.z_mean).c_str(), theirs(pp[1]).c_str(),
                        ours(100 * e.solid_angle.z_median).c_str(), theirs(pp[2]).c_str(), ours(herr).c_str(),
                        theirs(pp[3]).c_str());
        md << buf;
        std::snprintf(buf, sizeof buf, "%s,%s,%zu,%.6f,%.6f,%.6f,%s,%s,%s,%s,%s\n", name.c_str(), a->files[i].c_str(),
                        p.spheres.size(), 100 * e.z_max, 100 * e.solid_angle.z_mean, 100 * e.solid_angle.z_median,
                        std::isnan(herr) ? "" : std::to_string(herr).c_str(), pp[0].c_str(), pp[1].c_str(),
                        pp[2].c_str(), pp[3].c_str());
        csv << buf;
      }
      if (!a->csv.empty()) write_file_atomic(a->csv, csv.str());
      write_result(a->format == "md" ? md.str() : csv.str(), a->output);
      return 0;
    };
  });
}

}  // namespace qsphere::cli
