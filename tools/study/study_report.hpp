// report.md of `qsphere reproduce`: the study's tables and figures in words and numbers, from the
// files a reproduction wrote. SI units in the text. Thread-safety: pure function of those files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace qsphere::cli {

/// A rerun of the reference's impacts with one of the scene's modelling choices changed.
struct StudyVariant {
  enum Kind { orientation, mass, rotation } kind;
  std::string dir;                ///< OUT/impacts/<dir>
  std::string label;              ///< the report's name for it, e.g. "orientations uniform (Haar)"
  std::vector<std::string> args;  ///< the `impact` options that make it, e.g. {"--mass", "solid"}
  bool paired;                    ///< same orientations as the scene's run: compared impact by impact
};

/// report.md of a reproduction in `out` (tools/study/study_report.cpp); `variants` as run; with
/// `realisations` > 1 the section on them (tools/study/study_realisations.hpp); with
/// `equivalent_weight` > 0 the section on the impact-equivalent particles a*–d* closes it.
std::string study_report(const std::filesystem::path& out, const std::string& scene, std::uint64_t seed,
                         std::uint64_t impacts, const std::string& optimize_budget, bool plots,
                         const std::vector<StudyVariant>& variants, std::size_t realisations = 1,
                         double equivalent_weight = 0);

}  // namespace qsphere::cli
