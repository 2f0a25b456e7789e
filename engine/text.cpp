#include "engine/text.hpp"

#include <algorithm>
#include <vector>

namespace htmsph {

std::size_t edit_distance(std::string_view a, std::string_view b, LetterCase letter_case) {
  const bool fold = letter_case == LetterCase::ignore;
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      const char x = fold ? ascii_lower(a[i - 1]) : a[i - 1];
      const char y = fold ? ascii_lower(b[j - 1]) : b[j - 1];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (x == y ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string toml_string_literal(std::string_view s) {
  static constexpr char hex[] = "0123456789abcdef";
  std::string out = "\"";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      out += "\\u00";
      out += hex[u >> 4];
      out += hex[u & 15];
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::vector<std::string> split(std::string_view s, char separator) {
  std::vector<std::string> out;
  for (std::size_t pos = 0;;) {
    const std::size_t at = s.find(separator, pos);
    out.emplace_back(s.substr(pos, at == std::string_view::npos ? std::string_view::npos : at - pos));
    if (at == std::string_view::npos) return out;
    pos = at + 1;
  }
}

}  // namespace htmsph
