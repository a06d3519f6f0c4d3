// report.md of `qsphere reproduce`: the tables and figures with, in numbers, where we agree with
// the paper, where not and why, and what its modelling choices change. SI units in the text.
// Thread-safety: pure function of the files it reads.
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>
#include <sstream>

#include <gsl/gsl_cdf.h>

#include "dem/ensemble.hpp"
#include "dem/hertz.hpp"
#include "dem/impact_summary.hpp"
#include "dem/impact_table.hpp"
#include "dem/scene.hpp"
#include "dem/material.hpp"
#include "geometry/base/error.hpp"
#include "geometry/base/version.hpp"
#include "tools/study/data_dir.hpp"
#include "tools/cli_support.hpp"
#include "tools/study/study_report.hpp"
#include "tools/study/impact_comparison.hpp"
#include "tools/study/study_realisations.hpp"
#include "geometry/base/json_text.hpp"

namespace qsphere::cli {

namespace fs = std::filesystem;

namespace {

std::string sci(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1e", v);
  return b;
}

std::string decimals(double v, int digits = 3) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

struct Ens {
  double f, fc, t, tc, c, rot;  // F_max N, T_c µs (means and 95 % CI), contacts, rotational energy fraction
  double cmax;
};

Ens ensemble(const fs::path& dir) {
  const dem::ImpactSummaryFile s = dem::read_impact_summary((dir / "summary.json").string());
  const dem::SummaryStatistic f = s.statistic("f_max"), t = s.statistic("t_contact"), c = s.statistic("contacts_max");
  return {f.mean, f.ci95, 1e6 * t.mean, 1e6 * t.ci95, c.mean, s.statistic("rotational_energy_fraction").mean, c.max};
}

// How many combined 95 % half-widths apart two independent means are (|Δ| / √(c1² + c2²)).
double separation(double m1, double c1, double m2, double c2) {
  const double c = std::hypot(c1, c2);
  if (m1 == m2) return 0;
  return c > 0 ? std::abs(m1 - m2) / c : INFINITY;
}

// Columns f_max (N) and t_contact (µs) of impacts.csv by impact index; NaN for incomplete rows.
struct Columns {
  std::vector<double> f, t;
};
Columns columns(const fs::path& dir) {
  ImpactColumns c = read_impact_columns(dir / "impacts.csv");
  for (double& t : c.t) t *= 1e6;
  return {std::move(c.f), std::move(c.t)};
}

std::pair<double, double> paired(const std::vector<double>& x, const std::vector<double>& y, double alpha) {
  return paired_difference(x, y, alpha);
}

// Simulated means of f_max (N) over the complete impacts with one subsphere in contact at a time
// and over those with several, read by column name.
static_assert(dem::impact_column("contacts_max") < dem::kImpactColumns.size() &&
              dem::impact_column("f_max_single") < dem::kImpactColumns.size());
std::pair<double, double> single_and_multi(const fs::path& dir) {
  const dem::ImpactTable t = dem::read_impacts_csv((dir / "impacts.csv").string());
  const std::vector<double> f = t.column("f_max"), contacts = t.column("contacts_max", false);
  double s1 = 0, s2 = 0;
  std::size_t n1 = 0, n2 = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!t.complete(i)) continue;
    if (contacts[i] == 1) s1 += f[i], ++n1;
    else s2 += f[i], ++n2;
  }
  return {n1 ? s1 / double(n1) : NAN, n2 ? s2 / double(n2) : NAN};
}

