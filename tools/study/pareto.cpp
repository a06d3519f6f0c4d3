// The Pareto front's tables and figure (tools/study/pareto.hpp). Percent of the reference's
// means. Thread-safety: pure functions.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "dem/ensemble.hpp"
#include "geometry/base/error.hpp"
#include "geometry/model/particle_io.hpp"
#include "tools/study/impact_comparison.hpp"
#include "tools/study/pareto.hpp"

namespace qsphere::cli {

namespace fs = std::filesystem;

namespace {

// The paired difference (candidate − reference) over the orientations both completed, relative
// to the reference's mean over them: mean and 95 % half-width, in %.
std::pair<double, double> paired_percent(const std::vector<double>& ref, const std::vector<double>& cand,
                                         const fs::path& source) {
  std::vector<double> r;
  for (std::size_t i = 0; i < ref.size() && i < cand.size(); ++i)
    if (std::isfinite(ref[i]) && std::isfinite(cand[i])) r.push_back(ref[i]);
  if (r.size() < 2) throw InputError(source.string(), "", "fewer than 2 impacts completed in both ensembles");
  const auto [d, ci] = paired_difference(cand, ref, 0.05);
  const double m = dem::describe(r).mean;
  return {100 * d / m, 100 * ci / m};
}

std::vector<double> finite_of(const std::vector<double>& x) {
  std::vector<double> y;
  for (double v : x)
    if (std::isfinite(v)) y.push_back(v);
  return y;
}

std::string pfmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

struct Point {
  std::string weight, name;
  double depth = 0, contact_goal = NAN, f = 0, fci = 0, t = 0, tci = 0, ks = 0, multi = 0, multi_ref = 0;
  bool meets = false;
};

// The front as an SVG scatter: held-out depth error against |ΔF_max| and |ΔT_c| (%), each point
// labelled by its weight; dashed lines at the 1 % bars.
std::string front_svg(const std::vector<Point>& pts, std::size_t n) {
  const double W = 640, H = 420, L = 70, R = 20, T = 40, B = 60;
  double xmax = 1.2, ymax = 1.2;
  for (const auto& p : pts) xmax = std::max(xmax, 1.1 * p.depth), ymax = std::max({ymax, 1.1 * std::abs(p.f), 1.1 * std::abs(p.t)});
  auto X = [&](double x) { return L + (W - L - R) * x / xmax; };
  auto Y = [&](double y) { return H - B - (H - T - B) * y / ymax; };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << W / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">N = " << n
    << ": impact difference against depth similarity (weights W of g_depth + W g_contact)</text>\n"
    << "<line x1=\"" << L << "\" y1=\"" << H - B << "\" x2=\"" << W - R << "\" y2=\"" << H - B << "\" stroke=\"black\"/>\n"
    << "<line x1=\"" << L << "\" y1=\"" << T << "\" x2=\"" << L << "\" y2=\"" << H - B << "\" stroke=\"black\"/>\n";
  for (int i = 0; i <= 5; ++i) {
    const double x = xmax * i / 5, y = ymax * i / 5;
    s << "<text x=\"" << X(x) << "\" y=\"" << H - B + 18 << "\" text-anchor=\"middle\">" << pfmt("%.2g", x) << "</text>\n"
      << "<text x=\"" << L - 8 << "\" y=\"" << Y(y) + 4 << "\" text-anchor=\"end\">" << pfmt("%.2g", y) << "</text>\n";
  }
  s << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 18 << "\" text-anchor=\"middle\">held-out depth histogram error (%)</text>\n"
    << "<text transform=\"translate(18," << (T + H - B) / 2 << ") rotate(-90)\" text-anchor=\"middle\">|DEM mean difference| vs reference (%)</text>\n"
    << "<line x1=\"" << X(1) << "\" y1=\"" << T << "\" x2=\"" << X(1) << "\" y2=\"" << H - B << "\" stroke=\"grey\" stroke-dasharray=\"4 4\"/>\n"
    << "<line x1=\"" << L << "\" y1=\"" << Y(1) << "\" x2=\"" << W - R << "\" y2=\"" << Y(1) << "\" stroke=\"grey\" stroke-dasharray=\"4 4\"/>\n";
  for (const auto& p : pts) {
    s << "<circle cx=\"" << X(p.depth) << "\" cy=\"" << Y(std::abs(p.f)) << "\" r=\"5\" fill=\"#1f77b4\"/>\n"
      << "<rect x=\"" << X(p.depth) - 4 << "\" y=\"" << Y(std::abs(p.t)) - 4 << "\" width=\"8\" height=\"8\" fill=\"#ff7f0e\"/>\n"
      << "<text x=\"" << X(p.depth) + 8 << "\" y=\"" << Y(std::abs(p.f)) - 6 << "\">W=" << p.weight << "</text>\n";
  }
  s << "<circle cx=\"" << W - 170 << "\" cy=\"" << T + 10 << "\" r=\"5\" fill=\"#1f77b4\"/><text x=\"" << W - 160 << "\" y=\""
    << T + 14 << "\">mean F_max</text>\n"
    << "<rect x=\"" << W - 174 << "\" y=\"" << T + 26 << "\" width=\"8\" height=\"8\" fill=\"#ff7f0e\"/><text x=\"" << W - 160
    << "\" y=\"" << T + 34 << "\">mean T_c</text>\n</svg>\n";
  return s.str();
}

}  // namespace

// The front's tables and figure from the particles and impacts a pareto plan wrote.
std::map<fs::path, std::string> pareto_tables(const fs::path& out, const std::vector<std::string>& weights, std::size_t n) {
  const ImpactColumns ref = read_impact_columns(out / "impacts/reference/impacts.csv");
  const std::vector<double> ref_f = finite_of(ref.f);
  const double ref_multi = multi_contact_fraction(ref);
  std::vector<Point> pts;
  for (const auto& w : weights) {
    Point p;
    p.weight = w;
    p.name = "w" + w;
    const ParticleFile pf = read_particle((out / "particles" / (p.name + ".json")).string());
    p.depth = pf.meta.at("histogram_error_heldout_percent");
    if (pf.meta.contains("contact")) p.contact_goal = pf.meta["contact"].at("goal_heldout");
    const fs::path csv = out / "impacts" / p.name / "impacts.csv";
    const ImpactColumns c = read_impact_columns(csv);
    if (c.f.size() != ref.f.size()) throw InputError(csv.string(), "", "not the reference's number of impacts");
    std::tie(p.f, p.fci) = paired_percent(ref.f, c.f, csv);
    std::tie(p.t, p.tci) = paired_percent(ref.t, c.t, csv);
    p.ks = dem::ks_distance(ref_f, finite_of(c.f));
    p.multi = multi_contact_fraction(c);
    p.multi_ref = ref_multi;
    p.meets = p.depth <= 1 && std::abs(p.f) <= 1 && std::abs(p.t) <= 1 && p.ks <= 0.05;
    pts.push_back(p);
  }
  std::ostringstream csv, md;
  csv << "weight,n,particle,depth_error_heldout_percent,contact_goal_heldout,f_max_diff_percent,f_max_diff_ci95_percent,"
         "t_contact_diff_percent,t_contact_diff_ci95_percent,ks_f_max,multi_contact_fraction,multi_contact_fraction_reference,"
         "meets_bars\n";
  md << "| W | N | depth error held out (%) | g_contact held out | ΔF_max (%) ± 95 % | ΔT_c (%) ± 95 % | KS(F_max) | multi-contact (ref) | all bars |\n"
     << "|---:|---:|---:|---:|---:|---:|---:|---:|:---:|\n";
  for (const auto& p : pts) {
    csv << p.weight << "," << n << ",particles/" << p.name << ".json," << format_double(p.depth) << ","
        << (std::isnan(p.contact_goal) ? "" : format_double(p.contact_goal)) << "," << format_double(p.f) << ","
        << format_double(p.fci) << "," << format_double(p.t) << "," << format_double(p.tci) << "," << format_double(p.ks) << ","
        << format_double(p.multi) << "," << format_double(p.multi_ref) << "," << (p.meets ? 1 : 0) << "\n";
    md << "| " << p.weight << " | " << n << " | " << pfmt("%.3f", p.depth) << " | "
       << (std::isnan(p.contact_goal) ? std::string("–") : pfmt("%.4f", p.contact_goal)) << " | " << pfmt("%+.2f", p.f) << " ± "
       << pfmt("%.2f", p.fci) << " | " << pfmt("%+.2f", p.t) << " ± " << pfmt("%.2f", p.tci) << " | " << pfmt("%.3f", p.ks) << " | "
       << pfmt("%.3f", p.multi) << " (" << pfmt("%.3f", p.multi_ref) << ") | " << (p.meets ? "yes" : "no") << " |\n";
  }
  md << "\nBars: depth error ≤ 1 %, |ΔF_max| and |ΔT_c| ≤ 1 %, KS ≤ 0.05 (DEM, the reference's orientations), on the\n"
     << "point estimates; KS's own noise is about 1.36·√(2/n) at the 5 % level (0.019 for n = 10⁴ impacts).\n";
  return {{out / "pareto.csv", csv.str()}, {out / "pareto.md", md.str()}, {out / "pareto.svg", front_svg(pts, n)}};
}


}  // namespace qsphere::cli
