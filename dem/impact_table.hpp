// The impact table (impacts.csv): one schema of named columns, from which the writer makes every
// row and by whose names the readers (the study's report, the plots) find theirs. SI units (N, s,
// m/s, rad/s); quaternions map body to world. Thread-safety: pure functions and constants.
#pragma once

#include <Eigen/Geometry>
#include <array>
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

}  // namespace qsphere::dem
