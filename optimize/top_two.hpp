// The owner and runner-up per direction that both optimiser goals keep incrementally: the two
// largest values offered and who offered them (shape_problem: effective exit distances;
// contact_term: supports), and their update when one subsphere moves. Normalised units (R = 1),
// as offered. Thread-safety: pure functions on the caller's values.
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

/// Subsphere k's value at a direction is now h, every other value unchanged: updates the top two
/// (h1 ≥ h2, owners o1, o2; `floor` and `none` the values and owner of an empty place). Only when
/// k held a place that h cannot keep are the two recounted, from empty: k first, then
/// `others(offer)`, which must call offer(value, j) for every other subsphere j in index order
/// (so on a recount an exact tie goes to k, not to the lower index).
/// A value at or below `floor` holds no place. Returns false when neither place was k's nor is now.
template <class Others>
bool update_top_two(double h, std::uint32_t k, double& h1, std::uint32_t& o1, double& h2, std::uint32_t& o2, double floor,
                    std::uint32_t none, Others&& others) {
  if (o1 == k) {
    if (h >= h2 && h > floor) {
      h1 = h;
      return true;
    }
  } else if (h > h1) {
    h2 = h1, o2 = o1;
    h1 = h, o1 = k;
    return true;
  } else if (o2 != k) {
    if (!(h > h2)) return false;
    h2 = h, o2 = k;
    return true;
  }
  h1 = h2 = floor;
  o1 = o2 = none;
  offer_top_two(h, k, h1, o1, h2, o2);
  others([&](double hj, std::uint32_t j) { offer_top_two(hj, j, h1, o1, h2, o2); });
  return true;
}

}  // namespace qsphere::optimize
