#pragma once
// Physical quantities in scene files: a number in SI, or a string "value unit"
// ("21 MPa", "3.6 GPa", "50 degC", "42 h", "0.2 m", "4.053e-7 darcy", "790 J/(kg K)").
// Temperatures are kept in degC throughout the engine (a "K" value is converted);
// angles in rad.
#include <optional>
#include <string>
#include <string_view>

namespace htmsph {

/// Physical dimension as integer exponents of the SI base units m, kg, s, K.
struct Dimension {
  int length = 0, mass = 0, time = 0, temperature = 0;
  friend bool operator==(const Dimension&, const Dimension&) = default;
};

namespace dim {
inline constexpr Dimension none{};
inline constexpr Dimension length{1, 0, 0, 0};
inline constexpr Dimension area{2, 0, 0, 0};
inline constexpr Dimension time{0, 0, 1, 0};
inline constexpr Dimension temperature{0, 0, 0, 1};
inline constexpr Dimension pressure{-1, 1, -2, 0};        // Pa
inline constexpr Dimension density{-3, 1, 0, 0};          // kg/m^3
inline constexpr Dimension velocity{1, 0, -1, 0};         // m/s
inline constexpr Dimension acceleration{1, 0, -2, 0};     // m/s^2
inline constexpr Dimension diffusivity{2, 0, -1, 0};      // m^2/s
inline constexpr Dimension viscosity{-1, 1, -1, 0};       // Pa s
inline constexpr Dimension inverse_pressure{1, -1, 2, 0}; // 1/Pa
inline constexpr Dimension inverse_temperature{0, 0, 0, -1};
inline constexpr Dimension specific_heat{2, 0, -2, -1};   // J/(kg K)
inline constexpr Dimension conductivity{1, 1, -3, -1};    // W/(m K)
inline constexpr Dimension inverse_length{-1, 0, 0, 0};   // 1/m
inline constexpr Dimension inverse_time{0, 0, -1, 0};     // 1/s (a rate)
inline constexpr Dimension heat_flux{0, 1, -3, 0};        // W/m^2
inline constexpr Dimension thermo_osmosis{2, 0, -1, -1};  // m^2/(s K): water flux per
                                                          // temperature gradient
inline constexpr Dimension angle = none;                  // rad
}  // namespace dim

/// The SI unit of a dimension as text: friendly names for the common ones ("Pa", "m^2/s",
/// "J/(kg K)", "degC", "-" for none), else base-unit powers ("m^5", "m s^-3").
std::string si_unit_name(const Dimension& d);
/// What a dimension is, with units a user may write, for error messages:
/// "a pressure (Pa, kPa, MPa, GPa, bar)"; "a dimensionless number" for dim::none.
std::string dimension_description(const Dimension& d);

/// A parsed quantity: SI value and dimension (a temperature level in degC).
struct Quantity {
  double value = 0.0;
  Dimension dimension{};
};

/// Parse "value unit" into a quantity. Returns the error text on failure (nullopt result).
/// Temperature levels: when `expected` is dim::temperature, "K" is converted to degC
/// (value - 273.15) and "degC" kept; elsewhere K and degC are the same unit of difference.
struct QuantityParse {
  std::optional<Quantity> quantity;
  std::string error;  // empty on success
};
QuantityParse parse_quantity(std::string_view text, const Dimension& expected);

}  // namespace htmsph
