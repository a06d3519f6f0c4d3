// The realisations part of `qsphere reproduce --realisations R`: from each realisation's impact
// summary (OUT/impacts/<sample>-<r>/summary.json), Table 3 (spread of the realisation means per
// sample), the analysis of variance across a–d and the reference, the trend with N and the
// realisations a study needs (OUT/realisations.json), and the report's section on them.
// Forces in N, times in s. Thread-safety: pure functions of the files they read.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace qsphere::cli {

struct RealisationSample {
  std::string name;  ///< reference, a, b, c, d: realisation r's impacts are in impacts/<name>-<r>/
  std::size_t n = 0; ///< its subspheres
};

/// table3.md, table3.csv and realisations.json (paths under `out`) with their contents.
std::map<std::filesystem::path, std::string> realisation_tables(const std::filesystem::path& out,
                                                                const std::vector<RealisationSample>& samples,
                                                                std::size_t realisations);

/// The report's section, read from OUT/realisations.json and OUT/table3.md.
std::string realisations_section(const std::filesystem::path& out, bool plots);

}  // namespace qsphere::cli
