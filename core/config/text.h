#pragma once
// Small text helpers shared by the configuration files (internal to rs_config).

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/config/trim.h"

namespace rotorsweep::config {

/// Joins with a separator.
std::string Join(const std::vector<std::string>& parts, std::string_view sep);

/// Levenshtein distance (insertions, deletions, substitutions; adjacent transposition counts 1).
std::size_t EditDistance(std::string_view a, std::string_view b);

/// The candidate closest to `word` when it is close enough to be a plausible typo (distance at most
/// max(1, size/3), ties broken by order), else nullopt.
std::optional<std::string> ClosestMatch(std::string_view word,
                                        const std::vector<std::string>& candidates);

/// A short echo of a JSON value for messages: "yes" quoted, 2.5, true, null, an object, an array.
std::string DescribeJsonValue(const nlohmann::json& v);

/// Escapes one JSON pointer reference token ("~" -> "~0", "/" -> "~1").
std::string EscapePointerToken(std::string_view token);

/// "/" followed by the escaped token: the pointer suffix for one object key.
std::string PointerToken(std::string_view token);

/// Splits a JSON pointer into unescaped reference tokens; "" is the root (no tokens). Throws
/// std::invalid_argument when the pointer does not start with "/" or has a bad "~" escape.
std::vector<std::string> SplitPointer(std::string_view pointer);

}  // namespace rotorsweep::config
