// Edit distance between names, for "did you mean ...?" hints on misspelt
// keys, choices and material names.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace talus::pipeline {

// Optimal-string-alignment distance: insertions, deletions, substitutions and
// swaps of neighbouring characters each count one.
std::size_t edit_distance(std::string_view first, std::string_view second);

// The candidate nearest to `name`, when it is close enough to be a likely
// typo (at most 1 edit for names up to 4 characters, 2 up to 8, else 3).
std::optional<std::string> nearest_name(std::string_view name, const std::vector<std::string>& candidates);

}  // namespace talus::pipeline
