// `qsphere compare RUN_A RUN_B`: two impact runs side by side. Where both ran the same
// orientations (the same rows of qw,qx,qy,qz), the paired differences of the means with their
// confidence intervals; otherwise Welch's test; for both, the Kolmogorov–Smirnov distance with its
// p-value and histograms on one common range; a text table, a qsphere-compare/1 record, an SVG
// figure. SI units (N, s). Thread-safety: single-threaded CLI.
#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dem/ensemble.hpp"
#include "dem/two_sample.hpp"
#include "geometry/base/error.hpp"
#include "geometry/base/version.hpp"
#include "dem/impact_table.hpp"
#include "tools/cmd_compare.hpp"
#include "tools/study/impact_comparison.hpp"
#include "geometry/base/json_text.hpp"

namespace qsphere::cli {

namespace {

namespace fs = std::filesystem;

// The quantities compared: impacts.csv's column, the label, the column's SI unit, and the text
// table's unit with its multiplier (T_c in µs).
struct Metric {
  const char* column;
  const char* label;
  const char* unit;
  const char* shown_unit;
  double shown;
};
constexpr Metric kMetrics[] = {{"f_max", "F_max", "N", "N", 1},
                               {"t_contact", "T_c", "s", "us", 1e6},
                               {"contacts_max", "contacts", "", "", 1},
                               {"restitution", "restitution", "", "", 1}};

// Text for an SVG element: the XML specials escaped (paths may hold '&' or '<').
std::string xml(const std::string& s) {
  std::string o;
  for (char c : s) o += c == '&' ? "&amp;" : c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '"' ? "&quot;" : std::string(1, c);
  return o;
}

// One run: its impacts.csv read by column name; values of incomplete impacts are NaN.
struct Run {
  std::string path;
  std::vector<std::array<double, 4>> orientation;  // qw, qx, qy, qz per row
  std::vector<std::vector<double>> values;  // per metric, per impact
  std::size_t complete = 0;
};

Run read_run(const std::string& given) {
  fs::path p(given);
  if (fs::is_directory(p)) p /= "impacts.csv";
  else if (p.filename() == "summary.json") p = p.parent_path() / "impacts.csv";
  if (!fs::exists(p)) throw InputError(given, "", "no impacts.csv here: give an impact run's folder (qsphere impact -o DIR) or its impacts.csv");
  const dem::ImpactTable t = dem::read_impacts_csv(p.string());
  Run r;
  r.path = given;
  for (const Metric& m : kMetrics) r.values.push_back(t.column(m.column));
  const std::vector<double> qw = t.column("qw", false), qx = t.column("qx", false), qy = t.column("qy", false),
                            qz = t.column("qz", false);
  for (std::size_t i = 0; i < t.size(); ++i) r.orientation.push_back({qw[i], qx[i], qy[i], qz[i]});
  r.complete = t.complete_count();
  if (t.size() == 0) throw InputError(p.string(), "", "no impacts");
  return r;
}

std::vector<double> finite(const std::vector<double>& x) {
  std::vector<double> f;
  for (double v : x)
    if (std::isfinite(v)) f.push_back(v);
  return f;
}

// Steps of two histograms on one range, as an SVG panel at (x0, y0) of size w × h.
void svg_panel(std::ostringstream& s, double x0, double y0, double w, double h, const std::string& title,
               const dem::Histogram& a, const dem::Histogram& b) {
  std::uint64_t na = 0, nb = 0;
  for (auto c : a.counts) na += c;
  for (auto c : b.counts) nb += c;
  auto frac = [](std::uint64_t c, std::uint64_t n) { return n ? double(c) / double(n) : 0.0; };
  double fmax = 1e-300;
  for (std::size_t i = 0; i < a.counts.size(); ++i) fmax = std::max({fmax, frac(a.counts[i], na), frac(b.counts[i], nb)});
  s << "<g><rect x=\"" << x0 << "\" y=\"" << y0 << "\" width=\"" << w << "\" height=\"" << h
    << "\" fill=\"none\" stroke=\"#888\"/>\n<text x=\"" << x0 + 6 << "\" y=\"" << y0 + 16 << "\" font-size=\"13\">" << xml(title)
    << "</text>\n";
  auto path = [&](const dem::Histogram& hst, std::uint64_t n, const char* colour) {
    s << "<path fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1.5\" d=\"M" << x0 << "," << y0 + h;
    const std::size_t bins = hst.counts.size();
    for (std::size_t i = 0; i < bins; ++i) {
      const double y = y0 + h - (h - 24) * frac(hst.counts[i], n) / fmax;
      s << " L" << x0 + w * double(i) / double(bins) << "," << y << " L" << x0 + w * double(i + 1) / double(bins) << "," << y;
    }
    s << " L" << x0 + w << "," << y0 + h << "\"/>\n";
  };
  path(a, na, "#1f77b4");
  path(b, nb, "#d62728");
  char buf[320];
  std::snprintf(buf, sizeof buf, "<text x=\"%g\" y=\"%g\" font-size=\"11\">%.4g</text><text x=\"%g\" y=\"%g\" font-size=\"11\" text-anchor=\"end\">%.4g</text>\n",
                x0, y0 + h + 14, a.edges.front(), x0 + w, y0 + h + 14, a.edges.back());
  s << buf << "</g>\n";
}

}  // namespace

void add_compare(CLI::App& app, const GlobalOptions&, Action& action) {
  auto* cmd = app.add_subcommand("compare", "two impact runs: paired differences or two-sample tests, KS, common histograms");
  cmd->footer(
      "RUN_A, RUN_B: impact runs (the folder `qsphere impact -o` wrote, its impacts.csv or its\n"
      "summary.json). Compared: F_max (N), T_c (s), the most subspheres in contact, the restitution,\n"
      "over each run's complete impacts. Runs on the same orientations (every row's qw,qx,qy,qz equal:\n"
      "the same scene seed and sampling, e.g. another mass or rotation model) are paired: the mean of\n"
      "A - B impact by impact with its Student-t confidence interval, free of the orientation-to-\n"
      "orientation scatter. Others: Welch's t-test of the means. Both: the two-sample Kolmogorov-\n"
      "Smirnov distance with its asymptotic p-value (Stephens 1970), and histograms of both runs on\n"
      "one common range (--bins). --json: a qsphere-compare/1 record; --figure: an SVG of the\n"
      "histograms (A blue, B red).");
  struct Args {
    std::string a, b, output, figure;
    bool json = false;
    std::size_t bins = 40;
    double level = 0.95;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("run_a", a->a, "first run (folder, impacts.csv or summary.json)")->required();
  cmd->add_option("run_b", a->b, "second run")->required();
  cmd->add_flag("--json", a->json, "JSON output (qsphere-compare/1)");
  cmd->add_option("--bins", a->bins, "histogram bins on the common range")->capture_default_str()->check(in_range(std::size_t(1), std::size_t(10000)));
  cmd->add_option("--level", a->level, "confidence level of the intervals")->capture_default_str()->check(in_range(0.5, 0.9999));
  cmd->add_option("--figure", a->figure, "write the histograms as an SVG figure");
  cmd->add_option("-o,--output", a->output, "write the table or record to this file (atomically) instead of stdout");
  cmd->callback([a, &action] {
    action = [a] {
      const Run A = read_run(a->a), B = read_run(a->b);
      const bool paired = A.orientation == B.orientation;
      nlohmann::json j = {{"format", "qsphere-compare/1"}, {"version", kVersion},
                          {"run_a", {{"path", A.path}, {"impacts", A.orientation.size()}, {"complete", A.complete}}},
                          {"run_b", {{"path", B.path}, {"impacts", B.orientation.size()}, {"complete", B.complete}}},
                          {"paired", paired}, {"level", a->level}, {"metrics", nlohmann::json::object()}};
      std::ostringstream o, svg;
      char buf[400];
      std::snprintf(buf, sizeof buf, "compare: %s (%zu impacts, %zu complete) vs %s (%zu impacts, %zu complete): %s\n",
                    A.path.c_str(), A.orientation.size(), A.complete, B.path.c_str(), B.orientation.size(), B.complete,
                    paired ? "the same orientations, paired" : "different orientations, two-sample tests");
      o << buf;
      std::snprintf(buf, sizeof buf, "%-16s %13s %13s %13s %13s %10s %8s %10s\n", "", "mean A", "mean B", "A - B", "+-", "p", "KS D",
                    "KS p");
      o << buf;
      const double W = 420, H = 200;
      svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << 2 * W + 60 << "\" height=\"" << 2 * H + 90 << "\">\n"
          << "<text x=\"20\" y=\"18\" font-size=\"13\">A (blue): " << xml(A.path) << "   B (red): " << xml(B.path) << "</text>\n";
      bool identical = paired;
      for (std::size_t k = 0; k < std::size(kMetrics); ++k) {
        const Metric& m = kMetrics[k];
        const std::vector<double> fa = finite(A.values[k]), fb = finite(B.values[k]);
        const dem::Statistic sa = dem::describe(fa), sb = dem::describe(fb);
        double diff = 0, half = 0, p = NAN;
        if (paired) {
          std::vector<double> d;
          for (std::size_t i = 0; i < A.values[k].size(); ++i)
            if (std::isfinite(A.values[k][i]) && std::isfinite(B.values[k][i])) d.push_back(A.values[k][i] - B.values[k][i]);
          std::tie(diff, half) = paired_difference(A.values[k], B.values[k], 1 - a->level);
          const dem::Statistic sd = dem::describe(d);
          if (sd.n >= 2 && sd.sd > 0) p = std::min(1.0, 2 * gsl_cdf_tdist_Q(std::abs(sd.mean) / (sd.sd / std::sqrt(double(sd.n))), double(sd.n - 1)));
          else if (sd.n >= 2) p = sd.mean == 0 ? 1 : 0, half = 0;
          for (double x : d) identical = identical && x == 0;
        } else {
          const dem::WelchTest w = dem::welch_test(fa, fb, a->level);
          diff = w.difference, half = w.half_width, p = w.p;
        }
        const double D = dem::ks_distance(fa, fb), Dp = dem::ks_p_value(D, fa.size(), fb.size());
        double lo = INFINITY, hi = -INFINITY;
        for (double x : fa) lo = std::min(lo, x), hi = std::max(hi, x);
        for (double x : fb) lo = std::min(lo, x), hi = std::max(hi, x);
        if (!(lo <= hi)) lo = hi = 0;
        // One value in both: dem::histogram widens the range by the one rule (geometry/base/histogram.hpp).
        const dem::Histogram ha = dem::histogram(fa, lo, hi, a->bins), hb = dem::histogram(fb, lo, hi, a->bins);
        j["metrics"][m.column] = {{"unit", m.unit},
                                  {"a", {{"mean", sa.mean}, {"sd", sa.sd}, {"n", sa.n}}},
                                  {"b", {{"mean", sb.mean}, {"sd", sb.sd}, {"n", sb.n}}},
                                  {"difference", diff}, {"half_width", half}, {"p", std::isfinite(p) ? nlohmann::json(p) : nlohmann::json()},
                                  {"test", paired ? "paired t" : "Welch t"},
                                  {"ks_distance", D}, {"ks_p", std::isfinite(Dp) ? nlohmann::json(Dp) : nlohmann::json()},
                                  {"histogram", {{"edges", ha.edges}, {"counts_a", ha.counts}, {"counts_b", hb.counts}}}};
        const std::string label = std::string(m.label) + (m.shown_unit[0] ? std::string(" (") + m.shown_unit + ")" : "");
        std::snprintf(buf, sizeof buf, "%-16s %13.6g %13.6g %13.4g %13.3g %10.3g %8.4f %10.3g\n", label.c_str(), sa.mean * m.shown,
                      sb.mean * m.shown, diff * m.shown, half * m.shown, p, D, Dp);
        o << buf;
        svg_panel(svg, 20 + double(k % 2) * (W + 20), 30 + double(k / 2) * (H + 30), W, H, label, ha, hb);
      }
      svg << "</svg>\n";
      o << (identical ? "the runs agree impact for impact: no difference\n"
                      : paired ? "+-: half-width of the paired-t interval; p: paired t-test\n"
                               : "+-: half-width of Welch's interval; p: Welch's t-test\n");
      j["identical"] = identical;
      if (!a->figure.empty()) write_file_atomic(a->figure, svg.str());
      write_result(a->json ? json_text(j, 2) + "\n" : o.str(), a->output);
      return 0;
    };
  });
}

}  // namespace qsphere::cli