// Section 5: the support function explains what the depth statistics cannot.
std::string contact_section(const fs::path& out, bool plots) {
  std::ostringstream r;
  const char* names[] = {"reference", "a", "b", "c", "d"};
  struct Row {
    std::string name;
    std::size_t n, owners;
    double radius, f_pred, t_pred, multi_pred, f_sim, f_single, f_multi, multi_sim, ef, et, single_frac, multi_pred_impacts;
    std::uint64_t disagree, count;
  };
  std::vector<Row> rows;
  for (const char* n : names) {
    const auto sup = parse_json(read_text(out / "supports" / (std::string(n) + ".json")));
    const dem::ImpactSummaryFile sum = dem::read_impact_summary((out / "impacts" / n / "summary.json").string());
    const auto part = parse_json(read_text(out / "particles" / (std::string(n) + ".json")));
    const auto [f1, f2] = single_and_multi(out / "impacts" / n);
    const auto& pr = sum.prediction();
    rows.push_back({n, part["spheres"].size(), sup["hull_subspheres"], sup["contact_radius"]["mean"], sup["predicted"]["f_max_mean"],
                    1e6 * double(sup["predicted"]["t_contact_mean"]), sup["predicted"]["multi_contact_probability"],
                    sum.statistic("f_max").mean, f1, f2, pr["observed_multi_contact_fraction"], pr["f_max_rel_error_max"],
                    pr["t_contact_rel_error_max"], pr["single_contact_fraction"], pr["predicted_multi_contact_fraction"],
                    std::uint64_t(pr["multi_contact_predicted_only"]) + std::uint64_t(pr["multi_contact_observed_only"]),
                    sum.count - sum.incomplete});
  }
  const double f_sphere = dem::read_impact_summary((out / "impacts/sphere/summary.json").string()).statistic("f_max").mean;
  r << "## 5. Why depth-similar particles impact differently\n\n"
    << "A wall does not meet a particle along ρ, the radial profile the depth statistics describe, but at its\n"
    << "support point: for the body direction d facing the wall, h(d) = max_k (X_k·d + R_k), on the owner subsphere k.\n"
    << "A single-contact impact is then a Hertz impact with that subsphere's stiffness K_k = 4/3 E* √R_k and the\n"
    << "body's effective mass at the contact, 1/m_eff = 1/m + (r×d)ᵀ I⁻¹ (r×d) (`qsphere support`, `supports/*.json`,\n"
    << "exact over the owner regions under the scene's orientation measure). Only the subspheres on the convex\n"
    << "hull own part of the support; what the wall sees is their radii, not the depth histogram.\n\n"
    << "| sample | N | owners of the support | contact radius, mean (R) | predicted F_max, single contact (N) | simulated F_max, single-contact impacts (N) | simulated F_max, all (N) | worst \\|F_pred/F_sim − 1\\|, \\|T_pred/T_sim − 1\\| (single contacts) | multi-contact probability: predicted over the measure / predicted on these impacts / simulated | impacts where prediction and simulation disagree |\n"
    << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& x : rows)
    r << "| " << x.name << " | " << x.n << " | " << x.owners << " | " << decimals(x.radius, 4) << " | " << decimals(x.f_pred) << " | "
      << decimals(x.f_single) << " | " << decimals(x.f_sim) << " | " << sci(x.ef) << ", " << sci(x.et) << " | " << decimals(x.multi_pred, 4)
      << " / " << decimals(x.multi_pred_impacts, 4) << " / " << decimals(x.multi_sim, 4) << " | " << x.disagree << " of " << x.count << " |\n";
  double sim_lo = INFINITY, sim_hi = 0, pred_lo = INFINITY, pred_hi = 0, ef = 0, et = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    sim_lo = std::min(sim_lo, rows[i].f_sim), sim_hi = std::max(sim_hi, rows[i].f_sim);
    pred_lo = std::min(pred_lo, rows[i].f_pred), pred_hi = std::max(pred_hi, rows[i].f_pred);
  }
  for (const auto& x : rows) ef = std::max(ef, x.ef), et = std::max(et, x.et);
  double err_lo = INFINITY, err_hi = 0;  // the held-out depth-histogram errors of a–d, %
  for (const char* n : {"a", "b", "c", "d"}) {
    const auto meta = parse_json(read_text(out / "particles" / (std::string(n) + ".json")))["meta"];
    const double e = meta.value("histogram_error_heldout_percent", NAN);
    err_lo = std::min(err_lo, e), err_hi = std::max(err_hi, e);
  }
  const Row& ref = rows.front();
  r << "\nEvery impact in which one subsphere touched at a time is predicted from the shape alone to "
    << sci(ef) << " in F_max and " << sci(et) << " in T_c (worst over the five particles; the DEM's own step error at dt =\n"
    << "1e-7 s is ~1e-5). The spread of the mean F_max over a–d is " << decimals(sim_hi - sim_lo) << " N (" << decimals(100 * (sim_hi / sim_lo - 1), 1)
    << " %); the single-contact prediction alone spreads " << decimals(pred_hi - pred_lo) << " N (" << decimals(100 * (pred_hi / pred_lo - 1), 1)
    << " %), i.e. " << decimals(100 * (pred_hi - pred_lo) / (sim_hi - sim_lo), 0)
    << " % of it: the particles differ because their hulls are made of different subspheres (fewer, larger ones at small N:\n"
    << "F ∝ K^(2/5) m_eff^(3/5) ∝ R_k^(1/5)), not because of their depth histograms, which agree to "
    << decimals(err_lo, 2) << "–" << decimals(err_hi, 2) << " % (Table 1).\n"
    << "The impacts where several subspheres touch have a higher F_max (reference: " << decimals(ref.f_multi) << " N against "
    << decimals(ref.f_single) << " N) and are\nmore frequent at large N (" << decimals(rows[1].multi_sim, 3) << " for a, "
    << decimals(rows.back().multi_sim, 3) << " for d), so they "
    << (sim_hi - sim_lo < pred_hi - pred_lo ? "narrow" : "widen") << " the spread the contact radius sets.\n\n"
    << "The reference lies " << decimals(f_sphere - ref.f_sim) << " N below the sphere (" << decimals(f_sphere, 3) << " N): a single subsphere of\n"
    << "radius " << decimals(ref.radius, 2) << "R predicts " << decimals(ref.f_pred) << " N, "
    << decimals(100 * (f_sphere - ref.f_pred) / (f_sphere - ref.f_sim), 0)
    << " % of the gap, and the multiple contacts (" << decimals(100 * ref.multi_sim, 1) << " % of its impacts) lift its mean from there to\n"
    << decimals(ref.f_sim) << " N.\n"
    << "The first-order criterion for a second contact (its support gap within the first contact's overlap plus the turn\n"
    << "the impulse gives the body), evaluated for each impact's orientation before it is simulated, disagrees with the\n"
    << "simulation in the table's last column; over the measure its probability differs from the simulated fraction\n"
    << "(binomial standard error √(q(1 − q)/n) over the n impacts) by";
  for (const auto& x : rows) {
    const double n = double(x.count);  // the complete impacts, over which the fraction is taken
    const double se = std::sqrt(std::max(1e-300, x.multi_sim * (1 - x.multi_sim) / n));
    r << " " << decimals(std::abs(x.multi_pred - x.multi_sim) / se, 1) << "σ (" << x.name << ")" << (&x == &rows.back() ? ".\n" : ",");
  }
  r << "(The criterion is first order in the body's turn and ignores the second contact's effect on the first.)\n";
  if (plots)
    r << "\n![contact radius and F_max predicted against simulated](figures/fig8_contact.png)\n\n"
      << "*Fig. 8: (a) the distribution of the contact radius — the owner of the support point — under the scene's\n"
      << "measure; (b) each impact's simulated F_max against its single-contact prediction: single contacts lie on the line.*\n";
  return r.str();
}

