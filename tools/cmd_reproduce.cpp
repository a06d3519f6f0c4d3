// `qsphere reproduce`: the paper's study end to end — reference, optimised particles a–d, exact
// statistics, meshes, clump files, renders, impact ensembles, Tables 1–2, figures and a report.
// Each step runs one of this executable's subcommands, the plot script, or in-process code (the
// sphere, Table 2, the report); a step whose inputs and parameters hash as before is skipped. Units as the subcommands'. Thread-safety: single-threaded driver.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dem/scene.hpp"
#include "geometry/error.hpp"
#include "geometry/particle_io.hpp"
#include "tools/commands.hpp"

extern char** environ;

namespace qsphere::cli {

namespace fs = std::filesystem;

namespace {

// FNV-1a, 64 bit: a content fingerprint for skipping unchanged steps (not a security hash).
struct Fnv {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void add(std::string_view s) {
    for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
    h = (h ^ 0xff) * 0x100000001b3ull;  // separator, so ("ab","c") ≠ ("a","bc")
  }
  std::string hex() const {
    char b[17];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
    return b;
  }
};

struct Step {
  std::string name;
  std::vector<std::string> args;     // a qsphere subcommand line, or a program for `program`
  std::vector<fs::path> inputs;      // files whose contents the outputs depend on
  std::vector<fs::path> outputs;     // files the step writes (all must exist to skip)
  fs::path stdout_to;                // the step's stdout goes here (atomically), if set
  std::string program;               // empty: this qsphere executable
};

class Runner {
 public:
  Runner(fs::path out, int threads) : out_(std::move(out)), threads_(threads) {
    fs::create_directories(out_ / ".steps");
    // The executable's own bytes: a rebuilt qsphere reruns everything, whatever its version string.
    Fnv f;
    f.add(read_text("/proc/self/exe"));
    self_ = f.hex();
  }

  /// Runs `s` unless its fingerprint matches the last successful run and its outputs exist.
  void run(const Step& s) {
    std::vector<std::string> params = {s.program};
    params.insert(params.end(), s.args.begin(), s.args.end());
    step(s.name, params, s.inputs, s.outputs, [&] { spawn(s); });
  }

  /// An in-process step: `make` returns the contents of each of `outputs`.
  void run_local(const std::string& name, const std::vector<fs::path>& inputs, const std::string& params,
                 const std::vector<fs::path>& outputs, const std::function<std::map<fs::path, std::string>()>& make) {
    step(name, {params}, inputs, outputs, [&] {
      for (const auto& [path, text] : make()) write_file_atomic(path.string(), text);
    });
  }

 private:
  // The skip-or-run logic shared by both kinds of step; the manifest records the fingerprint.
  void step(const std::string& name, const std::vector<std::string>& params, const std::vector<fs::path>& inputs,
            const std::vector<fs::path>& outputs, const std::function<void()>& work) {
    Fnv f;
    f.add(self_);
    for (const auto& a : params) f.add(a);
    for (const auto& in : inputs) f.add(read_text(in));
    const fs::path manifest = out_ / ".steps" / (name + ".json");
    bool fresh = fs::exists(manifest);
    if (fresh) {
      try {
        fresh = nlohmann::json::parse(read_text(manifest)).value("hash", "") == f.hex();
      } catch (const nlohmann::json::exception&) {
        fresh = false;
      }
    }
    for (const auto& o : outputs) fresh = fresh && fs::exists(o);
    if (fresh) {
      std::fprintf(stderr, "%-30s unchanged, skipped\n", name.c_str());
      return;
    }
    // The old manifest goes first: a step that dies half-way must not look done next time.
    fs::remove(manifest);
    const auto t0 = std::chrono::steady_clock::now();
    work();
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    write_file_atomic(manifest.string(), nlohmann::json{{"hash", f.hex()}, {"params", params}, {"seconds", sec}}.dump(2) + "\n");
    std::fprintf(stderr, "%-30s done in %6.2f s\n", name.c_str(), sec);
  }

