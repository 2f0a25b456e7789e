// Names and units of the quantities a user reads (frame fields, monitor quantities), shared
// by the scene parser, the result writer, sweeps and the embedding APIs.
#include "engine/quantities.hpp"

#include <string_view>
#include <utility>

namespace htmsph {

std::string frame_field_units(const std::string& field) {
  if (field == "u" || field == "x") return "m";
  if (field == "v" || field == "vw" || field == "kappa") return "m/s";
  if (field == "sigma" || field == "p") return "Pa";
  if (field == "T") return "degC";
  return "";  // D, active
}

namespace {

/// The short names monitors took before they were named as the frames' components.
constexpr std::pair<std::string_view, std::string_view> quantity_aliases[] = {
    {"ux", "u_x"},       {"uy", "u_y"},       {"vx", "v_x"},       {"vy", "v_y"},
    {"sxx", "sigma_xx"}, {"syy", "sigma_yy"}, {"sxy", "sigma_xy"}, {"szz", "sigma_zz"},
    {"s1", "sigma_1"},   {"s2", "sigma_2"}};

}  // namespace

std::string canonical_quantity(const std::string& name) {
  for (const auto& [alias, canonical] : quantity_aliases) {
    if (name == alias) return std::string(canonical);
  }
  return name;
}

std::string canonical_column(const std::string& column) {
  const std::size_t bracket = column.find('[');
  if (bracket == std::string::npos) return canonical_quantity(column);
  return canonical_quantity(column.substr(0, bracket)) + column.substr(bracket);
}

std::string quantity_units(const std::string& quantity) {
  // A monitor quantity is a frame field's component or derived from it ("u_x" of u,
  // "sigma_1" and "tau_max" of sigma): the field's unit.
  const std::string column = canonical_column(quantity);
  const std::string q = column.substr(0, column.find('['));
  if (q == "tau_max") return frame_field_units("sigma");
  return frame_field_units(q.substr(0, q.find('_')));
}

}  // namespace htmsph
