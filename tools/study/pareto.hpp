// The Pareto front of `qsphere pareto`: per contact weight W, the held-out depth error against the
// paired DEM differences from the reference (F_max, T_c), KS(F_max) and the multi-contact
// fraction; as CSV, a Markdown table and an SVG figure. Percent of the reference's means.
// Thread-safety: pure function of the files it reads.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace qsphere::cli {

/// The front's files (OUT/pareto.csv, pareto.md, pareto.svg → their text) from the particles
/// (OUT/particles/wW.json) and impacts (OUT/impacts/{reference,wW}/impacts.csv) a pareto plan
/// wrote; `n` the subsphere count. InputError naming a file that does not hold what it must.
std::map<std::filesystem::path, std::string> pareto_tables(const std::filesystem::path& out,
                                                           const std::vector<std::string>& weights, std::size_t n);

}  // namespace qsphere::cli