  void spawn(const Step& s) {
    std::vector<std::string> argv;
    if (s.program.empty()) {
      argv = {"/proc/self/exe", "--quiet"};
      if (threads_ > 0) argv.insert(argv.end(), {"--threads", std::to_string(threads_)});
    } else {
      argv = {s.program};
    }
    argv.insert(argv.end(), s.args.begin(), s.args.end());
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    const fs::path err = out_ / ".steps" / (s.name + ".stderr"), tmp = out_ / ".steps" / (s.name + ".stdout.tmp");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 1, s.stdout_to.empty() ? "/dev/null" : tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = 0;
    const int rc = s.program.empty() ? posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, cargv.data(), environ)
                                     : posix_spawnp(&pid, s.program.c_str(), &fa, nullptr, cargv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) throw std::runtime_error("step " + s.name + ": cannot start " + argv[0] + ": " + std::strerror(rc));
    int status = 0;
    for (;;) {
      if (waitpid(pid, &status, 0) >= 0) break;
      if (errno != EINTR) throw std::runtime_error("step " + s.name + ": waitpid: " + std::strerror(errno));
    }
    const std::string msg = fs::exists(err) ? read_text(err) : "";
    fs::remove(err);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      fs::remove(tmp);
      std::fprintf(stderr, "%s", msg.c_str());
      if (WIFSIGNALED(status))
        throw std::runtime_error("step " + s.name + " killed by signal " + std::to_string(WTERMSIG(status)));
      if (WEXITSTATUS(status) == 2) throw InputError("reproduce", "step " + s.name, "failed on its input (above)");
      throw std::runtime_error("step " + s.name + " failed (exit " + std::to_string(WEXITSTATUS(status)) + ")");
    }
    if (!s.stdout_to.empty()) {  // through write_file_atomic: synced before the manifest says done
      write_file_atomic(s.stdout_to.string(), read_text(tmp.string()));
      fs::remove(tmp);
    }
  }

  fs::path out_;
  int threads_;
  std::string self_;
};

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

nlohmann::json summary_of(const fs::path& dir) { return nlohmann::json::parse(read_text(dir / "summary.json")); }

