#pragma once
// Text helpers shared by the scene parser, the units and the sweep files: the edit distance
// behind the "did you mean" hints and the TOML basic string literal of a value.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace htmsph {

/// 'A'-'Z' to 'a'-'z'; every other char as it is.
inline char ascii_lower(char c) {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

enum class LetterCase { exact, ignore };

/// The Levenshtein distance between a and b (insertions, deletions and substitutions of one
/// char each); with LetterCase::ignore, ASCII letters that differ only in case are equal.
std::size_t edit_distance(std::string_view a, std::string_view b,
                          LetterCase letter_case = LetterCase::exact);

/// The TOML basic string literal of s: in double quotes, '"' and '\' escaped, control
/// characters and DEL as \u00XX; a TOML reader reads back s.
std::string toml_string_literal(std::string_view s);

/// The parts of s between `separator`s ("a,,b" -> "a", "", "b"; "" -> one empty part).
std::vector<std::string> split(std::string_view s, char separator);

}  // namespace htmsph
