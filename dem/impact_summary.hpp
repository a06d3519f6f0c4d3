// The summary of an impact ensemble (summary.json of `qsphere impact`, without its "run" block):
// statistics over the impacts that ended, histograms, the single-contact prediction against the
// simulation, and the scene as run. SI units. Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>

#include "dem/impact.hpp"
#include "dem/scene.hpp"

namespace qsphere::dem {

/// summary.json (format qsphere-impacts/1) of the impacts `all` of scene `s` run by `engine`
/// (built from `o`) for the particle file `particle`, orientations from `seed`; `version` is
/// the program's. The caller adds the machine-dependent "run" block (wall time, threads).
nlohmann::json impact_summary(const Scene& s, const ImpactOptions& o, const ImpactEngine& engine, const std::string& particle,
                              std::uint64_t seed, std::span<const ImpactResult> all, const std::string& version);

/// One column's statistics in summary.json, over the complete impacts (NaN where none completed).
struct SummaryStatistic {
  double mean = 0, sd = 0, ci95 = 0, min = 0, max = 0;
  std::uint64_t n = 0;
};

/// summary.json read back, the reader beside the writer: the fields other programs use, typed and
/// checked when read (InputError naming the file and the key); `json` is the whole record.
struct ImpactSummaryFile {
  std::string source;
  nlohmann::json json;
  std::uint64_t count = 0, incomplete = 0;
  double mass_kg = 0;        ///< the scene's particle mass
  std::string orientation;  ///< the scene's orientation sampling
  /// The statistics of impacts.csv's column `name`; InputError naming the file when absent.
  SummaryStatistic statistic(std::string_view name) const;
  /// The "prediction" block (single-contact prediction against the simulation).
  const nlohmann::json& prediction() const;
};
ImpactSummaryFile parse_impact_summary(const std::string& text, const std::string& source);
/// Reads and parses the file `path`.
ImpactSummaryFile read_impact_summary(const std::string& path);

}  // namespace qsphere::dem
