// `qsphere optimize` (statistically similar irregular particles, the paper's section 3: the
// search is optimize/shape_optimizer) and `qsphere table1` (the paper's Table 1 recomputed from
// files). Normalised units (R = 1). Thread-safety: single-threaded CLI; SIGINT/SIGTERM only set
// an atomic flag (StopOnSignal).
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
#include "geometry/error.hpp"
#include "geometry/exact_statistics.hpp"
#include "geometry/particle_io.hpp"
#include "geometry/version.hpp"
#include "geometry/particle_geometry.hpp"
#include "optimize/heuristic_random.hpp"
#include "optimize/shape_checkpoint.hpp"
#include "optimize/shape_optimizer.hpp"
#include "tools/commands.hpp"

namespace qsphere::cli {

namespace {

struct OptimizeArgs {
  std::string reference, output, checkpoint, match = "depth", scene;
  std::size_t n = 160;
  std::uint64_t seed = 1, rays = 0, rays_start = 0, max_evals = 0, stall = 0, refresh = 1000, starts = 1;
  int bins = 20;
  double contact_weight = 1;
  std::uint64_t contact_directions = 100000;
  double max_seconds = 10, target = 0, r_min = 0, r_max = 0, sink_max = 0, threshold = 5e-4;
  bool free_directions = false;
};

}  // namespace

void add_optimize(CLI::App& app, const GlobalOptions& g, Action& action) {
  auto* cmd = app.add_subcommand("optimize", "irregular particle whose depth histogram matches a reference");
  cmd->footer(
      "Heuristic random optimisation (Li & Rhinehart 1998) with threshold accepting (Dueck &\n"
      "Scheuer 1990) of N subspheres on the rays through a Fibonacci grid: radius R_k and sink\n"
      "s_k = R - |X_k| - R_k per subsphere (and a tangential offset with --free-directions), goal\n"
      "g = sum_j |p_ref,j - p_j| on the reference's --bins equal bins over [0, z_max,ref] (solid-\n"
      "angle measure; p_ref exact, p from training directions: a randomly rotated Fibonacci set\n"
      "redrawn every --refresh evaluations, so the search cannot overfit one set, growing from\n"
      "--rays-start to --rays over the budget). A trial up to T worse is accepted, T falling from\n"
      "--threshold to 0 over the budget. Defaults: R_k in [0.5, 1.5] r_c, r_c = r_ref sqrt(N_ref/N);\n"
      "s_k in [0, 2 depth_ref]. Constraints: inside and touching the envelope and no dent deeper\n"
      "than r_min (each trial); no hole, cliff or overhang (exact, for each trial that could be\n"
      "accepted); the final particle's radial graph is checked. The histogram error is reported on\n"
      "the training rays and, held out, exactly (100 g %). Ctrl-C/SIGTERM with --checkpoint saves\n"
      "the state; the same command resumes it.\n"
      "--match contact|both aims at what the wall sees instead (or as well): g_contact = W1(F_max)/\n"
      "mean F_max,ref + W1(T_c)/mean T_c,ref + KS(F_max) + |P_multi - P_multi,ref| of the single-\n"
      "contact predictions (qsphere support) on --contact-directions directions of the --scene's\n"
      "orientation measure (W1: the L1 distance of the CDFs; KS: their largest difference); both\n"
      "minimises g_depth + W g_contact (W: --contact-weight). The scene's mass model must not\n"
      "depend on the shape (not solid). meta.contact holds the terms, held out exactly.");
  auto a = std::make_shared<OptimizeArgs>();
  cmd->add_option("--reference", a->reference, "reference particle file")->required();
  cmd->add_option("--n", a->n, "number of subspheres")->capture_default_str()->check(in_range(4, 100000));
  cmd->add_option("--seed", a->seed, "random seed (written into the output)")->capture_default_str();
  cmd->add_option("--bins", a->bins, "histogram bins")->capture_default_str()->check(in_range(2, 1000));
  cmd->add_option("--rays", a->rays, "training directions at the end of the budget (0: 400000)")
      ->capture_default_str()
      ->check(in_range(std::uint64_t(0), std::uint64_t(100000000)));
  cmd->add_option("--rays-start", a->rays_start, "training directions at the start (0: 50000, at most --rays)")
      ->capture_default_str()
      ->check(in_range(std::uint64_t(0), std::uint64_t(100000000)));
  cmd->add_option("--threshold", a->threshold, "initial acceptance threshold in goal units (0: greedy)")
      ->capture_default_str()
      ->check(in_range(0.0, 1.0));
  cmd->add_option("--max-evals", a->max_evals, "evaluation budget (0: none)")->capture_default_str();
  cmd->add_option("--max-seconds", a->max_seconds, "time budget (0: none)")->capture_default_str();
  cmd->add_option("--target", a->target, "stop when the training goal g is at most this")->capture_default_str();
  cmd->add_option("--stall", a->stall, "stop after this many evaluations without improvement (0: off)")->capture_default_str();
  cmd->add_option("--refresh", a->refresh, "redraw the training rays every this many evaluations (0: never)")->capture_default_str();
  cmd->add_option("--r-min", a->r_min, "lower radius bound /R (0: default)")->capture_default_str();
  cmd->add_option("--r-max", a->r_max, "upper radius bound /R (0: default)")->capture_default_str();
  cmd->add_option("--sink-max", a->sink_max, "upper bound of s_k /R (0: default)")->capture_default_str();
  cmd->add_flag("--free-directions", a->free_directions, "allow a tangential displacement of each centre");
  cmd->add_option("--starts", a->starts,
                  "independent chains under a time budget, sharing the threads; the exactly closest result is kept")
      ->capture_default_str()->check(in_range(1, 64));
  cmd->add_option("--match", a->match, "goal: depth (the paper's histogram) | contact (the wall's view) | both")
      ->capture_default_str()->check(CLI::IsMember({"depth", "contact", "both"}));
  cmd->add_option("--scene", a->scene, "impact scene (TOML) of the contact goal: materials, v0, mass, rotation, orientations");
  cmd->add_option("--contact-weight", a->contact_weight, "W of g_depth + W g_contact (--match both)")->capture_default_str();
  cmd->add_option("--contact-directions", a->contact_directions, "training directions of the contact goal")
      ->capture_default_str()->check(in_range(std::uint64_t(1000), std::uint64_t(2000000)));
  cmd->add_option("--checkpoint", a->checkpoint, "state file for interrupt and resume");
  cmd->add_option("-o,--output", a->output, "output particle file")->required();
  cmd->callback([a, &g, &action] {
    action = [a, &g] {
      if (a->max_evals == 0 && a->max_seconds <= 0 && a->stall == 0 && a->target <= 0)
        throw InputError("--max-evals", "", "give at least one stopping rule (evaluations, seconds, stall or target)");
      // SIGINT/SIGTERM from the first instruction on only set the stop flag: one during the
      // set-up stops the search before its first evaluation, so the command always ends with a
      // clean code (130 and a checkpoint if asked for), never by the signal.
      const StopOnSignal stop;
      const bool contact = a->match != "depth";
      if (contact && a->scene.empty()) throw InputError("--scene", "", "--match " + a->match + " needs an impact scene");
      if (!contact && !a->scene.empty()) throw InputError("--scene", "", "only with --match contact or both");
      if (a->match != "both" && a->contact_weight != 1) throw InputError("--contact-weight", "", "only with --match both");
      if (!(a->contact_weight >= 0 && std::isfinite(a->contact_weight)))
        throw InputError("--contact-weight", "", "must be finite and >= 0");
      const EmbreeDevice device;
      const ParticleFile rf = read_particle(a->reference);
      const ParticleGeometry ref(normalised(rf.particle), device, a->reference);
      optimize::ShapeOptimizeOptions o;
      o.shape.n = a->n;
      o.shape.rays = a->rays ? a->rays : optimize::default_training_rays(a->n);
      if (o.shape.rays < 1000) throw InputError("--rays", "", "at least 1000 training directions");
      o.shape.rays_start = a->rays_start ? a->rays_start : std::min(o.shape.rays, optimize::default_start_rays(a->n));
      if (o.shape.rays_start < 1000) throw InputError("--rays-start", "", "at least 1000 training directions");
      if (o.shape.rays_start > o.shape.rays) throw InputError("--rays-start", "", "must not exceed --rays");
      o.shape.r_min = a->r_min;
      o.shape.r_max = a->r_max;
      o.shape.sink_max = a->sink_max;
      o.shape.free_directions = a->free_directions;
      o.seed = a->seed;
      o.max_evals = a->max_evals;
      o.max_seconds = a->max_seconds;
      o.target = a->target;
      o.stall = a->stall;
      o.refresh = a->refresh;
      o.starts = a->starts;
      o.threshold = a->threshold;
      const optimize::ReferenceHistogram h = optimize::reference_histogram(ref, a->bins);
      const optimize::ShapeBounds b = optimize::shape_bounds(h, o.shape);
      if (contact) {
        const dem::Scene scene = dem::load_scene(a->scene);
        o.contact = optimize::contact_match(scene, ref.normalised(), h, o.shape,
                                            a->match == "both" ? optimize::Match::both : optimize::Match::contact,
                                            a->contact_weight, a->contact_directions);
      }
      // The run's identity: a checkpoint resumes only the run that wrote it.
      nlohmann::json params = {{"n", a->n}, {"bins", a->bins}, {"rays", o.shape.rays},
                                     {"rays_start", o.shape.rays_start}, {"refresh", a->refresh},
                                     {"threshold", a->threshold},
                                     {"r_min", b.r_min}, {"r_max", b.r_max},
                                     {"sink_max", b.sink_max}, {"free_directions", a->free_directions},
                                     {"reference", particle_to_json(rf)}};
      if (contact) {  // a depth run's identity is today's
        params["match"] = a->match;
        params["scene"] = read_text(a->scene);
        params["contact_weight"] = a->contact_weight;
        params["contact_directions"] = a->contact_directions;
      }
      std::optional<optimize::ShapeCheckpoint> resume;
      const optimize::CheckpointIdentity identity{params, a->seed, kVersion};
      if (!a->checkpoint.empty() && std::filesystem::exists(a->checkpoint)) {
        const optimize::CheckpointFile saved = optimize::parse_checkpoint(read_text(a->checkpoint), a->checkpoint);
        optimize::require_same_run(saved, identity, a->checkpoint);
        resume = saved.checkpoint;
      }
      Progress bar("optimize N=" + std::to_string(a->n), g);
      o.progress = [&bar](double f) { bar.update(std::uint64_t(1000 * f), 1000); };
      o.stop = &stop.flag();
      const optimize::ShapeOptimizeResult r = optimize::optimize_shape(h, o, resume ? &*resume : nullptr, device);
      if (r.interrupted) {
        if (a->checkpoint.empty()) {
          std::fprintf(stderr, "qsphere: interrupted; nothing written (use --checkpoint to resume)\n");
        } else {
          write_file_atomic(a->checkpoint, optimize::checkpoint_json({identity, r.checkpoint}));
          std::fprintf(stderr, "qsphere: interrupted after %llu evaluations; state saved to %s\n",
                       (unsigned long long)r.checkpoint.state.evals, a->checkpoint.c_str());
        }
        return 130;
      }
      ParticleFile out;
      out.particle = r.particle;
      const ExactProfile& e = r.heldout;
      double rmin = INFINITY;
      for (const auto& s : out.particle.spheres) rmin = std::min(rmin, s.radius);
      out.meta = {{"generator", "hro-shape"},
                  {"parameters", {{"n", a->n}, {"bins", a->bins}, {"rays", r.rays}, {"rays_start", r.rays_start},
                                  {"refresh", a->refresh}, {"threshold", a->threshold},
                                  {"r_min", r.r_min}, {"r_max", r.r_max}, {"sink_max", r.sink_max},
                                  {"free_directions", a->free_directions}, {"max_evals", a->max_evals},
                                  {"max_seconds", a->max_seconds}, {"target", a->target}, {"stall", a->stall},
                                  {"starts", r.starts}, {"chosen_start", r.chosen_start}, {"run_seed", r.run_seed}}},
                  {"reference", a->reference},
                  {"bin_edges", h.edges},
                  {"p_reference", h.p},
                  {"seed", a->seed},
                  {"rng", optimize::kHroGenerator},
                  {"goal", r.state.goal},
                  {"histogram_error_training_percent", 100 * r.state.goal},
                  {"histogram_error_heldout_percent", 100 * r.heldout_error},
                  {"heldout_method", "exact band areas (profile --exact)"},
                  {"z_max", e.z_max},
                  {"z_mean", e.solid_angle.z_mean},
                  {"z_median", e.solid_angle.z_median},
                  {"radial_graph", e.graph.radial_graph},
                  {"dent_within_radii", e.z_max <= rmin},
                  {"evaluations", r.state.evals},
                  {"accepted", r.state.accepted},
                  {"stop_reason", r.stop_reason},
                  {"evaluations_all_starts", r.evaluations_all_starts},
                  {"time_s", r.time_s},
                  {"version", kVersion}};
      if (contact) {
        const optimize::ContactReference& cr = o.contact->reference;
        const optimize::ContactHeldOut& ch = *r.contact_heldout;
        out.meta["histogram_error_training_percent"] = 100 * r.training_depth;
        out.meta["match"] = a->match;
        out.meta["scene"] = a->scene;
        out.meta["parameters"]["match"] = a->match;
        out.meta["parameters"]["contact_weight"] = a->contact_weight;
        out.meta["parameters"]["contact_directions"] = a->contact_directions;
        out.meta["contact"] = {
            {"goal_training", r.training_contact},
            {"goal_heldout", ch.goal},
            {"definition", "W1(F_max)/mean F_max,ref + W1(T_c)/mean T_c,ref + KS(F_max) + |P_multi - P_multi,ref|, single-contact predictions"},
            {"heldout_method", "exact support regions (qsphere support --exact), distributions on the goal's grids"},
            {"measure", to_string(o.contact->options.measure)},
            {"f_max_mean", ch.f_mean}, {"t_contact_mean", ch.t_mean}, {"multi_contact_probability", ch.multi},
            {"f_max_mean_rel_diff", ch.f_mean_rel}, {"t_contact_mean_rel_diff", ch.t_mean_rel},
            {"ks_f_max", ch.ks_f}, {"ks_t_contact", ch.ks_t},
            {"reference", {{"f_max_mean", cr.f_mean}, {"t_contact_mean", cr.t_mean}, {"multi_contact_probability", cr.multi}}},
            {"units", "N, s"}};
      }
      write_file_atomic(a->output, particle_to_json(out));
      if (!a->checkpoint.empty()) std::filesystem::remove(a->checkpoint);
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "wrote %s: N = %zu, histogram error %.3f %% held out (exact), %.3f %% on the training rays;\n"
                    "z_max %.5f, z_mean %.5f, z_median %.5f; %llu evaluations (%llu accepted) in %.1f s, stopped on %s%s\n",
                    a->output.c_str(), a->n, 100 * r.heldout_error, 100 * r.training_depth, e.z_max, e.solid_angle.z_mean,
                    e.solid_angle.z_median, (unsigned long long)r.state.evals, (unsigned long long)r.state.accepted,
                    r.time_s, r.stop_reason.c_str(), e.graph.radial_graph ? "" : ("\nwarning: " + e.graph.summary()).c_str());
      write_stdout(buf);
      if (contact) {
        const optimize::ContactHeldOut& ch = *r.contact_heldout;
        std::snprintf(buf, sizeof buf,
                      "contact goal %.5f held out (exact), %.5f training; predicted F_max %+.3f %%, T_c %+.3f %%, "
                      "multi-contact %.4f (reference %.4f), KS(F_max) %.4f\n",
                      ch.goal, r.training_contact, 100 * ch.f_mean_rel, 100 * ch.t_mean_rel, ch.multi,
                      o.contact->reference.multi, ch.ks_f);
        write_stdout(buf);
      }
      return 0;
    };
  });
}

void add_table1(CLI::App& app, const GlobalOptions&, Action& action) {
  auto* cmd = app.add_subcommand("table1", "the paper's Table 1, recomputed from particle files");
  cmd->footer(
      "Columns: N, z_max, z_mean and z_median (x1e-2 R, exact), and the histogram error 100 g %\n"
      "against the first file (the reference), exact, on its bins (--bins, or the bin edges stored\n"
      "by `optimize` in the second file). The paper's published values (data/paper/table1.csv) are\n"
      "printed beside ours.");
  struct Args {
    std::vector<std::string> files;
    std::string format = "md", paper = std::string(QSPHERE_DATA_DIR) + "/paper/table1.csv", csv, names, output;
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
      for (const auto& f : a->files) pf.push_back(read_particle(f));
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
