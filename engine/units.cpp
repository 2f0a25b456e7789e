// A small unit algebra for scene files: "value unit" strings into SI quantities.
//
// Grammar of a unit expression (whitespace, '*', '.' and U+00B7 multiply; '/' divides by
// the next factor only, so "J/(kg K)" needs its parentheses and "J/kg/K" means the same):
//   expr   := factor { [op] factor }
//   factor := ( '(' expr ')' | '1' | symbol ) [ '^' [+-] digits | '²' | '³' ]
//   symbol := [prefix] base        prefix: n u µ m c k M G
#include "engine/units.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include "engine/text.hpp"

namespace htmsph {
namespace {

Dimension operator+(const Dimension& a, const Dimension& b) {
  return {a.length + b.length, a.mass + b.mass, a.time + b.time,
          a.temperature + b.temperature};
}
Dimension operator*(const Dimension& a, int k) {
  return {a.length * k, a.mass * k, a.time * k, a.temperature * k};
}

/// A unit: the factor to SI and the dimension.
struct Unit {
  double scale = 1.0;
  Dimension dimension{};
};

struct BaseUnit {
  std::string_view symbol;
  double scale;
  Dimension dimension;
  bool prefixable;
};

constexpr Dimension mass_dim{0, 1, 0, 0};
constexpr Dimension force_dim{1, 1, -2, 0};
constexpr Dimension energy_dim{2, 1, -2, 0};
constexpr Dimension power_dim{2, 1, -3, 0};
constexpr double darcy = 9.869233e-13;  // m^2

constexpr std::array<BaseUnit, 23> base_units{{
    {"m", 1.0, dim::length, true},
    {"g", 1e-3, mass_dim, true},
    {"s", 1.0, dim::time, true},
    {"min", 60.0, dim::time, false},
    {"h", 3600.0, dim::time, false},
    {"Hz", 1.0, dim::inverse_time, true},
    {"d", 86400.0, dim::time, false},
    {"K", 1.0, dim::temperature, true},
    {"degC", 1.0, dim::temperature, false},
    {"\xC2\xB0" "C", 1.0, dim::temperature, false},  // °C
    {"Pa", 1.0, dim::pressure, true},
    {"bar", 1e5, dim::pressure, true},
    {"N", 1.0, force_dim, true},
    {"J", 1.0, energy_dim, true},
    {"W", 1.0, power_dim, true},
    {"darcy", darcy, dim::area, true},
    {"D", darcy, dim::area, true},  // for mD
    {"deg", std::numbers::pi / 180.0, dim::none, false},
    {"\xC2\xB0", std::numbers::pi / 180.0, dim::none, false},  // °
    {"rad", 1.0, dim::none, true},
    {"%", 0.01, dim::none, false},
    {"L", 1e-3, Dimension{3, 0, 0, 0}, true},
    {"t", 1e3, mass_dim, false},  // tonne
}};

struct Prefix {
  std::string_view symbol;
  double factor;
  bool ascii;  // offered in suggestions
};

constexpr std::array<Prefix, 10> prefixes{{
    {"n", 1e-9, true},
    {"u", 1e-6, true},
    {"\xC2\xB5", 1e-6, false},  // µ micro sign
    {"\xCE\xBC", 1e-6, false},  // μ Greek mu
    {"m", 1e-3, true},
    {"c", 1e-2, true},
    {"k", 1e3, true},
    {"M", 1e6, true},
    {"G", 1e9, true},
    {"T", 1e12, false},
}};

std::optional<Unit> lookup_symbol(std::string_view s) {
  for (const auto& b : base_units) {
    if (b.symbol == s) return Unit{b.scale, b.dimension};
  }
  for (const auto& p : prefixes) {
    if (s.size() <= p.symbol.size() || s.substr(0, p.symbol.size()) != p.symbol) continue;
    const std::string_view rest = s.substr(p.symbol.size());
    for (const auto& b : base_units) {
      if (b.prefixable && b.symbol == rest) return Unit{p.factor * b.scale, b.dimension};
    }
  }
  return std::nullopt;
}

/// The known symbol closest to an unknown one: a case-insensitive match first (the one
/// with the fewest case differences), then the nearest by edit distance (at most 2).
std::string suggest_symbol(std::string_view s) {
  std::vector<std::string> candidates;
  for (const auto& b : base_units) {
    candidates.emplace_back(b.symbol);
    if (!b.prefixable) continue;
    for (const auto& p : prefixes) {
      if (p.ascii) candidates.push_back(std::string(p.symbol) + std::string(b.symbol));
    }
  }
  std::string best;
  std::size_t best_score = 1000;
  for (const auto& c : candidates) {
    if (c.size() != s.size()) continue;
    std::size_t case_diffs = 0;
    bool same = true;
    for (std::size_t i = 0; i < c.size() && same; ++i) {
      if (ascii_lower(c[i]) != ascii_lower(s[i])) same = false;
      else if (c[i] != s[i]) ++case_diffs;
    }
    if (same && case_diffs < best_score) {
      best = c;
      best_score = case_diffs;
    }
  }
  if (!best.empty()) return best;
  // "m2" -> "m^2"
  std::size_t digits = 0;
  while (digits < s.size() && s[s.size() - 1 - digits] >= '0' && s[s.size() - 1 - digits] <= '9')
    ++digits;
  if (digits > 0 && digits < s.size() && lookup_symbol(s.substr(0, s.size() - digits)))
    return std::string(s.substr(0, s.size() - digits)) + "^" +
           std::string(s.substr(s.size() - digits));
  if (s.size() < 3) return best;  // one or two letters are near everything
  const std::size_t limit = s.size() > 3 ? 2 : 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(s, c);
    if (d <= limit && d < best_score) {
      best = c;
      best_score = d;
    }
  }
  return best;
}

/// Recursive-descent parser over a unit expression; fills `error` on failure.
class UnitParser {
 public:
  explicit UnitParser(std::string_view text) : text_(text) {}