// The impact-equivalent particles a*–d* beside a–d: depth similarity against impact equivalence.
std::string equivalent_section(const fs::path& out, double weight) {
  std::ostringstream r;
  const ImpactColumns ref = read_impact_columns(out / "impacts/reference/impacts.csv");
  std::vector<double> ref_f;
  for (double f : ref.f)
    if (std::isfinite(f)) ref_f.push_back(f);
  const double ref_mean_f = dem::describe(ref_f).mean;
  std::vector<double> ref_t;
  for (double t : ref.t)
    if (std::isfinite(t)) ref_t.push_back(t);
  const double ref_mean_t = dem::describe(ref_t).mean;
  r << "## 7. Impact-equivalent particles a*–d*\n\n"
    << "a*–d* have the same N as a–d and were optimised for g_depth + W g_contact with W = " << decimals(weight, 3)
    << " (`qsphere optimize --match both`):\ng_contact is the L1 distance of the CDFs of the single-contact F_max and T_c predicted "
    << "from the shape (relative to the\nreference's means), plus their largest CDF distance (KS) for F_max and the difference of the multi-contact\nprobabilities, on the scene's "
    << "orientation measure. Each particle\nis compared with the reference impact by impact (the same orientations; paired 95 % "
    << "intervals, % of the reference's\nmean); KS is the two-sample Kolmogorov–Smirnov distance of the F_max distributions.\n\n"
    << "| sample | N | depth error held out (%) | g_contact held out | ΔF_max vs reference (%) | ΔT_c vs reference (%) | KS(F_max) | multi-contact fraction |\n"
    << "|---|---:|---:|---:|---:|---:|---:|---:|\n";
  r << "| reference | 300 | – | 0 | 0 | 0 | 0 | " << decimals(multi_contact_fraction(ref), 3) << " |\n";
  struct Row {
    double depth, df, dt;
  };
  std::map<std::string, Row> rows;
  for (const char* base : {"a", "b", "c", "d"})
    for (const std::string& name : {std::string(base), std::string(base) + "-star"}) {
      const auto part = parse_json(read_text(out / "particles" / (name + ".json")));
      const auto& meta = part["meta"];
      const double depth = meta.value("histogram_error_heldout_percent", NAN);
      const ImpactColumns c = read_impact_columns(out / "impacts" / name / "impacts.csv");
      const auto [df, dfc] = paired_difference(c.f, ref.f, 0.05);
      const auto [dt, dtc] = paired_difference(c.t, ref.t, 0.05);
      std::vector<double> f;
      for (double v : c.f)
        if (std::isfinite(v)) f.push_back(v);
      const bool star = name.size() > 1;
      const std::string g = meta.contains("contact") ? decimals(meta["contact"].value("goal_heldout", NAN), 4) : "–";
      r << "| " << (star ? std::string(base) + "*" : name) << " | " << part["spheres"].size() << " | " << decimals(depth, 3) << " | " << g
        << " | " << decimals(100 * df / ref_mean_f, 2) << " ± " << decimals(100 * dfc / ref_mean_f, 2) << " | "
        << decimals(100 * dt / ref_mean_t, 2) << " ± " << decimals(100 * dtc / ref_mean_t, 2) << " | "
        << decimals(dem::ks_distance(ref_f, f), 3) << " | " << decimals(multi_contact_fraction(c), 3) << " |\n";
      rows[name] = {depth, 100 * df / ref_mean_f, 100 * dt / ref_mean_t};
    }
  r << "\nWhat impacting like the reference costs in depth similarity, per N:";
  for (const char* base : {"a", "b", "c", "d"}) {
    const Row& x = rows[base];
    const Row& y = rows[std::string(base) + "-star"];
    r << (std::string(base) == "a" ? " " : "; ") << base << " → " << base << "*: depth error " << decimals(x.depth, 2) << " → "
      << decimals(y.depth, 2) << " %, |ΔF_max| " << decimals(std::abs(x.df), 2) << " → " << decimals(std::abs(y.df), 2) << " %";
  }
  r << ".\n(`qsphere pareto` measures the whole front for one N; the README gives it for the four N.)\n";
  return r.str();
}

}  // namespace

