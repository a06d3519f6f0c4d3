// `qsphere pareto`: what it costs in depth similarity to impact like the reference. For each
// weight W an N-subsphere particle optimised for g_depth + W g_contact, its held-out depth error
// and its DEM impacts against the reference's on the same orientations (paired differences of
// the mean F_max and T_c, KS distance of the F_max distributions); a plan (tools/study/study_plan.hpp)
// of `optimize` and `impact` children and one in-process table-and-figure step. SI units, depth
// errors in % of the histogram. Thread-safety: single-threaded driver.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tbb/info.h>

#include "dem/ensemble.hpp"
#include "dem/scene.hpp"
#include "geometry/base/error.hpp"
#include "geometry/model/clump_io.hpp"
#include "geometry/model/particle_io.hpp"
#include "tools/cmd_pareto.hpp"
#include "tools/study/impact_comparison.hpp"
#include "tools/study/pareto.hpp"
#include "tools/study/study_plan.hpp"

namespace qsphere::cli {

namespace fs = std::filesystem;

void add_pareto(CLI::App& app, const GlobalOptions& g, Action& action) {
  auto* cmd = app.add_subcommand("pareto", "depth similarity against impact equivalence: one optimised particle per contact weight");
  cmd->footer(
      "For each weight W (--weights; 0 is the depth goal alone, today's optimiser; inf the contact\n"
      "goal alone) an N-subsphere particle is optimised against the reference for g_depth + W\n"
      "g_contact (qsphere optimize --match both --scene S), and both it and the reference impact the\n"
      "wall on the same --impacts orientations of the scene (--seed). DIR/pareto.csv and pareto.md:\n"
      "the held-out depth error (exact, %), the held-out contact goal, the paired differences of the\n"
      "mean F_max and T_c with 95 % confidence half-widths (Student t over the orientations both\n"
      "completed, % of the reference's mean), the two-sample Kolmogorov-Smirnov distance of the\n"
      "F_max distributions, the fraction of impacts with more than one subsphere in contact, and\n"
      "whether the point meets the bars (depth <= 1 %, |dF|, |dT| <= 1 %, KS <= 0.05). pareto.svg:\n"
      "the front. Particles in DIR/particles/w<W>.json, impacts in DIR/impacts/. The steps form a\n"
      "plan like reproduce's: --jobs at a time, unchanged steps skipped on a rerun; under mpirun\n"
      "the weights' optimisations and impacts run on every rank, --jobs at a time each.");
  struct Args {
    std::string reference, scene, out, weights = "0,0.3,1,3,10";
    std::size_t n = 160;
    std::uint64_t impacts = 10000, seed = 1, max_evals = 0;
    double max_seconds = 30;
    int jobs = 0;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--reference", a->reference, "reference particle file")->required();
  cmd->add_option("--n", a->n, "number of subspheres")->required()->check(in_range(4, 100000));
  cmd->add_option("--scene", a->scene, "impact scene (TOML)")->required();
  cmd->add_option("--weights", a->weights, "comma-separated contact weights W (0: depth alone, inf: contact alone)")
      ->capture_default_str();
  cmd->add_option("--impacts", a->impacts, "impacts per particle")->capture_default_str()->check(in_range(2, 10000000));
  cmd->add_option("--seed", a->seed, "seed of the optimiser and the orientations")->capture_default_str();
  auto* secs = cmd->add_option("--max-seconds", a->max_seconds, "time budget per optimisation")
                   ->capture_default_str()->check(in_range(0.5, 36000.0));
  cmd->add_option("--max-evals", a->max_evals, "evaluation budget per optimisation instead (the same bytes on any machine)")
      ->check(in_range(std::uint64_t(1), std::uint64_t(1000000000)))->excludes(secs);
  cmd->add_option("--jobs", a->jobs, "steps run at once (0: one per thread)")->capture_default_str()->check(in_range(0, 64));
  cmd->add_option("-o,--output", a->out, "output directory")->required();
  cmd->callback([a, &g, &action] {
    action = [a, &g] {
      const fs::path out = a->out;
      const dem::Scene scene = dem::load_scene(a->scene);
      if (scene.mass_model == dem::MassModel::solid || scene.mass_model == dem::MassModel::shape)
        throw InputError(a->scene, scene.where("particle.mass"),
                         "the contact goal needs a mass model that does not change with the shape (enveloping-sphere or given)");
      read_any_clump(a->reference);  // a bad reference is named before anything runs
      std::vector<std::string> weights;
      std::stringstream ws(a->weights);
      for (std::string w; std::getline(ws, w, ',');) {
        if (w != "inf") {
          std::size_t used = 0;
          double v = NAN;
          try {
            v = std::stod(w, &used);
          } catch (const std::exception&) {
          }
          if (used != w.size() || !(v >= 0) || !std::isfinite(v))
            throw InputError("--weights", w, "each weight must be a finite number >= 0 or inf");
          // The shortest text that reads back as v: names files and rows (0.3, not 0.29999…).
          char buf[32];
          w.assign(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
        }
        if (std::find(weights.begin(), weights.end(), w) != weights.end()) throw InputError("--weights", w, "repeated weight");
        weights.push_back(w);
      }
      if (weights.empty()) throw InputError("--weights", "", "give at least one weight");
      for (const char* d : {"particles", "impacts"}) fs::create_directories(out / d);
      StudyPlan plan;
      const std::string seed = std::to_string(a->seed), count = std::to_string(a->impacts);
      const fs::path ref = a->reference;
      auto impact = [&](const std::string& name, const fs::path& particle) {
        const fs::path dir = out / "impacts" / name;
        plan.add(child_step("impact-" + name,
                            {"impact", a->scene, "--particle", particle.string(), "--impacts", count, "--seed", seed, "-o", dir.string()},
                            {a->scene, particle}, {dir / "impacts.csv", dir / "summary.json"}));
      };
      impact("reference", ref);
      const std::vector<std::string> budget =
          a->max_evals ? std::vector<std::string>{"--max-evals", std::to_string(a->max_evals), "--max-seconds", "0"}
                       : std::vector<std::string>{"--max-seconds", format_double(a->max_seconds)};
      std::vector<fs::path> table_in = {out / "impacts/reference/impacts.csv"};
      for (const auto& w : weights) {
        const fs::path p = out / "particles" / ("w" + w + ".json");
        std::vector<std::string> args = {"optimize", "--reference", ref.string(), "--n", std::to_string(a->n), "--seed", seed};
        if (w == "inf") args.insert(args.end(), {"--match", "contact", "--scene", a->scene});
        else if (w != "0") args.insert(args.end(), {"--match", "both", "--contact-weight", w, "--scene", a->scene});
        args.insert(args.end(), budget.begin(), budget.end());
        args.insert(args.end(), {"-o", p.string()});
        plan.add(child_step("optimize-w" + w, args, {ref, a->scene}, {p}));
        impact("w" + w, p);
        table_in.insert(table_in.end(), {p, out / "impacts" / ("w" + w) / "impacts.csv"});
      }
      const std::vector<std::string> ws_copy = weights;
      const std::size_t n = a->n;
      plan.add(local_step("pareto", table_in, a->weights + " " + std::to_string(n),
                          {out / "pareto.csv", out / "pareto.md", out / "pareto.svg"},
                          [out, ws_copy, n] { return pareto_tables(out, ws_copy, n); }));
      const int threads = g.threads > 0 ? g.threads : tbb::info::default_concurrency();
      run_plan(plan, {out, g.threads, a->jobs > 0 ? a->jobs : threads});
      write_stdout(read_text((out / "pareto.md").string()));
      return 0;
    };
  });
}

}  // namespace qsphere::cli
