#pragma once
/// @file
/// "did you mean 'x2'?" for a name that is not known: the closest known name by edit distance
/// (Levenshtein), offered when it is at most 2 edits away. Used for scenario keys, variables in
/// expressions, controller names and command-line values alike, so every such message reads the
/// same.

#include <algorithm>
#include <string>
#include <string_view>
#include <vector>

namespace sdre {

/// The Levenshtein distance between a and b (insertions, deletions and substitutions).
inline std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

/// The known name closest to `name` when it is at most 2 edits away (the first of equals, in the
/// order given), or "" when none is.
inline std::string ClosestName(std::string_view name, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_distance = 3;
  for (const std::string& candidate : known) {
    const std::size_t d = EditDistance(name, candidate);
    if (d < best_distance) {
      best_distance = d;
      best = candidate;
    }
  }
  return best;
}

/// "did you mean 'x'? " (with the trailing space) or "" (see ClosestName).
inline std::string DidYouMean(std::string_view name, const std::vector<std::string>& known) {
  const std::string best = ClosestName(name, known);
  return best.empty() ? std::string() : "did you mean '" + best + "'? ";
}

}  // namespace sdre
