// The nearest of a list of valid names to a misspelt one, for "did you mean" in errors (scene
// keys, subcommands, options). Units: none. Thread-safety: pure functions. Header-only, shared by
// geometry/, dem/ and tools/ like error.hpp.
#pragma once

#include <algorithm>
#include <cctype>
#include <string>
#include <string_view>
#include <vector>

namespace qsphere {

/// Levenshtein distance between `a` and `b`, ignoring case (insertions, deletions, substitutions).
inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  auto lower = [](char c) { return char(std::tolower(static_cast<unsigned char>(c))); };
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// The name in `names` nearest to `word`, or "" when none is within max(2, |word|/3) edits (or
/// has `word` as a prefix: "--max-sec" finds "--max-seconds"): far guesses help nobody.
inline std::string nearest_name(std::string_view word, const std::vector<std::string>& names) {
  std::string best;
  std::size_t d_best = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& n : names) {
    std::size_t d = edit_distance(word, n);
    if (word.size() >= 4 && n.size() > word.size() && std::string_view(n).substr(0, word.size()) == word) d = std::min<std::size_t>(d, 1);
    if (d < d_best) d_best = d, best = n;
  }
  return best;
}

}  // namespace qsphere
