// "Did you mean ...?" for names typed by users: the closest candidate by optimal-string-alignment
// (Damerau-Levenshtein) distance, if it is close enough to be a plausible typo.
#pragma once

#include <algorithm>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace onsac {

// Edit distance counting insertions, deletions, substitutions and adjacent transpositions.
inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::size_t> prev2(m + 1), prev(m + 1), cur(m + 1);
  for (std::size_t j = 0; j <= m; ++j) prev[j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        cur[j] = std::min(cur[j], prev2[j - 2] + 1);
    }
    prev2.swap(prev);
    prev.swap(cur);
  }
  return prev[m];
}

// The candidate closest to `typed` if its distance is at most max(1, len/3) (ties: the first).
template <class Range>
std::optional<std::string> closest_match(std::string_view typed, const Range& candidates) {
  std::optional<std::string> best;
  std::size_t best_d = std::max<std::size_t>(1, typed.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::string_view cv(c);
    const std::size_t d = edit_distance(typed, cv);
    if (d < best_d) {
      best_d = d;
      best = std::string(cv);
    }
  }
  return best;
}

}  // namespace onsac
