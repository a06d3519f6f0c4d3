// The summary of an impact ensemble (summary.json of `qsphere impact`, without its "run" block):
// statistics over the impacts that ended, histograms, the single-contact prediction against the
// simulation, and the scene as run. SI units. Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "dem/impact.hpp"
#include "dem/scene.hpp"

namespace qsphere::dem {

/// summary.json (format qsphere-impacts/1) of the impacts `all` of scene `s` run by `engine`
/// (built from `o`) for the particle file `particle`, orientations from `seed`; `version` is
/// the program's. The caller adds the machine-dependent "run" block (wall time, threads).
nlohmann::json impact_summary(const Scene& s, const ImpactOptions& o, const ImpactEngine& engine, const std::string& particle,
                              std::uint64_t seed, std::span<const ImpactResult> all, const std::string& version);

}  // namespace qsphere::dem
