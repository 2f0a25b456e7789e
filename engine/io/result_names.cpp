// Names and number text shared by the parts of ResultWriter (engine/io/result_writer_impl.hpp).
#include <algorithm>
#include <array>
#include <charconv>
#include <cstdio>

#include "engine/io/result_writer_impl.hpp"

namespace htmsph::result_names {

std::string frame_name(std::int64_t k) {
  std::array<char, 32> buf{};
  std::snprintf(buf.data(), buf.size(), "%06lld", static_cast<long long>(k));
  return buf.data();
}

std::string number(double value) {
  std::array<char, 32> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return {buf.data(), result.ptr};
}

std::string join(const std::vector<std::string>& parts, char separator) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += separator;
    out += parts[i];
  }
  return out;
}

std::vector<std::string> component_names(const std::string& field, std::size_t columns) {
  if (columns == 4 && field == "sigma") return {"xx", "yy", "xy", "zz"};
  if (columns == 2) return {"x", "y"};
  if (columns == 3) return {"x", "y", "z"};
  std::vector<std::string> names;
  for (std::size_t c = 0; c < columns; ++c) names.push_back(std::to_string(c));
  return names;
}


namespace {

bool name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-' || c == '.';
}

}  // namespace

bool valid_name(const std::string& name) {
  if (name.empty() || name.front() == '.') return false;
  return std::all_of(name.begin(), name.end(), name_char);
}

std::string safe_name(const std::string& name) {
  std::string out = name.empty() ? "_" : name;
  for (char& c : out) {
    if (!name_char(c)) c = '_';
  }
  if (out.front() == '.') out.front() = '_';
  return out;
}

}  // namespace htmsph::result_names
