// The unit algebra of scene files: "value unit" strings into SI quantities.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "engine/units.hpp"

namespace htmsph {
namespace {

constexpr double darcy = 9.869233e-13;

double si(const char* text, const Dimension& d) {
  const QuantityParse q = parse_quantity(text, d);
  EXPECT_TRUE(q.quantity.has_value()) << text << ": " << q.error;
  EXPECT_TRUE(q.error.empty()) << text;
  if (!q.quantity) return std::nan("");
  EXPECT_EQ(q.quantity->dimension, d) << text;
  return q.quantity->value;
}

std::string error(const char* text, const Dimension& d) {
  const QuantityParse q = parse_quantity(text, d);
  EXPECT_FALSE(q.quantity.has_value()) << text << " parsed to " << q.quantity->value;
  EXPECT_FALSE(q.error.empty()) << text;
  return q.error;
}

void expect_rel(double got, double want) {
  EXPECT_NEAR(got, want, 1e-12 * std::abs(want)) << "got " << got << ", want " << want;
}

TEST(Units, PrefixedBaseUnits) {
  expect_rel(si("21 MPa", dim::pressure), 21e6);
  expect_rel(si("3.6 GPa", dim::pressure), 3.6e9);
  expect_rel(si("150 kPa", dim::pressure), 1.5e5);
  expect_rel(si("2 bar", dim::pressure), 2e5);
  expect_rel(si("0.2 m", dim::length), 0.2);
  expect_rel(si("3 mm", dim::length), 3e-3);
  expect_rel(si("12 cm", dim::length), 0.12);
  expect_rel(si("1.5 km", dim::length), 1500);
  expect_rel(si("5 um", dim::length), 5e-6);
  expect_rel(si("5 \xC2\xB5m", dim::length), 5e-6);  // micro sign
  expect_rel(si("7 nm", dim::length), 7e-9);
  expect_rel(si("1 N/m^2", dim::pressure), 1.0);
}

TEST(Units, Times) {
  expect_rel(si("42 h", dim::time), 42 * 3600.0);
  expect_rel(si("3 min", dim::time), 180);
  expect_rel(si("2 d", dim::time), 2 * 86400.0);
  expect_rel(si("5 ms", dim::time), 5e-3);
  expect_rel(si("10 s", dim::time), 10);
}

TEST(Units, CompoundUnits) {
  expect_rel(si("2600 kg/m^3", dim::density), 2600);
  expect_rel(si("2.6 g/cm^3", dim::density), 2600);
  expect_rel(si("790 J/(kg K)", dim::specific_heat), 790);
  expect_rel(si("790 J/kg/K", dim::specific_heat), 790);
  expect_rel(si("0.84 kJ/(kg K)", dim::specific_heat), 840);
  expect_rel(si("2.78 W/(m K)", dim::conductivity), 2.78);
  expect_rel(si("3.0e-9 m/s", dim::velocity), 3e-9);
  expect_rel(si("1e-6 m^2/s", dim::diffusivity), 1e-6);
  expect_rel(si("1e-3 Pa s", dim::viscosity), 1e-3);
  expect_rel(si("1 mPa s", dim::viscosity), 1e-3);
  expect_rel(si("1 mPa*s", dim::viscosity), 1e-3);
  expect_rel(si("1 mPa.s", dim::viscosity), 1e-3);
  expect_rel(si("4.4e-10 1/Pa", dim::inverse_pressure), 4.4e-10);
  expect_rel(si("0.44 1/GPa", dim::inverse_pressure), 4.4e-10);
  expect_rel(si("5e-6 1/K", dim::inverse_temperature), 5e-6);
  expect_rel(si("5e-6 1/degC", dim::inverse_temperature), 5e-6);
  expect_rel(si("9.81 m/s^2", dim::acceleration), 9.81);
  expect_rel(si("100 W/m^2", dim::heat_flux), 100);
  expect_rel(si("2 m\xC2\xB2", dim::area), 2);  // m²
  expect_rel(si("1 m^-1", dim::inverse_length), 1);
}

TEST(Units, PermeabilityInDarcy) {
  expect_rel(si("4.053e-7 darcy", dim::area), 4.053e-7 * darcy);
  expect_rel(si("100 mD", dim::area), 0.1 * darcy);
  expect_rel(si("1e-15 m^2", dim::area), 1e-15);
}

TEST(Units, DimensionlessAnglesAndPercent) {
  expect_rel(si("30 deg", dim::angle), std::numbers::pi / 6);
  expect_rel(si("0.5 rad", dim::angle), 0.5);
  expect_rel(si("10 %", dim::none), 0.1);
  expect_rel(si("0.3", dim::none), 0.3);
}

TEST(Units, NumberForms) {
  expect_rel(si("-5 MPa", dim::pressure), -5e6);
  expect_rel(si("+3 m", dim::length), 3);
  expect_rel(si("1e6Pa", dim::pressure), 1e6);
  expect_rel(si("  .5 m  ", dim::length), 0.5);
  expect_rel(si("2.5E-3 m", dim::length), 2.5e-3);
}

TEST(Units, TemperatureLevels) {
  expect_rel(si("50 degC", dim::temperature), 50);
  expect_rel(si("323.15 K", dim::temperature), 50);
  expect_rel(si("0 K", dim::temperature), -273.15);
  expect_rel(si("20 \xC2\xB0" "C", dim::temperature), 20);
  EXPECT_NE(error("300 mK", dim::temperature).find("temperature level"), std::string::npos);
}

TEST(Units, UnknownUnitSuggestsTheClosest) {
  const std::string e = error("21 Mpa", dim::pressure);
  EXPECT_NE(e.find("unknown unit 'Mpa'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'MPa'?"), std::string::npos) << e;
  const std::string g = error("3 Gpa", dim::pressure);
  EXPECT_NE(g.find("did you mean 'GPa'?"), std::string::npos) << g;
  const std::string m2 = error("3 m2", dim::area);
  EXPECT_NE(m2.find("did you mean 'm^2'?"), std::string::npos) << m2;
  EXPECT_EQ(error("50 F", dim::temperature), "unknown unit 'F'");
  const std::string darcies = error("3 darcys", dim::area);
  EXPECT_NE(darcies.find("did you mean 'darcy'?"), std::string::npos) << darcies;
}

TEST(Units, WrongDimensionNamesBoth) {
  EXPECT_EQ(error("3 m", dim::pressure),
            "unit 'm' is a length, expected a pressure (Pa, kPa, MPa, GPa, bar)");
  const std::string e = error("3 MPa", dim::length);
  EXPECT_NE(e.find("is a pressure, expected a length"), std::string::npos) << e;
  const std::string d = error("30 deg", dim::pressure);
  EXPECT_NE(d.find("dimensionless"), std::string::npos) << d;
  const std::string slash = error("2.78 W/m K", dim::conductivity);
  EXPECT_NE(slash.find("did you mean 'W/(m K)'?"), std::string::npos) << slash;
  const std::string odd = error("3 m^5", dim::length);
  EXPECT_NE(odd.find("m^5"), std::string::npos) << odd;
}

TEST(Units, MalformedText) {
  EXPECT_NE(error("MPa", dim::pressure).find("does not start with a number"), std::string::npos);
  EXPECT_NE(error("", dim::pressure).find("does not start with a number"), std::string::npos);
  EXPECT_NE(error("inf m", dim::length).find("does not start with a number"), std::string::npos);
  EXPECT_NE(error("21", dim::pressure).find("has no unit"), std::string::npos);
  EXPECT_NE(error("790 J/(kg K", dim::specific_heat).find("missing ')'"), std::string::npos);
  EXPECT_NE(error("3 m^x", dim::area).find("bad exponent"), std::string::npos);
  EXPECT_NE(error("3 m/", dim::length).find("ends where a unit symbol is expected"),
            std::string::npos);
}

TEST(Units, SiUnitNames) {
  EXPECT_EQ(si_unit_name(dim::none), "-");
  EXPECT_EQ(si_unit_name(dim::length), "m");
  EXPECT_EQ(si_unit_name(dim::time), "s");
  EXPECT_EQ(si_unit_name(dim::temperature), "degC");
  EXPECT_EQ(si_unit_name(dim::pressure), "Pa");
  EXPECT_EQ(si_unit_name(dim::density), "kg/m^3");
  EXPECT_EQ(si_unit_name(dim::velocity), "m/s");
  EXPECT_EQ(si_unit_name(dim::diffusivity), "m^2/s");
  EXPECT_EQ(si_unit_name(dim::inverse_temperature), "1/K");
  EXPECT_EQ(si_unit_name(dim::inverse_pressure), "1/Pa");
  EXPECT_EQ(si_unit_name(dim::specific_heat), "J/(kg K)");
  EXPECT_EQ(si_unit_name(dim::conductivity), "W/(m K)");
  EXPECT_EQ(si_unit_name(dim::viscosity), "Pa s");
  EXPECT_EQ(si_unit_name(dim::area), "m^2");
  EXPECT_EQ(si_unit_name(dim::heat_flux), "W/m^2");
  EXPECT_EQ(si_unit_name(Dimension{5, 0, 0, 0}), "m^5");
  EXPECT_EQ(si_unit_name(Dimension{1, 0, -3, 0}), "m s^-3");
}

TEST(Units, DimensionDescriptions) {
  EXPECT_EQ(dimension_description(dim::pressure), "a pressure (Pa, kPa, MPa, GPa, bar)");
  EXPECT_EQ(dimension_description(dim::none), "a dimensionless number");
  EXPECT_NE(dimension_description(dim::length).find("a length"), std::string::npos);
}

}  // namespace
}  // namespace htmsph