std::string study_report(const fs::path& out, const std::string& scene, std::uint64_t seed, std::uint64_t impacts,
                         const std::string& optimize_budget, bool plots, const std::vector<StudyVariant>& variants,
                         std::size_t realisations, double equivalent_weight) {
  std::ostringstream r;
  // The paper's published values (data/paper/): Table 1 by sample row, Table 2 likewise.
  const fs::path data = data_dir();
  // Each sample's values of the named columns, NaN where empty.
  auto paper_rows = [&](const char* file, std::vector<std::string_view> names) {
    std::map<std::string, std::vector<double>> rows;
    const CsvTable csv(read_text(data / "paper" / file), (data / "paper" / file).string());
    for (std::size_t i = 0; i < csv.rows(); ++i) {
      std::vector<double> v;
      for (auto n : names) v.push_back(csv.cell(i, n).empty() ? NAN : csv.number(i, n));
      rows[csv.cell(i, "sample")] = v;
    }
    return rows;
  };
  const auto p1 = paper_rows("table1.csv", {"z_max_1e2", "z_mean_1e2", "z_median_1e2", "histogram_error_percent"});
  const auto p2 = paper_rows("table2.csv", {"f_max_N", "t_contact_us"});
  double p_err_lo = INFINITY, p_err_hi = 0, p_f_lo = INFINITY, p_f_hi = 0, p_t_lo = INFINITY, p_t_hi = 0;
  for (const char* n : {"a", "b", "c", "d"}) {
    p_err_lo = std::min(p_err_lo, p1.at(n)[3]), p_err_hi = std::max(p_err_hi, p1.at(n)[3]);
    p_f_lo = std::min(p_f_lo, p2.at(n)[0]), p_f_hi = std::max(p_f_hi, p2.at(n)[0]);
    p_t_lo = std::min(p_t_lo, p2.at(n)[1]), p_t_hi = std::max(p_t_hi, p2.at(n)[1]);
  }
  const auto ref_profile = parse_json(read_text(out / "profiles/reference.json"));
  const double zmean_ref = ref_profile["solid_angle"]["z_mean"], zmax_ref = ref_profile["z_max"];
  r << "# Reproduction: Kačianauskas, Tumonis & Džiugys, Granular Matter 16 (2014)\n\n"
    << "Generated by `qsphere reproduce` " << kVersion << ": scene `" << scene << "`, seed " << seed << ", " << impacts
    << " impacts per particle, " << optimize_budget << " of optimisation per particle. Every number below is read\n"
    << "from the files in this directory; `table1.csv` (6 decimals), `table2.csv` and `impacts/*/summary.json` hold more digits.\n\n";

  r << "## 1. The particles (Table 1, Figs 2–4)\n\n" << read_text(out / "table1.md") << "\n";
  if (plots)
    r << "![reference particle, coloured by depth](figures/render_reference.png)\n\n"
      << "*Fig. 2a: the reference particle (N = 300, R_k = 0.2R), coloured by the depth of its surface (0 to 0.1R).*\n\n"
      << "![p(z) of the reference](figures/fig2b_reference_pz.png)\n\n*Fig. 2b: its depth distribution (exact band areas).*\n\n"
      << "![particles a-d](figures/fig3_particles.png)\n\n*Fig. 3: the optimised particles a–d, subspheres coloured by radius.*\n\n"
      << "![p(z) of a-d against the reference](figures/fig4_pz.png)\n\n*Fig. 4: p(z) of a–d against the reference.*\n\n";
  r << "**Where we differ, and why.** Our reference has z_mean = " << decimals(zmean_ref, 4) << "R and z_max = " << decimals(zmax_ref, 4)
    << "R; the paper reports z_mean = " << decimals(p1.at("reference")[1] / 100, 3) << "R and z_max = "
    << decimals(p1.at("reference")[0] / 100, 3) << "R. Its printed rule (centres on the grid rays with\n"
    << "|X_k| + R_k uniform in a band of 0.05R below R, R_k = 0.2R) gives ours: a band of width w and uniform\n"
    << "placement gives a mean sink of w/2 = 0.025R plus the dents between subspheres, so "
    << decimals(p1.at("reference")[1] / 100, 3) << "R cannot come from\n"
    << "that rule with N = 300 and R_k = 0.2R; the paper's generator must have differed (a narrower band, a denser\n"
    << "grid or larger subspheres). The histogram errors of a–d are measured on directions the optimiser never saw\n"
    << "(exact band areas), on 20 bins; the paper's " << decimals(p_err_lo, 2) << "–" << decimals(p_err_hi, 2)
    << " % are its own (training) values.\n\n";

  // Impacts.
  r << "## 2. The impacts (Table 2, Figs 5–7)\n\n" << read_text(out / "table2.md") << "\n";
  if (plots)
    r << "![contacts](figures/fig5_contacts.png)\n\n*Fig. 5: distribution of the number of subspheres in contact at once (maximum over each impact).*\n\n"
      << "![F_max](figures/fig6_fmax.png)\n\n*Fig. 6: distribution of the maximum contact force.*\n\n"
      << "![T_c](figures/fig7_tc.png)\n\n*Fig. 7: distribution of the contact duration.*\n\n";
  const Ens sph = ensemble(out / "impacts/sphere"), ref = ensemble(out / "impacts/reference");
  // The analytic values for this scene's materials, scale and speed, with the mass the sphere's run used.
  const dem::Scene sc = dem::load_scene(scene);
  const double R = sc.scale, E = dem::effective_modulus(sc.particle, sc.wall);
  const double m = dem::read_impact_summary((out / "impacts/sphere/summary.json").string()).mass_kg;
  const auto a_sphere = dem::hertz_impact(dem::hertz_stiffness(E, R), m, sc.v0);
  const auto a_sub = dem::hertz_impact(dem::hertz_stiffness(E, 0.2 * R), m, sc.v0);
  r << "**The sphere** gives F_max = " << decimals(sph.f, 4) << " N and T_c = " << decimals(sph.t, 4) << " µs; the analytic Hertz\n"
    << "impact for this scene gives " << decimals(a_sphere.f_max, 4) << " N and " << decimals(1e6 * a_sphere.t_contact, 4) << " µs.\n\n";
  r << "**The reference** gives F_max = " << decimals(ref.f, 2) << " ± " << decimals(ref.fc, 2) << " N and T_c = " << decimals(ref.t, 2) << " ± "
    << decimals(ref.tc, 2) << " µs; the paper reports " << decimals(p2.at("reference")[0], 2) << " N and "
    << decimals(p2.at("reference")[1], 2) << " µs, the sphere's values. A single Hertz contact of a\n"
    << "subsphere R_k = 0.2R carrying the whole mass gives " << decimals(a_sub.f_max, 2) << " N and " << decimals(1e6 * a_sub.t_contact, 2)
    << " µs (F ∝ R_k^(1/5), T_c ∝ R_k^(−1/5)); several subspheres touching at once (the per-impact maximum averages "
    << decimals(ref.c, 2) << " here) "
    << (ref.f > a_sub.f_max && ref.f < sph.f ? "raise the mean force above that, but not to the sphere's."
                                             : "move the mean force away from that value.")
    << " The paper's reference matches the sphere, as if its stiffness used\n"
    << "R_eff = R; its a–d forces (" << decimals(p_f_lo, 1) << "–" << decimals(p_f_hi, 1) << " N) exceed even the sphere's, which a per-subsphere Hertz contact with\n"
    << "R_k < R and the same mass cannot produce in a single contact (its text says F_s > F_p while its own Eqs. 5–6\n"
    << "give F_s < F_p). We use K = 4/3 E* √R_k per subsphere, as the paper's Eq. 6 states. Its printed Eqs. 7–8\n"
    << "do not reduce to the standard Hertz impact; we use δ_max = (5mv0²/4K)^(2/5), T_c = 2.9432 δ_max/v0.\n\n";
  r << "The most subspheres in contact at once over all impacts here: reference " << int(ref.cmax);
  for (const char* s : {"a", "b", "c", "d"}) r << ", " << s << " " << int(ensemble(out / "impacts" / s).cmax);
  r << " (the paper: at most 5).\n\n";

  // Modelling choices: each variant reverses one of the scene's.
  const std::string scene_orientation = dem::read_impact_summary((out / "impacts/reference/summary.json").string()).orientation;
  const Columns c_ref = columns(out / "impacts/reference");
  r << "## 3. What the paper's modelling choices do (reference particle)\n\n"
    << "| variant | F_max (N) ± 95 % CI | T_c (µs) ± 95 % CI | per-impact max contacts, mean | rotational energy after | ΔF_max (N) ± 95 % CI | ΔT_c (µs) ± 95 % CI |\n"
    << "|---|---:|---:|---:|---:|---:|---:|\n";
  auto cells = [&](const std::string& name, const Ens& e) {
    r << "| " << name << " | " << decimals(e.f) << " ± " << decimals(e.fc) << " | " << decimals(e.t) << " ± " << decimals(e.tc) << " | "
      << decimals(e.c) << " | " << decimals(100 * e.rot, 1) << " % | ";
  };
  cells("scene as given (orientations " + scene_orientation + ")", ref);
  r << "– | – |\n";
  std::ostringstream effects;
  for (const auto& v : variants) {
    const Ens e = ensemble(out / "impacts" / v.dir);
    cells(v.label, e);
    // Variants on the scene's own orientations are compared pairwise; another orientation
    // sampling is an independent sample.
    if (v.paired) {
      const Columns c = columns(out / "impacts" / v.dir);
      const auto df = paired(c.f, c_ref.f, 0.05), dt = paired(c.t, c_ref.t, 0.05);
      r << decimals(df.first) << " ± " << decimals(df.second) << " (paired) | " << decimals(dt.first) << " ± " << decimals(dt.second) << " (paired) |\n";
    } else {
      r << decimals(e.f - ref.f) << " ± " << decimals(std::hypot(e.fc, ref.fc)) << " | " << decimals(e.t - ref.t) << " ± "
        << decimals(std::hypot(e.tc, ref.tc)) << " |\n";
    }
    if (v.kind == StudyVariant::orientation)
      effects << "The paper's angles φ ∈ U[0, π], ψ ∈ U[0, 2π] over-weight the body's poles; here " << v.label << " and the scene's run\n"
              << "differ by " << decimals(separation(e.f, e.fc, ref.f, ref.fc), 1) << " combined half-widths in F_max. ";
    else
      effects << "With " << v.label << ", F_max changes by " << decimals(100 * (e.f / ref.f - 1), 1) << " % and T_c by "
              << decimals(100 * (e.t / ref.t - 1), 1) << " %. ";
  }
  r << "\n(Δ: the variant minus the scene's run; a difference larger than its ± is resolved at 95 %.) " << effects.str()
    << "The paper calls the\nrotational energy insignificant: here " << decimals(100 * ref.rot, 1)
    << " % of the rebound energy of the scene's run is rotational.\n\n";

  // Differences between particles.
  r << "## 4. Are the particles a–d different?\n\n";
  const char* names[] = {"a", "b", "c", "d"};
  double fmin = INFINITY, fmax = 0, tmin = INFINITY, tmax = 0;
  std::vector<Columns> cols;
  for (const char* n : names) {
    const Ens e = ensemble(out / "impacts" / n);
    fmin = std::min(fmin, e.f), fmax = std::max(fmax, e.f), tmin = std::min(tmin, e.t), tmax = std::max(tmax, e.t);
    cols.push_back(columns(out / "impacts" / n));
  }
  r << "Spread of the means over a–d (largest / smallest − 1): F_max " << decimals(100 * (fmax / fmin - 1), 2) << " %, T_c "
    << decimals(100 * (tmax / tmin - 1), 2) << " % (the paper: " << decimals(100 * (p_f_hi / p_f_lo - 1), 2) << " % and "
    << decimals(100 * (p_t_hi / p_t_lo - 1), 2) << " %, without confidence intervals).\n\n"
    << "All particles meet the wall in the same orientations, so each pair is compared impact by impact (paired\n"
    << "differences), with the 6 pairs held to a Bonferroni-corrected 95 % level (each at 1 − 0.05/6):\n\n"
    << "| pair | ΔF_max (N) ± CI | ΔT_c (µs) ± CI | resolved |\n|---|---:|---:|---|\n";
  int resolved = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const auto df = paired(cols[i].f, cols[j].f, 0.05 / 6), dt = paired(cols[i].t, cols[j].t, 0.05 / 6);
      const bool res = std::abs(df.first) > df.second || std::abs(dt.first) > dt.second;
      resolved += res;
      r << "| " << names[i] << "–" << names[j] << " | " << decimals(df.first) << " ± " << decimals(df.second) << " | " << decimals(dt.first) << " ± "
        << decimals(dt.second) << " | " << (res ? "yes" : "no") << " |\n";
    }
  r << "\n" << resolved << " of 6 pairs differ by more than their corrected uncertainty. "
    << (resolved > 0 ? "At this ensemble size the particles, statistically similar in depth, are distinguishable in impact statistics."
                     : "At this ensemble size the particles are indistinguishable in impact statistics.")
    << "\n";

  r << "\n" << contact_section(out, plots);
  if (realisations > 1) r << "\n" << realisations_section(out, plots);
  if (equivalent_weight > 0) r << "\n" << equivalent_section(out, equivalent_weight);
  return r.str();
}

}  // namespace qsphere::cli
