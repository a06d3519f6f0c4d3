// The impact table (impacts.csv): one schema of named columns, from which the writer makes every
// row and by whose names the readers (the study's report, the plots) find theirs. SI units (N, s,
// m/s, rad/s); quaternions map body to world. Thread-safety: pure functions and constants.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <vector>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>

#include "dem/impact.hpp"

namespace qsphere::dem {

/// The columns of impacts.csv, in order.
inline constexpr std::array<std::string_view, 26> kImpactColumns = {
    "index", "qw", "qx", "qy", "qz", "contacts_max", "contacts_distinct", "f_max", "t_contact", "t_in_contact",
    "contact_phases", "vx", "vy", "vz", "wx", "wy", "wz", "restitution", "rotational_energy_fraction", "energy_error",
    "steps", "complete", "first_subsphere", "f_max_single", "t_contact_single", "multi_contact_predicted"};

/// Whether each column holds a count or an index (printed as an integer).
inline constexpr std::array<bool, kImpactColumns.size()> kImpactIntegerColumns = {
    true,  false, false, false, false, true,  true,  false, false, false, true, false, false,
    false, false, false, false, false, false, false, true,  true,  true,  false, false, true};

/// The position of column `name` in kImpactColumns, or kImpactColumns.size() when there is none.
constexpr std::size_t impact_column(std::string_view name) {
  for (std::size_t i = 0; i < kImpactColumns.size(); ++i)
    if (kImpactColumns[i] == name) return i;
  return kImpactColumns.size();
}

/// The value of column `column` for impact `index` with orientation q and result r, as a double
/// (counts and the 0/1 `complete` exactly).
double impact_value(std::size_t column, std::size_t index, const Eigen::Quaterniond& q, const ImpactResult& r);

/// impacts.csv: the header, then one row per impact; numbers as shortest round-trip decimals.
std::string impacts_csv(std::span<const Eigen::Quaterniond> q, std::span<const ImpactResult> r);

/// impacts.csv read back by column name, the reader beside the writer: each impact's values as
/// doubles in kImpactColumns order (the written decimals round-trip exactly).
struct ImpactTable {
  std::string source;  ///< the file, for errors
  std::vector<std::array<double, kImpactColumns.size()>> rows;
  std::array<bool, kImpactColumns.size()> present{};  ///< columns the file has (older files lack some)
  std::size_t size() const { return rows.size(); }
  /// The one definition of a complete impact: its `complete` column is 1 (the particle left the
  /// wall for good before max_time); only complete impacts enter statistics.
  bool complete(std::size_t i) const;
  std::size_t complete_count() const;
  /// Column `name` per impact; with complete_only, NaN for the incomplete ones. InputError naming
  /// the file when it has no such column.
  std::vector<double> column(std::string_view name, bool complete_only = true) const;
};

/// Parses impacts.csv text; `source` names it in errors. InputError naming the file, row and
/// column for a cell that is not a number, or when the columns `index` and `complete` are absent.
ImpactTable parse_impacts_csv(const std::string& text, const std::string& source);
/// Reads and parses the file `path`.
ImpactTable read_impacts_csv(const std::string& path);

}  // namespace qsphere::dem
