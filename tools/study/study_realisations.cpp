// Table 3, realisations.json and the report's realisations section (see the header). Forces N,
// times s. Thread-safety: pure functions of the files they read.
#include "tools/study/study_realisations.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dem/impact_summary.hpp"
#include "dem/realisation_statistics.hpp"
#include "geometry/base/error.hpp"
#include "geometry/model/particle_io.hpp"
#include "tools/cli_support.hpp"
#include "geometry/base/json_text.hpp"

namespace qsphere::cli {

namespace fs = std::filesystem;

namespace {

std::string num(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

const char* kQuantities[] = {"f_max", "t_contact"};

nlohmann::json anova_json(const dem::OneWayAnova& a) {
  // F is infinite when no group spreads (JSON has no infinity): null, printed as ∞.
  return {{"groups", a.groups}, {"observations", a.observations}, {"f", std::isfinite(a.f) ? nlohmann::json(a.f) : nlohmann::json()},
          {"df_between", a.df_between}, {"df_within", a.df_within}, {"p_value", a.p_value}, {"eta_squared", a.eta_squared},
          {"eta_squared_ci", {a.eta_squared_ci_low, a.eta_squared_ci_high}}, {"omega_squared", a.omega_squared},
          {"ms_within", a.ss_within / a.df_within}};
}

}  // namespace

std::map<fs::path, std::string> realisation_tables(const fs::path& out, const std::vector<RealisationSample>& samples,
                                                   std::size_t R) {
  nlohmann::json j = {{"format", "qsphere-realisations/1"}, {"realisations", R}, {"units", "forces N, times s"}};
  std::ostringstream md, csv;
  md << "| sample | N | realisations | mean F_max (N) | between-realisation SD of F_max (N) [95 % CI] | SE of one F_max mean (N) "
        "| mean T_c (s) | between-realisation SD of T_c (s) [95 % CI] | SE of one T_c mean (s) |\n"
     << "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  csv << "sample,N,realisations,mean_f_max,between_sd_f_max,between_sd_f_max_ci_low,between_sd_f_max_ci_high,se_f_max,"
         "mean_t_contact,between_sd_t_contact,between_sd_t_contact_ci_low,between_sd_t_contact_ci_high,se_t_contact\n";
  // Per quantity, the realisation means of each sample (for the analysis of variance).
  std::map<std::string, std::vector<std::vector<double>>> groups;
  for (const auto& s : samples) {
    nlohmann::json js = {{"name", s.name}, {"n", s.n}};
    md << "| " << s.name << " | " << s.n << " | " << R;
    csv << s.name << "," << s.n << "," << R;
    for (const char* q : kQuantities) {
      std::vector<double> means, ses;
      for (std::size_t r = 1; r <= R; ++r) {
        const fs::path f = out / "impacts" / (s.name + "-" + std::to_string(r)) / "summary.json";
        const auto st = parse_json(read_text(f)).at("statistics").at(q);
        // A mean needs its orientation noise: at least two complete impacts.
        if (!(st.at("n").get<double>() >= 2 && st.at("mean").is_number() && st.at("sd").is_number()))
          throw InputError(f.string(), std::string("statistics.") + q, "a realisation needs the mean and SD of at least 2 complete impacts");
        means.push_back(st.at("mean"));
        ses.push_back(st.at("sd").get<double>() / std::sqrt(st.at("n").get<double>()));
      }
      const dem::RealisationSpread sp = dem::realisation_spread(means, ses);
      // The 95 % interval of the mean over realisations (Student t, R − 1 degrees of freedom): Fig. 9's bars.
      const double half = R >= 2 ? gsl_cdf_tdist_Pinv(0.975, double(R - 1)) * sp.between_sd / std::sqrt(double(R)) : 0.0;
      js[q] = {{"means", means}, {"ses", ses}, {"mean", sp.mean}, {"mean_ci", {sp.mean - half, sp.mean + half}},
               {"between_sd", sp.between_sd},
               {"between_sd_ci", {sp.between_sd_ci_low, sp.between_sd_ci_high}}, {"se", sp.se},
               {"realisation_sd", sp.realisation_sd}, {"realisation_p_value", sp.realisation_p_value}};
      groups[q].push_back(means);
      const char* f = q == std::string("f_max") ? "%.4f" : "%.5e";
      md << " | " << num(f, sp.mean) << " | " << num(f, sp.between_sd) << " [" << num(f, sp.between_sd_ci_low) << ", "
         << num(f, sp.between_sd_ci_high) << "] | " << num(f, sp.se);
      csv << "," << format_double(sp.mean) << "," << format_double(sp.between_sd) << "," << format_double(sp.between_sd_ci_low)
          << "," << format_double(sp.between_sd_ci_high) << "," << format_double(sp.se);
    }
    md << " |\n";
    csv << "\n";
    j["samples"].push_back(js);
  }
  if (fs::exists(out / "impacts/sphere/summary.json")) {
    const dem::ImpactSummaryFile st = dem::read_impact_summary((out / "impacts/sphere/summary.json").string());
    j["sphere"] = {{"f_max", st.statistic("f_max").mean}, {"t_contact", st.statistic("t_contact").mean}};
  }
  // Across the optimised samples (every sample but the first, the reference), and with it.
  for (const char* q : kQuantities) {
    const auto& g = groups[q];
    const std::vector<std::vector<double>> optimised(g.begin() + 1, g.end());
    if (R >= 2) {
      const dem::OneWayAnova across = dem::one_way_anova(optimised);
      j["anova"][q] = {{"optimised", anova_json(across)}, {"all", anova_json(dem::one_way_anova(g))}};
      std::vector<double> x, y, group_means;
      for (std::size_t i = 1; i < samples.size(); ++i) {
        double m = 0;
        for (double v : g[i]) {
          x.push_back(double(samples[i].n));
          y.push_back(v);
          m += v / double(R);
        }
        group_means.push_back(m);
      }
      const dem::LinearTrend t = dem::linear_trend(x, y);
      j["trend"][q] = {{"x", "N"}, {"slope_per_subsphere", t.slope}, {"slope_se", t.slope_se}, {"p_value", t.p_value},
                       {"intercept", t.intercept}};
      const double sd = std::sqrt(across.ss_within / across.df_within);
      // The closest pair of neighbouring N (samples are in falling N): the hardest difference.
      std::size_t close = 0;
      for (std::size_t i = 1; i + 1 < group_means.size(); ++i)
        if (std::abs(group_means[i + 1] - group_means[i]) < std::abs(group_means[close + 1] - group_means[close])) close = i;
      const std::vector<double> pair = {group_means[close], group_means[close + 1]};
      // Without spread within the groups any difference shows at the least R an ANOVA takes, 2.
      auto needed = [&](const std::vector<double>& m) -> std::size_t {
        if (sd > 0) return dem::realisations_for_power(m, sd);
        return *std::max_element(m.begin(), m.end()) > *std::min_element(m.begin(), m.end()) ? 2 : 0;
      };
      j["power"][q] = {{"realisations_needed", needed(group_means)},
                       {"power_now", sd > 0 ? dem::anova_power(group_means, sd, R) : 1.0},
                       {"closest_pair", {samples[close + 1].name, samples[close + 2].name}},
                       {"closest_pair_difference", pair[1] - pair[0]},
                       {"closest_pair_realisations_needed", needed(pair)},
                       {"alpha", 0.05}, {"target", 0.8}};
    }
  }
  return {{out / "table3.md", md.str()}, {out / "table3.csv", csv.str()}, {out / "realisations.json", json_text(j, 1) + "\n"}};
}

std::string realisations_section(const fs::path& out, bool plots) {
  const auto j = parse_json(read_text(out / "realisations.json"));
  const std::size_t R = j["realisations"];
  std::ostringstream r;
  r << "## 6. N or chance? " << R << " realisations per sample (Table 3, Fig. 9)\n\n"
    << "Each optimised sample a–d was made " << R << " times (optimiser seeds from the study's seed and the realisation\n"
    << "number, all against `particles/reference.json`), and the reference generated " << R << " times (generation seeds\n"
    << "likewise) to show its own spread. Every realisation meets the wall in the same orientations.\n\n"
    << read_text(out / "table3.md") << "\n";
  if (plots)
    r << "![realisations](figures/fig9_realisations.png)\n\n*Fig. 9: mean F_max and T_c of each realisation against N "
         "(dots), the sphere and the reference's realisations.*\n\n";
  if (R < 2) return r.str() + "One realisation per sample gives no spread to compare.\n";
  // The model, then the answer for each quantity.
  r << "**Model.** A realisation's mean is m = μ_N + b + e: μ_N the effect of N, b the realisation's own (the particle\n"
    << "the optimiser happened to find, SD σ_b), e the orientation noise of an ensemble mean (its SE in Table 3). The\n"
    << "between-realisation SD s estimates √(σ_b² + SE²) with a χ² interval, σ_b = √max(0, s² − SE²) the realisation's\n"
    << "share, tested against σ_b = 0 by (R − 1)s²/SE² ~ χ²_{R−1}; the one-way analysis of variance of the\n"
    << "realisation means across a–d asks whether the μ_N differ beyond b + e, η² is the share of the variance N explains\n"
    << "(95 % interval by inverting the noncentral F), and the power figure is the realisations per N that would detect\n"
    << "the observed differences 80 % of the time at α = 0.05 (post hoc: observed means overstate an effect).\n\n";
  for (const char* q : kQuantities) {
    const bool force = q == std::string("f_max");
    const std::string label = force ? "F_max" : "T_c";
    const auto& a = j["anova"][q]["optimised"];
    const auto& all = j["anova"][q]["all"];
    const auto& t = j["trend"][q];
    const auto& pw = j["power"][q];
    double sd_lo = INFINITY, sd_hi = 0, se = 0, b_lo = INFINITY, b_hi = 0, p_b = 0;
    for (std::size_t i = 1; i < j["samples"].size(); ++i) {
      const auto& sq = j["samples"][i][q];
      sd_lo = std::min(sd_lo, double(sq["between_sd"]));
      sd_hi = std::max(sd_hi, double(sq["between_sd"]));
      se = std::max(se, double(sq["se"]));
      b_lo = std::min(b_lo, double(sq["realisation_sd"]));
      b_hi = std::max(b_hi, double(sq["realisation_sd"]));
      p_b = std::max(p_b, double(sq["realisation_p_value"]));
    }
    const auto& ref = j["samples"][0][q];
    const double p = a["p_value"], eta = a["eta_squared"];
    const std::size_t needed = pw["realisations_needed"], pair_needed = pw["closest_pair_realisations_needed"];
    const char* unit = force ? "N" : "s";
    const char* f = force ? "%.3f" : "%.3e";
    r << "**" << label << ".** Within one N (a–d) the realisation means scatter with SD " << num(f, sd_lo) << "–" << num(f, sd_hi) << " "
      << unit << " against an orientation SE of at most " << num(f, se) << " " << unit << ": ";
    if (p_b < 0.05)
      r << "a realisation effect σ_b = " << num(f, b_lo) << "–" << num(f, b_hi) << " " << unit << " (χ² test of σ_b = 0: p ≤ "
        << num("%.2g", p_b) << " in every sample; conservative, the realisations share their orientations)";
    else
      r << "the realisation effect, σ_b = " << num(f, b_lo) << "–" << num(f, b_hi) << " " << unit
        << ", is not resolved from the orientation noise in every sample (largest χ² p = " << num("%.2g", p_b)
        << "; conservative, the realisations share their orientations)";
    r << ". The reference's own realisations scatter with SD "
      << num(f, double(ref["between_sd"])) << " " << unit << " (σ_b = " << num(f, double(ref["realisation_sd"])) << ", p = "
      << num("%.2g", double(ref["realisation_p_value"])) << "). Across a–d, N explains η² = " << num("%.3f", eta) << " (95 % CI "
      << num("%.3f", double(a["eta_squared_ci"][0])) << "–" << num("%.3f", double(a["eta_squared_ci"][1])) << ", ω² = "
      << num("%.3f", double(a["omega_squared"])) << ") of the variance of the realisation means: F(" << int(double(a["df_between"])) << ", "
      << int(double(a["df_within"])) << ") = " << (a["f"].is_number() ? num("%.1f", double(a["f"])) : std::string("∞")) << ", p = " << num("%.2g", p)
      << "; with the reference as a fifth group, η² = " << num("%.3f", double(all["eta_squared"])) << " (p = "
      << num("%.2g", double(all["p_value"])) << "). The trend with N is " << num("%.3e", double(t["slope_per_subsphere"])) << " " << unit
      << " per subsphere (± " << num("%.1e", double(t["slope_se"])) << ", p = " << num("%.2g", double(t["p_value"])) << "). ";
    if (p < 0.05)
      r << "**The differences between a–d are an effect of N** (resolved at 95 % with " << R << " realisations; chance explains "
        << num("%.1f", 100 * (1 - eta)) << " % of the variance)";
    else
      r << "**The differences between a–d are not distinguishable from realisation chance** at " << R << " realisations per N";
    r << ". Realisations per N a study needs for 80 % power at α = 0.05: ";
    if (needed > 0) r << needed << " for the analysis of variance across a–d";
    else r << "more than any feasible number for the analysis of variance across a–d";
    r << ", " << (pair_needed > 0 ? std::to_string(pair_needed) : std::string("more than any feasible number")) << " to tell the closest neighbours ("
      << std::string(pw["closest_pair"][0]) << ", " << std::string(pw["closest_pair"][1]) << ": " << num(f, std::abs(double(pw["closest_pair_difference"])))
      << " " << unit << " apart) apart";
    r << " (power of this study: " << num("%.2f", double(pw["power_now"])) << ").\n\n";
  }
  r << "One particle per N, as in the paper and sections 1–5, compares four particles, not four values of N: the\n"
    << "paired test of section 4 can tell particles apart with any ensemble large enough, whatever their cause.\n";
  return r.str();
}

}  // namespace qsphere::cli
