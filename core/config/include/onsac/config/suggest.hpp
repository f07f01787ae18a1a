// Near-miss suggestions for unknown keys, plugin names, tasks and choices.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace onsac::config {

// Optimal-string-alignment (restricted Damerau-Levenshtein) distance: insertions, deletions,
// substitutions and transpositions of adjacent characters each cost 1.
std::size_t edit_distance(std::string_view a, std::string_view b);

// The candidate closest to `word` if it is close enough to be a plausible typo (a case-only
// difference, or an edit distance of at most max(1, (|word| + 2) / 4)); ties go to the first.
std::optional<std::string> suggest(std::string_view word, std::span<const std::string> candidates);

}  // namespace onsac::config