  std::optional<Unit> parse() {
    auto u = expression();
    if (!u) return std::nullopt;
    skip_space();
    if (pos_ != text_.size()) {
      fail("unexpected '" + std::string(text_.substr(pos_, 1)) + "' in unit '" +
           std::string(text_) + "'");
      return std::nullopt;
    }
    return u;
  }
  const std::string& error() const { return error_; }

 private:
  static bool symbol_char(unsigned char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '%' || c == '_' ||
           (c >= '0' && c <= '9') || c >= 0x80;
  }
  bool at_middle_dot() const {
    return text_.substr(pos_, 2) == "\xC2\xB7";
  }
  void skip_space() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
  }
  void fail(std::string message) {
    if (error_.empty()) error_ = std::move(message);
  }

  std::optional<Unit> expression() {
    auto first = factor();
    if (!first) return std::nullopt;
    Unit result = *first;
    for (;;) {
      skip_space();
      if (pos_ >= text_.size() || text_[pos_] == ')') return result;
      int sign = 1;
      if (text_[pos_] == '*' || text_[pos_] == '.') {
        ++pos_;
      } else if (at_middle_dot()) {
        pos_ += 2;
      } else if (text_[pos_] == '/') {
        ++pos_;
        sign = -1;
      }
      auto next = factor();
      if (!next) return std::nullopt;
      result.scale *= sign > 0 ? next->scale : 1.0 / next->scale;
      result.dimension = result.dimension + next->dimension * sign;
    }
  }

