// The owner and runner-up per direction that both optimiser goals keep incrementally: the two
// largest values offered and who offered them (shape_problem: effective exit distances;
// contact_term: supports). Normalised units (R = 1), as offered. Thread-safety: a pure function
// on the caller's values.
#pragma once

#include <cstdint>

namespace qsphere::optimize {

/// Offers value h of subsphere j to the running top two (h1 ≥ h2, owners o1 and o2): a strictly
/// larger value displaces (a tie keeps the earlier offer, so the owner of equal supports is the
/// lower index when offered in index order). Returns whether h entered the top two.
inline bool offer_top_two(double h, std::uint32_t j, double& h1, std::uint32_t& o1, double& h2, std::uint32_t& o2) {
  if (h > h1) {
    h2 = h1, o2 = o1;
    h1 = h, o1 = j;
    return true;
  }
  if (h > h2) {
    h2 = h, o2 = j;
    return true;
  }
  return false;
}

}  // namespace qsphere::optimize