// Table 2: mean F_max and T_c with 95 % confidence intervals and mean contacts, paper beside ours.
std::pair<std::string, std::string> table2(const fs::path& out, const std::vector<Sample>& samples, const fs::path& paper_csv) {
  std::map<std::string, std::pair<std::string, std::string>> paper;  // sample → (F_max, T_c)
  const auto rows = parse_csv(read_text(paper_csv));
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (rows[i].size() >= 4) paper[rows[i][0]] = {rows[i][2], rows[i][3]};
  std::ostringstream md, csv;
  md << "| sample | N | F_max (N) ours ± 95 % CI | F_max paper | T_c (µs) ours ± 95 % CI | T_c paper | contacts (max at one instant), mean | impacts |\n"
     << "|---|---:|---:|---:|---:|---:|---:|---:|\n";
  csv << "sample,n,f_max_mean,f_max_ci95,f_max_paper,t_contact_us_mean,t_contact_us_ci95,t_contact_us_paper,contacts_max_mean,impacts\n";
  for (const auto& s : samples) {
    const auto j = summary_of(out / "impacts" / s.name)["statistics"];
    const double f = j["f_max"]["mean"], fc = j["f_max"]["ci95"], t = 1e6 * double(j["t_contact"]["mean"]),
                 tc = 1e6 * double(j["t_contact"]["ci95"]), c = j["contacts_max"]["mean"];
    const std::uint64_t n = j["f_max"]["n"];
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
      "exact depth statistics, meshes (PLY, STL), clump files (xyzr, LIGGGHTS) and renders; impact\n"
      "ensembles for the reference, a-d and the perfect sphere, plus the reference with each of\n"
      "three of the scene's choices reversed (orientations uniform <-> paper-angles, mass\n"
      "enveloping-sphere <-> solid, rotation on <-> off); Tables 1-2; figures (matplotlib);\n"
      "report.md. The scene must sample its orientations and use a mass model, not given values.\n"
      "A step is skipped when the content hash of its inputs and parameters (recorded in\n"
      "OUT/.steps/) is unchanged, so changing only --impacts reruns only the impacts and what\n"
      "depends on them. Outputs are written atomically; an interrupted run leaves none half-written.");
  struct Args {
    std::string scene = std::string(QSPHERE_DATA_DIR) + "/scenes/paper.toml", out;
    std::uint64_t impacts = 10000, seed = 1, rays = 0;
    double optimize_seconds = 20;
    bool no_plots = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--scene", a->scene, "impact scene (TOML)")->capture_default_str();
  cmd->add_option("--impacts", a->impacts, "impacts per particle")->capture_default_str()->check(CLI::Range(2, 10000000));
  cmd->add_option("--seed", a->seed, "seed of the reference, the optimiser and the orientations")->capture_default_str();
  cmd->add_option("--optimize-seconds", a->optimize_seconds, "time budget per optimised particle")->capture_default_str()->check(CLI::Range(0.5, 36000.0));
  cmd->add_option("--rays", a->rays, "optimiser training directions (0: the optimiser's default for each N)")->capture_default_str()->check(CLI::Range(0, 100000000));
  cmd->add_flag("--no-plots", a->no_plots, "skip the matplotlib figures");
  cmd->add_option("-o,--output", a->out, "output directory")->required();
  cmd->callback([a, &g, &action] {
    action = [a, &g] {
      const auto t_start = std::chrono::steady_clock::now();
      const fs::path out = a->out, data = QSPHERE_DATA_DIR;
      if (!fs::exists(a->scene)) throw InputError(a->scene, "", "scene file not found");
      const dem::Scene scene = dem::load_scene(a->scene);
      // The study varies the orientation sampling (under --seed) and the mass model itself.
      if (!scene.orientation_file.empty())
        throw InputError(a->scene, "impacts.orientation_file", "reproduce samples orientations itself: give impacts.orientation");
      if (scene.mass_model == dem::MassModel::given)
        throw InputError(a->scene, "particle.mass", "reproduce runs five particles: \"given\" mass properties fit only one");
      const std::vector<StudyVariant> variants = study_variants(scene);
      for (const char* d : {"particles", "profiles", "meshes", "clumps", "figures", "impacts"}) fs::create_directories(out / d);
      Runner run(out, g.threads);
      const std::string seed = std::to_string(a->seed);
      const fs::path ref = out / "particles/reference.json", sphere = out / "particles/sphere.json";
      run.run({"reference", {"generate", "regular", "--n", "300", "--radius", "0.2", "--depth", "0.05", "--seed", seed, "-o", ref.string()}, {}, {ref}, {}, {}});
      run.run_local("sphere", {data / "particles/sphere.json"}, "", {sphere}, [&] {
        return std::map<fs::path, std::string>{{sphere, read_text(data / "particles/sphere.json")}};
      });
      const std::vector<Sample> optimised = {{"a", "a", 160}, {"b", "b", 100}, {"c", "c", 80}, {"d", "d", 40}};
      for (const auto& s : optimised) {
        const fs::path p = out / "particles" / (s.name + ".json");
        run.run({"optimize-" + s.name,
                 {"optimize", "--reference", ref.string(), "--n", std::to_string(s.n), "--seed", seed, "--rays", std::to_string(a->rays),
                  "--max-seconds", format_double(a->optimize_seconds), "-o", p.string()},
                 {ref}, {p}, {}, {}});
      }
      std::vector<Sample> particles = {{"reference", "reference", 300}};
      particles.insert(particles.end(), optimised.begin(), optimised.end());
      // Exact profiles, on the reference's z range for a common p(z) axis.
      run.run({"profile-reference", {"profile", ref.string(), "--exact", "--json", "--bins", "20", "-o", (out / "profiles/reference.json").string()},
               {ref}, {out / "profiles/reference.json"}, {}, {}});
      const double zmax = nlohmann::json::parse(read_text(out / "profiles/reference.json"))["z_max"];
      for (const auto& s : particles) {
        const fs::path p = out / "particles" / (s.name + ".json");
        if (s.name != "reference")
          run.run({"profile-" + s.name,
                   {"profile", p.string(), "--exact", "--json", "--bins", "20", "--range", "0", format_double(zmax), "-o",
                    (out / "profiles" / (s.name + ".json")).string()},
                   {p}, {out / "profiles" / (s.name + ".json")}, {}, {}});
        for (const char* ext : {"ply", "stl"}) {
          const fs::path m = out / "meshes" / (s.name + "." + ext);
          run.run({"mesh-" + s.name + "-" + ext, {"mesh", p.string(), "-o", m.string()}, {p}, {m}, {}, {}});
        }
        for (const char* f : {"xyzr", "liggghts"}) {
          const fs::path c = out / "clumps" / (s.name + "." + f);
          run.run({"clump-" + s.name + "-" + f, {"export", p.string(), "--format", f, "--scale", format_double(scene.scale), "-o", c.string()}, {p}, {c}, {}, {}});
        }
        const fs::path img = out / "figures" / ("render_" + s.name + ".png");
        run.run({"render-" + s.name, {"render", p.string(), "--colour", s.name == "reference" ? "depth" : "radius", "--size", "600", "-o", img.string()},
                 {p}, {img}, {}, {}});
      }
      // Impact ensembles.
      std::vector<Sample> impacted = particles;
      impacted.push_back({"sphere", "sphere", 1});
      const std::string count = std::to_string(a->impacts);
      auto impact = [&](const std::string& name, const fs::path& particle, std::vector<std::string> extra) {
        const fs::path dir = out / "impacts" / name;
        std::vector<std::string> args = {"impact", a->scene, "--particle", particle.string(), "--count", count, "--seed", seed, "-o", dir.string()};
        args.insert(args.end(), extra.begin(), extra.end());
        run.run({"impact-" + name, args, {a->scene, particle}, {dir / "impacts.csv", dir / "summary.json"}, {}, {}});
      };
      for (const auto& s : impacted) impact(s.name, out / "particles" / (s.name + ".json"), {});
      for (const auto& v : variants) impact(v.dir, ref, v.args);
      // Tables.
      std::vector<std::string> t1 = {"table1"};
      std::vector<fs::path> t1_in = {data / "paper/table1.csv"};
      for (const auto& s : particles) {
        t1.push_back((out / "particles" / (s.name + ".json")).string());
        t1_in.push_back(out / "particles" / (s.name + ".json"));
      }
      t1.insert(t1.end(), {"--format", "md", "--csv", (out / "table1.csv").string()});
      run.run({"table1", t1, t1_in, {out / "table1.md", out / "table1.csv"}, out / "table1.md", {}});
      std::vector<fs::path> t2_in = {data / "paper/table2.csv"};
      for (const auto& s : impacted) t2_in.push_back(out / "impacts" / s.name / "summary.json");
      run.run_local("table2", t2_in, "", {out / "table2.md", out / "table2.csv"}, [&] {
        const auto [md, csv] = table2(out, impacted, data / "paper/table2.csv");
        return std::map<fs::path, std::string>{{out / "table2.md", md}, {out / "table2.csv", csv}};
      });
      // Figures.
      if (!a->no_plots) {
        const fs::path script = data.parent_path() / "tools/plot_study.py";
        std::vector<fs::path> in = {script, out / "profiles/reference.json"};
        for (const auto& s : particles) in.push_back(out / "profiles" / (s.name + ".json"));
        for (const auto& s : impacted) in.push_back(out / "impacts" / s.name / "impacts.csv");
        for (const auto& s : particles) in.push_back(out / "figures" / ("render_" + s.name + ".png"));
        std::vector<fs::path> figs;
        for (const char* f : {"fig2b_reference_pz", "fig3_particles", "fig4_pz", "fig5_contacts", "fig6_fmax", "fig7_tc"})
          for (const char* e : {".png", ".svg"}) figs.push_back(out / "figures" / (std::string(f) + e));
        run.run({"plots", {script.string(), out.string()}, in, figs, {}, "/usr/bin/python3"});
      }
      // Report.
      std::vector<fs::path> rep_in = {out / "table1.md", out / "table2.md", data / "paper/table1.csv", data / "paper/table2.csv"};
      std::vector<std::string> impact_dirs;
      for (const auto& s : impacted) impact_dirs.push_back(s.name);
      for (const auto& v : variants) impact_dirs.push_back(v.dir);
      for (const auto& d : impact_dirs)
        for (const char* f : {"summary.json", "impacts.csv"}) rep_in.push_back(out / "impacts" / d / f);
      for (const auto& s : particles) rep_in.push_back(out / "profiles" / (s.name + ".json"));
      rep_in.push_back(a->scene);
      const std::string rep_params = std::string(a->no_plots ? "no-plots" : "plots") + " " + a->scene + " " + seed + " " +
                                     count + " " + format_double(a->optimize_seconds);
      run.run_local("report", rep_in, rep_params, {out / "report.md"}, [&] {
        return std::map<fs::path, std::string>{{out / "report.md", study_report(out, a->scene, a->seed, a->impacts, a->optimize_seconds, !a->no_plots, variants)}};
      });
      const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      std::fprintf(stderr, "reproduce: %s complete in %.1f s (report.md)\n", out.c_str(), total);
      return 0;
    };
  });
}

}  // namespace qsphere::cli