  std::optional<Unit> factor() {
    skip_space();
    if (pos_ >= text_.size()) {
      fail("unit '" + std::string(text_) + "' ends where a unit symbol is expected");
      return std::nullopt;
    }
    Unit u;
    if (text_[pos_] == '(') {
      ++pos_;
      auto inner = expression();
      if (!inner) return std::nullopt;
      skip_space();
      if (pos_ >= text_.size() || text_[pos_] != ')') {
        fail("missing ')' in unit '" + std::string(text_) + "'");
        return std::nullopt;
      }
      ++pos_;
      u = *inner;
    } else {
      const std::size_t start = pos_;
      while (pos_ < text_.size() && symbol_char(static_cast<unsigned char>(text_[pos_])) &&
             !at_middle_dot()) {
        // "²" and "³" end a symbol: they are exponents
        if (text_.substr(pos_, 2) == "\xC2\xB2" || text_.substr(pos_, 2) == "\xC2\xB3") break;
        ++pos_;
      }
      const std::string_view symbol = text_.substr(start, pos_ - start);
      if (symbol.empty()) {
        fail("unexpected '" + std::string(text_.substr(pos_, 1)) + "' in unit '" +
             std::string(text_) + "'");
        return std::nullopt;
      }
      if (symbol == "1") {
        u = Unit{};
      } else if (auto found = lookup_symbol(symbol)) {
        u = *found;
      } else {
        std::string message = "unknown unit '" + std::string(symbol) + "'";
        const std::string hint = suggest_symbol(symbol);
        if (!hint.empty()) message += " (did you mean '" + hint + "'?)";
        fail(std::move(message));
        return std::nullopt;
      }
    }
    int exponent = 1;
    if (text_.substr(pos_, 2) == "\xC2\xB2") {
      exponent = 2;
      pos_ += 2;
    } else if (text_.substr(pos_, 2) == "\xC2\xB3") {
      exponent = 3;
      pos_ += 2;
    } else if (pos_ < text_.size() && text_[pos_] == '^') {
      ++pos_;
      int sign = 1;
      if (pos_ < text_.size() && (text_[pos_] == '-' || text_[pos_] == '+')) {
        sign = text_[pos_] == '-' ? -1 : 1;
        ++pos_;
      }
      const char* first = text_.data() + pos_;
      const char* last = text_.data() + text_.size();
      int magnitude = 0;
      auto [ptr, ec] = std::from_chars(first, last, magnitude);
      if (ec != std::errc{} || magnitude > 12) {
        fail("bad exponent in unit '" + std::string(text_) + "' (write e.g. m^2 or m^-3)");
        return std::nullopt;
      }
      pos_ += static_cast<std::size_t>(ptr - first);
      exponent = sign * magnitude;
    }
    u.scale = std::pow(u.scale, exponent);
    u.dimension = u.dimension * exponent;
    return u;
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  std::string error_;
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

struct Named {
  Dimension dimension;
  std::string_view si;       // si_unit_name
  std::string_view what;     // "a pressure"
  std::string_view examples; // units a user may write
};

constexpr std::array<Named, 22> named_dimensions{{
    {dim::none, "-", "dimensionless", "a plain number, %, deg, rad"},
    {dim::length, "m", "a length", "m, mm, cm, km"},
    {dim::area, "m^2", "an area", "m^2, mm^2, darcy, mD"},
    {dim::time, "s", "a time", "s, min, h, d"},
    {dim::temperature, "degC", "a temperature", "degC, K"},
    {dim::pressure, "Pa", "a pressure", "Pa, kPa, MPa, GPa, bar"},
    {dim::density, "kg/m^3", "a density", "kg/m^3, g/cm^3"},
    {dim::velocity, "m/s", "a velocity", "m/s, cm/s, m/d"},
    {dim::acceleration, "m/s^2", "an acceleration", "m/s^2"},
    {dim::diffusivity, "m^2/s", "a diffusivity", "m^2/s, mm^2/s"},
    {dim::viscosity, "Pa s", "a dynamic viscosity", "Pa s, mPa s"},
    {dim::inverse_pressure, "1/Pa", "a compressibility", "1/Pa, 1/MPa, 1/GPa"},
    {dim::inverse_temperature, "1/K", "an expansion coefficient", "1/K"},
    {dim::specific_heat, "J/(kg K)", "a specific heat", "J/(kg K), kJ/(kg K)"},
    {dim::conductivity, "W/(m K)", "a thermal conductivity", "W/(m K)"},
    {dim::inverse_length, "1/m", "an inverse length", "1/m"},
    {dim::inverse_time, "1/s", "a rate", "1/s, Hz"},
    {dim::heat_flux, "W/m^2", "a heat flux", "W/m^2, kW/m^2"},
    {mass_dim, "kg", "a mass", "kg, g, t"},
    {force_dim, "N", "a force", "N, kN, MN"},
    {energy_dim, "J", "an energy", "J, kJ, MJ"},
    {power_dim, "W", "a power", "W, kW, MW"},
}};

const Named* find_named(const Dimension& d) {
  for (const auto& n : named_dimensions) {
    if (n.dimension == d) return &n;
  }
  return nullptr;
}

/// "a pressure" / "dimension m^5" for the found unit.
std::string what_is(const Dimension& d) {
  if (const Named* n = find_named(d)) return std::string(n->what);
  return "of dimension " + si_unit_name(d);
}

}  // namespace

std::string si_unit_name(const Dimension& d) {
  if (const Named* n = find_named(d)) return std::string(n->si);
  std::string out;
  const auto term = [&out](std::string_view symbol, int exponent) {
    if (exponent == 0) return;
    if (!out.empty()) out += ' ';
    out += symbol;
    if (exponent != 1) {
      out += '^';
      out += std::to_string(exponent);
    }
  };
  term("m", d.length);
  term("kg", d.mass);
  term("s", d.time);
  term("K", d.temperature);
  return out;
}

std::string dimension_description(const Dimension& d) {
  if (d == dim::none) return "a dimensionless number";
  if (const Named* n = find_named(d))
    return std::string(n->what) + " (" + std::string(n->examples) + ")";
  return "a quantity in " + si_unit_name(d);
}

namespace {

/// The number that starts `all` (optional sign, decimal or scientific notation) and the unit
/// text after it; false with `error` set where `all` does not start with a finite number.
bool read_number(std::string_view all, const std::string& quoted, double& number,
                 std::string_view& unit_text, std::string& error) {
  std::string_view rest = all;
  double sign = 1.0;
  if (!rest.empty() && (rest.front() == '+' || rest.front() == '-')) {
    sign = rest.front() == '-' ? -1.0 : 1.0;
    rest.remove_prefix(1);
  }
  number = 0.0;
  const char* first = rest.data();
  const char* last = rest.data() + rest.size();
  auto [ptr, ec] = std::from_chars(first, last, number, std::chars_format::general);
  if (rest.empty() || ec != std::errc{} || !(rest.front() == '.' || (rest.front() >= '0' && rest.front() <= '9'))) {
    error = quoted + " does not start with a number (write \"VALUE UNIT\", e.g. \"21 MPa\")";
    return false;
  }
  if (!std::isfinite(number)) {
    error = quoted + " is not a finite number";
    return false;
  }
  number *= sign;
  unit_text = trim(rest.substr(static_cast<std::size_t>(ptr - first)));
  return true;
}

/// A unit of another dimension than `expected`, with the grouping it may have meant.
std::string wrong_dimension(std::string_view unit_text, const Dimension& found,
                            const Dimension& expected) {
  std::string error = "unit '" + std::string(unit_text) + "' is " + what_is(found) +
                      ", expected " + dimension_description(expected);
  // "W/m K" for "W/(m K)": '/' divides by the next factor only
  const std::size_t slash = unit_text.find('/');
  if (slash != std::string_view::npos && unit_text.find('(') == std::string_view::npos) {
    std::string grouped(unit_text.substr(0, slash));
    grouped += "/(";
    grouped.append(trim(unit_text.substr(slash + 1)));
    grouped += ')';
    UnitParser again(grouped);
    const auto alt = again.parse();
    if (alt && alt->dimension == expected) {
      error += " (did you mean '" + grouped + "'? '/' divides by the next factor only)";
    }
  }
  return error;
}

}  // namespace

QuantityParse parse_quantity(std::string_view text, const Dimension& expected) {
  QuantityParse out;
  const std::string_view all = trim(text);
  std::string quoted = "'";
  quoted.append(all);
  quoted += '\'';
  double number = 0.0;
  std::string_view unit_text;
  if (!read_number(all, quoted, number, unit_text, out.error)) return out;

  if (unit_text.empty()) {
    if (expected == dim::none) {
      out.quantity = Quantity{number, dim::none};
      return out;
    }
    out.error = quoted + " has no unit; expected " + dimension_description(expected) +
                " (a bare TOML number, without quotes, is taken as " + si_unit_name(expected) + ")";
    return out;
  }

  // a temperature level: K is converted to degC, degC kept
  if (expected == dim::temperature) {
    if (unit_text == "K") {
      out.quantity = Quantity{number - 273.15, dim::temperature};
      return out;
    }
    if (unit_text == "degC" || unit_text == "\xC2\xB0" "C") {
      out.quantity = Quantity{number, dim::temperature};
      return out;
    }
  }

  UnitParser parser(unit_text);
  const auto unit = parser.parse();
  if (!unit) {
    out.error = parser.error();
    return out;
  }
  if (!(unit->dimension == expected)) {
    out.error = wrong_dimension(unit_text, unit->dimension, expected);
    return out;
  }
  if (expected == dim::temperature) {
    out.error = "unit '" + std::string(unit_text) +
                "' is not a temperature level; write degC or K, e.g. \"50 degC\"";
    return out;
  }
  out.quantity = Quantity{number * unit->scale, unit->dimension};
  return out;
}

}  // namespace htmsph
