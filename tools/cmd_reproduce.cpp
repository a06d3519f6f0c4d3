// `qsphere reproduce`: the paper's study end to end — reference, optimised particles a–d, exact
// statistics, meshes, clump files, renders, impact ensembles, Tables 1–2, figures and a report —
// declared as a plan (tools/study/study_plan.hpp) whose steps run this executable's subcommands, the
// plot script, or in-process code (the sphere, Table 2, the report). Units as the subcommands'.
// Thread-safety: single-threaded driver.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tbb/info.h>

#include "dem/scene.hpp"
#include "geometry/base/counter_rng.hpp"
#include "geometry/base/error.hpp"
#include "geometry/model/particle_io.hpp"
#include "tools/study/data_dir.hpp"
#include "dem/impact_summary.hpp"
#include "tools/cmd_reproduce.hpp"
#include "tools/study/study_report.hpp"
#include "tools/study/study_plan.hpp"
#include "tools/study/study_realisations.hpp"
#include "geometry/base/json_text.hpp"

namespace qsphere::cli {

namespace fs = std::filesystem;

namespace {

struct Sample {
  std::string name, label;
  std::size_t n;
};

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The study's three modelling questions, each asked as the opposite of the scene's own choice.
std::vector<StudyVariant> study_variants(const dem::Scene& s) {
  using V = StudyVariant;
  std::vector<V> v;
  if (s.orientation == dem::OrientationSampling::paper_angles)
    v.push_back({V::orientation, "reference-uniform", "orientations uniform (Haar)", {"--orientation", "uniform"}, false});
  else
    v.push_back({V::orientation, "reference-paper-angles", "orientations paper-angles", {"--orientation", "paper-angles"}, false});
  if (s.mass_model == dem::MassModel::enveloping_sphere)
    v.push_back({V::mass, "reference-solid", "mass and inertia of the solid (exact)", {"--mass", "solid"}, true});
  else
    v.push_back({V::mass, "reference-enveloping-sphere", "mass and inertia of the enveloping sphere", {"--mass", "enveloping-sphere"}, true});
  if (s.effects.rotation != dem::Rotation::none)
    v.push_back({V::rotation, "reference-no-rotation", "rotation off", {"--rotation", "none"}, true});
  else
    v.push_back({V::rotation, "reference-isotropic-rotation", "rotation on (isotropic)", {"--rotation", "isotropic"}, true});
  return v;
}


// Table 2: mean F_max and T_c with 95 % confidence intervals and mean contacts, paper beside ours.
std::pair<std::string, std::string> table2(const fs::path& out, const std::vector<Sample>& samples, const fs::path& paper_csv) {
  std::map<std::string, std::pair<std::string, std::string>> paper;  // sample → (F_max, T_c)
  const CsvTable published(read_text(paper_csv), paper_csv.string());
  for (std::size_t i = 0; i < published.rows(); ++i)
    paper[published.cell(i, "sample")] = {published.cell(i, "f_max_N"), published.cell(i, "t_contact_us")};
  std::ostringstream md, csv;
  md << "| sample | N | F_max (N) ours ± 95 % CI | F_max paper | T_c (µs) ours ± 95 % CI | T_c paper | contacts (max at one instant), mean | impacts |\n"
     << "|---|---:|---:|---:|---:|---:|---:|---:|\n";
  csv << "sample,n,f_max_mean,f_max_ci95,f_max_paper,t_contact_us_mean,t_contact_us_ci95,t_contact_us_paper,contacts_max_mean,impacts\n";
  for (const auto& s : samples) {
    const dem::ImpactSummaryFile sum = dem::read_impact_summary((out / "impacts" / s.name / "summary.json").string());
    const dem::SummaryStatistic F = sum.statistic("f_max"), T = sum.statistic("t_contact");
    const double f = F.mean, fc = F.ci95, t = 1e6 * T.mean, tc = 1e6 * T.ci95, c = sum.statistic("contacts_max").mean;
    const std::uint64_t n = F.n;
    const auto p = paper.count(s.name) ? paper[s.name] : std::pair<std::string, std::string>{"–", "–"};
    md << "| " << s.label << " | " << s.n << " | " << fmt("%.3f", f) << " ± " << fmt("%.3f", fc) << " | " << p.first << " | "
       << fmt("%.3f", t) << " ± " << fmt("%.3f", tc) << " | " << p.second << " | " << fmt("%.3f", c) << " | " << n << " |\n";
    csv << s.name << "," << s.n << "," << format_double(f) << "," << format_double(fc) << "," << (p.first == "–" ? "" : p.first) << ","
        << format_double(t) << "," << format_double(tc) << "," << (p.second == "–" ? "" : p.second) << "," << format_double(c) << "," << n << "\n";
  }
  return {md.str(), csv.str()};
}

}  // namespace

void add_reproduce(CLI::App& app, const GlobalOptions& g, Action& action) {
  auto* cmd = app.add_subcommand("reproduce", "the paper's whole study: particles, statistics, impacts, tables, figures, report");
  cmd->footer(
      "Steps (each prints what it did and how long it took): the reference particle (N = 300,\n"
      "R_k = 0.2R, depth 0.05R); particles a-d (N = 160, 100, 80, 40) optimised against it; their\n"
      "exact depth statistics, support statistics with the scene's single-contact predictions,\n"
      "meshes (PLY, STL), clump files (xyzr, LIGGGHTS) and renders; impact\n"
      "ensembles for the reference, a-d and the perfect sphere, plus the reference with each of\n"
      "three of the scene's choices reversed (orientations uniform <-> paper-angles, mass\n"
      "enveloping-sphere <-> solid, rotation on <-> off); Tables 1-2; figures (matplotlib);\n"
      "report.md. The scene must sample its orientations and use a mass model, not given values.\n"
      "The steps form a plan: each starts once the steps writing its inputs are done, --jobs at a\n"
      "time (each child with threads/jobs threads). A step is skipped when the content hash of its\n"
      "inputs and parameters (recorded in OUT/.steps/) is unchanged, so changing only --impacts\n"
      "reruns only the impacts and what depends on them. Outputs are written atomically; an\n"
      "interrupted run leaves none half-written. With --optimize-evals the whole study is the same\n"
      "bytes on any machine, at any --threads and --jobs (wall-time fields aside); a time budget\n"
      "(--optimize-seconds) makes the particles depend on the machine's speed. Under mpirun or\n"
      "srun rank 0 runs the plan and every rank runs steps (--jobs at a time each, with its own\n"
      "threads) in a directory all ranks share; the bytes are a single process's.\n"
      "With --realisations R > 1, R particles per sample: particles/<s>-<r>.json and impacts/<s>-<r>/\n"
      "for s in reference, a-d and r = 1..R (r = 1 is the study above, also under its own names; the\n"
      "optimisation reference stays particles/reference.json = reference-1), seeds of realisation\n"
      "r >= 2 hashed from --seed and r (written in each particle file), every ensemble on --seed's\n"
      "orientations; then Table 3 (table3.md, table3.csv), realisations.json (analysis of variance\n"
      "across a-d, trend with N, realisations needed), Fig. 9 and the report's section 6.\n"
      "Impact-equivalent particles a*-d* (same N, optimize --match both --contact-weight\n"
      "--equivalent-weight against the scene, same budget): particles/<s>-star.json, their exact\n"
      "profiles, supports and impacts, rows in Tables 1-2 and the report's last section.");
  struct Args {
    std::string scene = (data_dir() / "scenes/paper.toml").string(), out;
    std::uint64_t impacts = 10000, seed = 1, rays = 0, optimize_evals = 0, realisations = 1;
    double optimize_seconds = 10, equivalent_weight = 1;
    int jobs = 0;
    bool no_plots = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--scene", a->scene, "impact scene (TOML)")->capture_default_str();
  cmd->add_option("--impacts", a->impacts, "impacts per particle")->capture_default_str()->check(in_range(2, 10000000));
  cmd->add_option("--seed", a->seed, "seed of the reference, the optimiser and the orientations")->capture_default_str();
  auto* secs = cmd->add_option("--optimize-seconds", a->optimize_seconds, "time budget per optimised particle")
                   ->capture_default_str()->check(in_range(0.5, 36000.0));
  cmd->add_option("--optimize-evals", a->optimize_evals,
                  "evaluation budget per optimised particle instead of a time budget: the same bytes on any machine, at any --threads and --jobs")
      ->check(in_range(std::uint64_t(1), std::uint64_t(1000000000)))->excludes(secs);
  cmd->add_option("--jobs", a->jobs, "steps run at once, each child with threads/jobs threads (0: one per thread)")
      ->capture_default_str()->check(in_range(0, 64));
  cmd->add_option("--realisations", a->realisations, "independently made particles per sample (1: the study as it was)")
      ->capture_default_str()->check(in_range(1, 1000));
  cmd->add_option("--rays", a->rays, "optimiser training directions (0: the optimiser's default for each N)")->capture_default_str()->check(in_range(0, 100000000));
  cmd->add_option("--equivalent-weight", a->equivalent_weight,
                  "contact weight W of the impact-equivalent particles a*-d* (optimize --match both; 0: none)")
      ->capture_default_str()->check(in_range(0.0, 1e6));
  cmd->add_flag("--no-plots", a->no_plots, "skip the matplotlib figures");
  cmd->add_option("-o,--output", a->out, "output directory")->required();
  cmd->callback([a, &g, &action] {
    action = [a, &g] {
      const auto t_start = std::chrono::steady_clock::now();
      const fs::path out = a->out, data = data_dir();
      if (!fs::exists(a->scene)) throw InputError(a->scene, "", "scene file not found");
      const dem::Scene scene = dem::load_scene(a->scene);
      // The study varies the orientation sampling (under --seed) and the mass model itself.
      if (!scene.orientation_file.empty())
        throw InputError(a->scene, "impacts.orientation_file", "reproduce samples orientations itself: give impacts.orientation");
      if (scene.mass_model == dem::MassModel::given || scene.mass_model == dem::MassModel::shape)
        throw InputError(a->scene, "particle.mass", std::string("reproduce runs five particles: \"") + dem::name(scene.mass_model) +
                                                        "\" mass properties fit only one");
      const std::vector<StudyVariant> variants = study_variants(scene);
      for (const char* d : {"particles", "profiles", "supports", "meshes", "clumps", "figures", "impacts"}) fs::create_directories(out / d);
      StudyPlan plan;
      // A child step running `args`: a qsphere subcommand, or `program`.
      auto child = [&](std::string name, std::vector<std::string> args, std::vector<fs::path> inputs,
                       std::vector<fs::path> outputs, fs::path stdout_to = {}, std::string program = {}) {
        plan.add(child_step(std::move(name), std::move(args), std::move(inputs), std::move(outputs), std::move(stdout_to),
                            std::move(program)));
      };
      auto local = [&](std::string name, std::vector<fs::path> inputs, std::string params, std::vector<fs::path> outputs,
                       std::function<std::map<fs::path, std::string>()> make) {
        plan.add(local_step(std::move(name), std::move(inputs), std::move(params), std::move(outputs), std::move(make)));
      };
      const std::string seed = std::to_string(a->seed);
      const fs::path ref = out / "particles/reference.json", sphere = out / "particles/sphere.json";
      child("reference", {"generate", "regular", "--n", "300", "--radius", "0.2", "--depth", "0.05", "--seed", seed, "-o", ref.string()}, {}, {ref});
      local("sphere", {data / "particles/sphere.json"}, "", {sphere}, [&] {
        return std::map<fs::path, std::string>{{sphere, read_text(data / "particles/sphere.json")}};
      });
      // The budget of each optimisation: evaluations (deterministic) or seconds.
      const std::vector<std::string> budget =
          a->optimize_evals ? std::vector<std::string>{"--max-evals", std::to_string(a->optimize_evals), "--max-seconds", "0"}
                            : std::vector<std::string>{"--max-seconds", format_double(a->optimize_seconds)};
      const std::vector<Sample> optimised = {{"a", "a", 160}, {"b", "b", 100}, {"c", "c", 80}, {"d", "d", 40}};
      for (const auto& s : optimised) {
        const fs::path p = out / "particles" / (s.name + ".json");
        std::vector<std::string> args = {"optimize", "--reference", ref.string(), "--n", std::to_string(s.n), "--seed", seed,
                                         "--rays", std::to_string(a->rays)};
        args.insert(args.end(), budget.begin(), budget.end());
        args.insert(args.end(), {"-o", p.string()});
        child("optimize-" + s.name, args, {ref}, {p});
      }
      // Impact-equivalent particles a*–d*: the same N, aimed at what the wall sees as well.
      std::vector<Sample> stars;
      if (a->equivalent_weight > 0)
        for (const auto& s : optimised) stars.push_back({s.name + "-star", s.name + "*", s.n});
      for (const auto& s : stars) {
        const fs::path p = out / "particles" / (s.name + ".json");
        std::vector<std::string> args = {"optimize", "--reference", ref.string(), "--n", std::to_string(s.n), "--seed", seed,
                                         "--rays", std::to_string(a->rays), "--match", "both", "--contact-weight",
                                         format_double(a->equivalent_weight), "--scene", a->scene};
        args.insert(args.end(), budget.begin(), budget.end());
        args.insert(args.end(), {"-o", p.string()});
        child("optimize-" + s.name, args, {ref, a->scene}, {p});
      }
      std::vector<Sample> particles = {{"reference", "reference", 300}};
      particles.insert(particles.end(), optimised.begin(), optimised.end());
      // Exact profiles, on the reference's z range for a common p(z) axis: the range is read when
      // the step becomes ready, from the reference's profile (an input of the step).
      const fs::path ref_profile = out / "profiles/reference.json";
      child("profile-reference", {"profile", ref.string(), "--exact", "--json", "--bins", "20", "-o", ref_profile.string()}, {ref},
            {ref_profile});
      // A sample's exact profile on the reference's range, and its support under the scene.
      auto profile = [&](const std::string& name) {
        const fs::path p = out / "particles" / (name + ".json"), prof = out / "profiles" / (name + ".json");
        PlanStep st;
        st.name = "profile-" + name;
        st.inputs = {p, ref_profile};
        st.outputs = {prof};
        st.command = [p, prof, ref_profile] {
          const double zmax = parse_json(read_text(ref_profile.string()))["z_max"];
          return std::vector<std::string>{"profile", p.string(), "--exact", "--json", "--bins", "20", "--range", "0",
                                          format_double(zmax), "-o", prof.string()};
        };
        plan.add(std::move(st));
      };
      auto support = [&](const std::string& name) {
        const fs::path p = out / "particles" / (name + ".json"), sup = out / "supports" / (name + ".json");
        child("support-" + name, {"support", p.string(), "--scene", a->scene, "--json", "-o", sup.string()}, {p, a->scene}, {sup});
      };
      for (const auto& s : particles) {
        const fs::path p = out / "particles" / (s.name + ".json");
        if (s.name != "reference") profile(s.name);
        support(s.name);
        for (const char* ext : {"ply", "stl"}) {
          const fs::path m = out / "meshes" / (s.name + "." + ext);
          child("mesh-" + s.name + "-" + ext, {"mesh", p.string(), "-o", m.string()}, {p}, {m});
        }
        for (const char* f : {"xyzr", "liggghts"}) {
          const fs::path c = out / "clumps" / (s.name + "." + f);
          // The scene's density for the masses (a scene with mass = "given" has none: per unit density).
          std::vector<std::string> args = {"export", p.string(), "--format", f, "--scale", format_double(scene.scale), "-o", c.string()};
          if (scene.particle.density > 0) args.insert(args.end() - 2, {"--density", format_double(scene.particle.density)});
          child("clump-" + s.name + "-" + f, args, {p}, {c});
        }
        const fs::path img = out / "figures" / ("render_" + s.name + ".png");
        child("render-" + s.name, {"render", p.string(), "--colour", s.name == "reference" ? "depth" : "radius", "--size", "600", "-o", img.string()},
              {p}, {img});
      }
      for (const auto& s : stars) profile(s.name), support(s.name);
      // Impact ensembles.
      std::vector<Sample> impacted = particles;
      impacted.push_back({"sphere", "sphere", 1});
      const std::string count = std::to_string(a->impacts);
      auto impact = [&](const std::string& name, const fs::path& particle, std::vector<std::string> extra) {
        const fs::path dir = out / "impacts" / name;
        std::vector<std::string> args = {"impact", a->scene, "--particle", particle.string(), "--impacts", count, "--seed", seed, "-o", dir.string()};
        args.insert(args.end(), extra.begin(), extra.end());
        child("impact-" + name, args, {a->scene, particle}, {dir / "impacts.csv", dir / "summary.json"});
      };
      for (const auto& s : impacted) impact(s.name, out / "particles" / (s.name + ".json"), {});
      for (const auto& v : variants) impact(v.dir, ref, v.args);
      for (const auto& s : stars) impact(s.name, out / "particles" / (s.name + ".json"), {});
      // Realisations: r = 1 is the study's own particles (copied under the realisation names),
      // r ≥ 2 new ones from hashed seeds; every ensemble on the study's orientations (--seed).
      const std::size_t R = a->realisations;
      std::vector<fs::path> realisation_summaries;
      auto copy_step = [&](const std::string& name, const fs::path& from, const fs::path& to) {
        local(name, {from}, "", {to}, [from, to] { return std::map<fs::path, std::string>{{to, read_text(from)}}; });
      };
      for (std::size_t r = 1; R > 1 && r <= R; ++r) {
        const std::string tag = "-" + std::to_string(r);
        const std::string seed_r = r == 1 ? seed : std::to_string(counter_bits(a->seed, 0x7265616c6973ULL, r) >> 32);
        for (const auto& s : particles) {
          const fs::path p = out / "particles" / (s.name + tag + ".json");
          if (r == 1) {
            copy_step("realisation-" + s.name + tag, out / "particles" / (s.name + ".json"), p);
          } else if (s.name == "reference") {
            child("reference" + tag, {"generate", "regular", "--n", "300", "--radius", "0.2", "--depth", "0.05", "--seed", seed_r, "-o", p.string()},
                  {}, {p});
          } else {
            std::vector<std::string> args = {"optimize", "--reference", ref.string(), "--n", std::to_string(s.n), "--seed", seed_r,
                                             "--rays", std::to_string(a->rays)};
            args.insert(args.end(), budget.begin(), budget.end());
            args.insert(args.end(), {"-o", p.string()});
            child("optimize-" + s.name + tag, args, {ref}, {p});
          }
          impact(s.name + tag, p, {});
          realisation_summaries.push_back(out / "impacts" / (s.name + tag) / "summary.json");
        }
      }
      if (R > 1) {
        std::vector<RealisationSample> rs;
        for (const auto& s : particles) rs.push_back({s.name, s.n});
        std::vector<fs::path> in = realisation_summaries;
        in.push_back(out / "impacts/sphere/summary.json");
        local("realisations", in, std::to_string(R), {out / "table3.md", out / "table3.csv", out / "realisations.json"},
              [out, rs, R] { return realisation_tables(out, rs, R); });
      }
      // Tables.
      std::vector<std::string> t1 = {"table1"};
      std::vector<fs::path> t1_in = {data / "paper/table1.csv"};
      std::vector<Sample> tabled = particles;
      tabled.insert(tabled.end(), stars.begin(), stars.end());
      std::string names;
      for (const auto& s : tabled) {
        t1.push_back((out / "particles" / (s.name + ".json")).string());
        t1_in.push_back(out / "particles" / (s.name + ".json"));
        names += (names.empty() ? "" : ",") + s.label;
      }
      t1.insert(t1.end(), {"--names", names, "--format", "md", "--csv", (out / "table1.csv").string()});
      child("table1", t1, t1_in, {out / "table1.md", out / "table1.csv"}, out / "table1.md");
      std::vector<fs::path> t2_in = {data / "paper/table2.csv"};
      std::vector<Sample> impacted_and_stars = impacted;
      impacted_and_stars.insert(impacted_and_stars.end(), stars.begin(), stars.end());
      for (const auto& s : impacted_and_stars) t2_in.push_back(out / "impacts" / s.name / "summary.json");
      local("table2", t2_in, "", {out / "table2.md", out / "table2.csv"}, [&] {
        const auto [md, csv] = table2(out, impacted_and_stars, data / "paper/table2.csv");
        return std::map<fs::path, std::string>{{out / "table2.md", md}, {out / "table2.csv", csv}};
      });
      // Figures.
      if (!a->no_plots) {
        const fs::path script = data.parent_path() / "tools/plot_study.py";
        std::vector<fs::path> in = {script, ref_profile};
        for (const auto& s : particles)
          if (s.name != "reference") in.push_back(out / "profiles" / (s.name + ".json"));
        for (const auto& s : impacted) in.push_back(out / "impacts" / s.name / "impacts.csv");
        for (const auto& s : particles) in.push_back(out / "figures" / ("render_" + s.name + ".png"));
        for (const auto& s : particles) in.push_back(out / "supports" / (s.name + ".json"));
        std::vector<const char*> names = {"fig2b_reference_pz", "fig3_particles", "fig4_pz", "fig5_contacts", "fig6_fmax", "fig7_tc", "fig8_contact"};
        if (R > 1) {  // the script draws Fig. 9 when realisations.json is there
          in.push_back(out / "realisations.json");
          names.push_back("fig9_realisations");
        }
        std::vector<fs::path> figs;
        for (const char* f : names)
          for (const char* e : {".png", ".svg"}) figs.push_back(out / "figures" / (std::string(f) + e));
        child("plots", {script.string(), out.string()}, in, figs, {}, "/usr/bin/python3");
      }
      // Report.
      std::vector<fs::path> rep_in = {out / "table1.md", out / "table2.md", data / "paper/table1.csv", data / "paper/table2.csv"};
      std::vector<std::string> impact_dirs;
      for (const auto& s : impacted) impact_dirs.push_back(s.name);
      for (const auto& v : variants) impact_dirs.push_back(v.dir);
      for (const auto& d : impact_dirs)
        for (const char* f : {"summary.json", "impacts.csv"}) rep_in.push_back(out / "impacts" / d / f);
      for (const auto& s : particles) rep_in.push_back(out / "profiles" / (s.name + ".json"));
      for (const auto& s : particles) rep_in.push_back(out / "supports" / (s.name + ".json"));
      for (const auto& s : particles) rep_in.push_back(out / "particles" / (s.name + ".json"));
      rep_in.push_back(a->scene);
      if (R > 1) rep_in.insert(rep_in.end(), {out / "realisations.json", out / "table3.md"});
      std::vector<std::string> star_names;
      for (const auto& s : stars) {
        star_names.push_back(s.name);
        rep_in.insert(rep_in.end(), {out / "particles" / (s.name + ".json"), out / "impacts" / s.name / "impacts.csv",
                                     out / "impacts" / s.name / "summary.json", out / "supports" / (s.name + ".json")});
      }
      const std::string budget_text = a->optimize_evals ? std::to_string(a->optimize_evals) + " evaluations"
                                                        : format_double(a->optimize_seconds) + " s";
      const std::string rep_params = std::string(a->no_plots ? "no-plots" : "plots") + " " + a->scene + " " + seed + " " +
                                     count + " " + budget_text + (R > 1 ? " realisations " + std::to_string(R) : "");
      local("report", rep_in, rep_params, {out / "report.md"}, [&] {
        return std::map<fs::path, std::string>{
            {out / "report.md", study_report(out, a->scene, a->seed, a->impacts, budget_text, !a->no_plots, variants, R,
                                                   stars.empty() ? 0.0 : a->equivalent_weight)}};
      });
      const int threads = g.threads > 0 ? g.threads : tbb::info::default_concurrency();  // as the runner counts them
      run_plan(plan, {out, g.threads, a->jobs > 0 ? a->jobs : threads});
      const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      std::fprintf(stderr, "reproduce: %s complete in %.1f s (report.md)\n", out.c_str(), total);
      return 0;
    };
  });
}

}  // namespace qsphere::cli
