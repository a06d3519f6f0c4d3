// Directions as text: the lines `qsphere rho` reads, 'x y z' (any non-zero length) or 'phi psi'
// in radians. Unit vectors from O in the particle frame. Thread-safety: pure function.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace qsphere {

/// u scaled to unit length the way the direction readers do (by its largest component first, so
/// 1e300 and 1e-200 stay finite); nullopt for a zero or non-finite vector. Any reader of
/// directions (a file, a numpy array) gives the same unit vector, hence the same ρ, bit for bit.
std::optional<Eigen::Vector3d> unit_direction(Eigen::Vector3d u);

/// Lines of 3 numbers 'x y z' (or, with `angles`, 2 numbers 'phi psi', radians, u = (sin φ cos ψ,
/// sin φ sin ψ, cos φ)) separated by blanks, tabs or commas; blank lines and lines starting with
/// '#' are skipped. Each direction is returned normalised (scaled by its largest component first,
/// so 1e300 and 1e-200 stay finite). A malformed line, a non-finite number or a zero vector is an
/// InputError naming `source` and the line.
std::vector<Eigen::Vector3d> parse_direction_lines(std::string_view text, const std::string& source, bool angles);

}  // namespace qsphere
