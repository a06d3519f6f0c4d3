// Two impact ensembles on the same orientations, compared impact by impact: the columns of
// impacts.csv by index and the paired difference of their means. SI units (N, s). Thread-safety:
// pure functions.
#pragma once

#include <filesystem>
#include <utility>
#include <vector>

namespace qsphere::cli {

/// f_max (N), t_contact (s) and contacts_max of impacts.csv by impact index, read by column name;
/// f and t are NaN for an impact that did not end within the time limit.
struct ImpactColumns {
  std::vector<double> f, t;  ///< NaN for incomplete impacts
  std::vector<int> contacts;
  std::vector<bool> complete;  ///< dem::ImpactTable::complete, per impact
};
ImpactColumns read_impact_columns(const std::filesystem::path& csv);

/// The fraction of the complete impacts in which more than one subsphere touched at
/// one instant (0 when none completed).
double multi_contact_fraction(const ImpactColumns& c);

/// Mean of x − y over the indices finite in both, with its two-sided confidence half-width at
/// level 1 − alpha (Student t; infinite below 2 pairs): runs that share their orientations
/// (same seed, same sampling) are compared without the orientation-to-orientation scatter.
std::pair<double, double> paired_difference(const std::vector<double>& x, const std::vector<double>& y, double alpha);

}  // namespace qsphere::cli
