// Paired comparison of impact ensembles. SI units. Thread-safety: pure functions.
#include "tools/study/impact_comparison.hpp"

#include <gsl/gsl_cdf.h>

#include <cmath>

#include "dem/ensemble.hpp"
#include "dem/impact_table.hpp"
#include "tools/cli_support.hpp"

namespace qsphere::cli {

// The names are checked against the table's one schema when this compiles.
static_assert(dem::impact_column("f_max") < dem::kImpactColumns.size() &&
              dem::impact_column("t_contact") < dem::kImpactColumns.size() &&
              dem::impact_column("contacts_max") < dem::kImpactColumns.size() &&
              dem::impact_column("complete") < dem::kImpactColumns.size());

ImpactColumns read_impact_columns(const std::filesystem::path& csv) {
  const dem::ImpactTable table = dem::read_impacts_csv(csv.string());
  ImpactColumns c;
  c.f = table.column("f_max");
  c.t = table.column("t_contact");
  for (double n : table.column("contacts_max", false)) c.contacts.push_back(int(n));
  for (std::size_t i = 0; i < table.size(); ++i) c.complete.push_back(table.complete(i));
  return c;
}

double multi_contact_fraction(const ImpactColumns& c) {
  std::size_t complete = 0, multi = 0;
  for (std::size_t i = 0; i < c.complete.size() && i < c.contacts.size(); ++i)
    if (c.complete[i]) ++complete, multi += c.contacts[i] > 1;
  return complete ? double(multi) / double(complete) : 0.0;
}

std::pair<double, double> paired_difference(const std::vector<double>& x, const std::vector<double>& y, double alpha) {
  std::vector<double> d;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(y[i])) d.push_back(x[i] - y[i]);
  const dem::Statistic st = dem::describe(d);
  if (d.size() < 2) return {st.mean, INFINITY};
  return {st.mean, gsl_cdf_tdist_Pinv(1 - alpha / 2, double(d.size() - 1)) * st.sd / std::sqrt(double(d.size()))};
}

}  // namespace qsphere::cli
