// Scene parsing: the example scene, defaults, --set overrides, material inheritance and the
// resolved text.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "engine/scene/load.hpp"

namespace htmsph {
namespace {

const std::string example_path = std::string(HTMSPH_SOURCE_DIR) + "/scenarios/roadway_excavation.toml";
constexpr double deg = std::numbers::pi / 180.0;

void expect_rel(double got, double want, double tol = 1e-12) {
  EXPECT_NEAR(got, want, tol * std::max(1.0, std::abs(want))) << "got " << got << ", want " << want;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A small valid scene with every optional section absent.
const char* minimal_scene = R"(
[domain]
width = 4.0
height = 2.0

[discretisation]
spacing = 0.1

[materials.rock]
density = 2500
youngs_modulus = "10 GPa"
poisson_ratio = 0.25

[physics]
mechanics = true

[[stage]]
name = "load"
kind = "loading"
steps = 10
)";

TEST(Scene, ExampleParsesToTheExpectedValues) {
  const Scene s = load_scene(example_path);
  EXPECT_EQ(s.title, "Deep roadway excavation, HTM coupling (paper Sect. 3.2)");
  EXPECT_EQ(s.seed, 20240101u);
  EXPECT_EQ(s.source_path, example_path);
  EXPECT_EQ(s.source_text, read_file(example_path));
  EXPECT_TRUE(s.overrides.empty());

  // domain and hole
  EXPECT_EQ(s.domain.origin, (Vec2{-20.0, -20.0}));
  EXPECT_DOUBLE_EQ(s.domain.width, 40.0);
  EXPECT_DOUBLE_EQ(s.domain.height, 40.0);
  const std::string text = read_file(example_path);
  const std::size_t at = text.find("\n[domain]\n");
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(s.domain.where.file, example_path);
  EXPECT_EQ(s.domain.where.line, 2 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  ASSERT_EQ(s.domain.holes.size(), 1u);
  const Hole& h = s.domain.holes[0];
  EXPECT_EQ(h.name, "roadway");
  EXPECT_EQ(h.shape, HoleShape::roadway);
  EXPECT_EQ(h.centre, (Vec2{0.0, -2.5}));
  EXPECT_DOUBLE_EQ(h.width, 6.0);
  EXPECT_DOUBLE_EQ(h.wall_height, 2.0);
  EXPECT_DOUBLE_EQ(h.arch_radius, 3.0);
  EXPECT_EQ(h.excavate_at, "excavation");

  // discretisation
  const Discretisation& d = s.discretisation;
  EXPECT_DOUBLE_EQ(d.spacing, 0.2);
  EXPECT_EQ(d.lattice, Lattice::square);
  EXPECT_EQ(d.kernel, KernelKind::cubic_spline);
  expect_rel(d.support_radius, 3.015 * 0.2);
  EXPECT_TRUE(d.gradient_correction);
  EXPECT_EQ(d.precision, Precision::float64);
  EXPECT_EQ(d.link_precision, Precision::float64);
  EXPECT_DOUBLE_EQ(d.thickness, 1.0);
  EXPECT_EQ(d.boundary_layers, 1);

  // the one material
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  EXPECT_EQ(m.name, "rock");
  EXPECT_EQ(m.region, "all");
  expect_rel(*m[Prop::density], 2600);
  expect_rel(*m[Prop::youngs_modulus], 3.6e9);
  expect_rel(*m[Prop::poisson_ratio], 0.3);
  expect_rel(*m[Prop::porosity], 0.1);
  expect_rel(*m[Prop::biot_coefficient], 1.0);
  expect_rel(*m[Prop::thermal_expansion], 5e-6);
  expect_rel(*m[Prop::tensile_strength], 1.5e6);
  expect_rel(*m[Prop::cohesion], 6e6);
  expect_rel(*m[Prop::friction_angle], 30 * deg);
  expect_rel(*m[Prop::hydraulic_conductivity], 3e-9);
  expect_rel(*m[Prop::thermal_conductivity], 2.78);
  expect_rel(*m[Prop::specific_heat], 840);
  expect_rel(*m[Prop::water_density], 1000);
  expect_rel(*m[Prop::water_compressibility], 4.4e-10);
  expect_rel(*m[Prop::water_thermal_conductivity], 0.6);
  expect_rel(*m[Prop::water_specific_heat], 4200);
  expect_rel(*m[Prop::damage_lower], 0.5);
  expect_rel(*m[Prop::damage_upper], 0.5);
  EXPECT_FALSE(m[Prop::permeability].has_value());
  EXPECT_FALSE(m[Prop::water_viscosity].has_value());

  EXPECT_TRUE(s.physics.mechanics && s.physics.fracture && s.physics.seepage && s.physics.heat);
  EXPECT_EQ(s.physics.gravity, (Vec2{0.0, 0.0}));

  EXPECT_TRUE(s.heterogeneity.enabled);
  EXPECT_DOUBLE_EQ(s.heterogeneity.modulus, 20);
  EXPECT_EQ(s.heterogeneity.given, WeibullParameter::mean);
  EXPECT_EQ(s.heterogeneity.link_rule, LinkStrengthRule::mean);
  EXPECT_FALSE(s.heterogeneity.tensile_strength);
  EXPECT_EQ(s.heterogeneity.seed, 7u);

  expect_rel(*s.initial.vertical_stress, 21e6);
  expect_rel(s.initial.lateral_coefficient, 1.2);
  EXPECT_FALSE(s.initial.stress.has_value());
  expect_rel(s.initial.pore_pressure, 2.2e6);
  expect_rel(s.initial.temperature, 50);

  // flaws: centre + length + angle (the ends at length / 2 either side, along the angle),
  // and start + end
  ASSERT_EQ(s.flaws.size(), 6u);
  const Flaw& f0 = s.flaws[0];
  expect_rel(std::hypot(f0.end[0] - f0.start[0], f0.end[1] - f0.start[1]), 2.4);
  expect_rel(std::atan2(f0.end[1] - f0.start[1], f0.end[0] - f0.start[0]), 60 * deg);
  const Flaw& f1 = s.flaws[1];
  expect_rel(std::hypot(f1.end[0] - f1.start[0], f1.end[1] - f1.start[1]), 2.0);
  expect_rel(std::atan2(f1.end[1] - f1.start[1], f1.end[0] - f1.start[0]), 120 * deg);
  EXPECT_EQ(s.flaws[4].start, (Vec2{-2.0, 9.0}));
  EXPECT_EQ(s.flaws[5].start, (Vec2{-3.0, -10.0}));

  // boundaries
  ASSERT_EQ(s.boundaries.size(), 12u);
  EXPECT_EQ(s.boundaries[0].region, "left");
  EXPECT_EQ(s.boundaries[0].field, BcField::normal_displacement);
  EXPECT_DOUBLE_EQ(s.boundaries[0].value, 0.0);
  EXPECT_EQ(s.boundaries[3].region, "top");
  EXPECT_EQ(s.boundaries[3].field, BcField::normal_pressure);
  expect_rel(s.boundaries[3].value, 21e6);
  EXPECT_EQ(s.boundaries[6].region, "wall:roadway");
  EXPECT_EQ(s.boundaries[6].field, BcField::pore_pressure);
  EXPECT_EQ(s.boundaries[6].stages, (std::vector<std::string>{"excavation"}));
  EXPECT_TRUE(s.boundaries[5].stages.empty());
  EXPECT_EQ(s.boundaries[11].field, BcField::temperature);
  EXPECT_EQ(s.boundaries[11].region, "wall:roadway");
  expect_rel(s.boundaries[11].value, 20);

  // stages
  ASSERT_EQ(s.stages.size(), 3u);
  EXPECT_EQ(s.stages[0].name, "geostatic");
  EXPECT_EQ(s.stages[0].kind, StageKind::geostatic);
  EXPECT_EQ(s.stages[0].steps, 2000);
  EXPECT_DOUBLE_EQ(s.stages[0].cfl, 0.5);
  expect_rel(*s.stages[0].stop.residual, 1e-6);
  EXPECT_FALSE(s.stages[0].stop.kinetic_energy.has_value());
  EXPECT_TRUE(s.stages[0].kinetic_damping);
  EXPECT_TRUE(s.stages[0].zero_displacement);
  EXPECT_EQ(s.stages[1].kind, StageKind::steady_flow);
  EXPECT_EQ(s.stages[1].steps, 0);
  expect_rel(*s.stages[1].duration, 42 * 3600.0);
  expect_rel(*s.stages[1].dt, 42 * 3600.0);  // one step: the steady seepage solve
  EXPECT_EQ(s.seepage.method, DiffusionMethod::steady);
  EXPECT_EQ(s.heat.method, DiffusionMethod::implicit_euler);
  EXPECT_EQ(s.heat.every, 5000);
  EXPECT_EQ(s.stages[2].kind, StageKind::excavation);
  EXPECT_EQ(s.stages[2].excavate, (std::vector<std::string>{"roadway"}));
  EXPECT_EQ(s.stages[2].steps, 34600);
  EXPECT_EQ(s.stages[2].relief_steps, 5000);
  EXPECT_DOUBLE_EQ(s.stages[2].local_damping, 0.7);
  EXPECT_DOUBLE_EQ(s.mechanics.hourglass, 1.0);
  EXPECT_TRUE(s.fracture.contact);
  EXPECT_EQ(s.fracture.plane, FailurePlane::principal);

  // monitors
  ASSERT_EQ(s.monitors.size(), 4u);
  EXPECT_EQ(s.monitors[0].name, "arch_1");
  EXPECT_EQ(s.monitors[0].kind, MonitorKind::point);
  EXPECT_EQ(s.monitors[0].quantities.size(), 7u);
  EXPECT_EQ(s.monitors[0].every, 100);
  const Monitor& line = s.monitors[3];
  EXPECT_EQ(line.kind, MonitorKind::line);
  EXPECT_EQ(line.start, (Vec2{0.0, 0.6}));
  EXPECT_EQ(line.end, (Vec2{0.0, 19.8}));
  EXPECT_EQ(line.points, 50);
  EXPECT_EQ(line.quantities, (std::vector<std::string>{"u_y", "sigma_yy", "p", "T"}));
  EXPECT_EQ(line.every, 1000);

  EXPECT_EQ(s.output.fields, (std::vector<std::string>{"u", "sigma", "p", "T", "D"}));
  EXPECT_GE(s.output.every, 1);
  EXPECT_TRUE(s.output.xdmf);
}

TEST(Scene, Defaults) {
  const Scene s = parse_scene(minimal_scene, "minimal.toml");
  EXPECT_EQ(s.title, "");
  EXPECT_EQ(s.seed, 0u);
  EXPECT_EQ(s.domain.origin, (Vec2{0.0, 0.0}));
  EXPECT_TRUE(s.domain.holes.empty());
  EXPECT_EQ(s.discretisation.lattice, Lattice::square);
  EXPECT_EQ(s.discretisation.kernel, KernelKind::cubic_spline);
  expect_rel(s.discretisation.support_radius, 0.3015);
  EXPECT_TRUE(s.discretisation.gradient_correction);
  EXPECT_EQ(s.discretisation.precision, Precision::float64);
  EXPECT_DOUBLE_EQ(s.discretisation.thickness, 1.0);
  EXPECT_EQ(s.discretisation.boundary_layers, 1);
  EXPECT_FALSE(s.physics.fracture || s.physics.seepage || s.physics.heat);
  EXPECT_EQ(s.physics.gravity, (Vec2{0.0, 0.0}));
  EXPECT_FALSE(s.heterogeneity.enabled);
  EXPECT_FALSE(s.initial.vertical_stress.has_value());
  EXPECT_FALSE(s.initial.stress.has_value());
  EXPECT_DOUBLE_EQ(s.initial.lateral_coefficient, 1.0);
  EXPECT_DOUBLE_EQ(s.initial.pore_pressure, 0.0);
  EXPECT_DOUBLE_EQ(s.initial.temperature, 20.0);
  ASSERT_EQ(s.stages.size(), 1u);
  EXPECT_DOUBLE_EQ(s.stages[0].cfl, 0.5);
  EXPECT_FALSE(s.stages[0].reduce_dt);
  EXPECT_FALSE(s.stages[0].zero_displacement);
  EXPECT_DOUBLE_EQ(s.stages[0].viscous_damping, 0.0);
  EXPECT_DOUBLE_EQ(s.stages[0].local_damping, 0.0);
  EXPECT_FALSE(s.stages[0].kinetic_damping);
  EXPECT_EQ(s.mechanics.strain, StrainMeasure::euler_almansi);
  EXPECT_DOUBLE_EQ(s.mechanics.viscosity_alpha, 1.0);
  EXPECT_DOUBLE_EQ(s.mechanics.viscosity_beta, 0.0);
  EXPECT_DOUBLE_EQ(s.mechanics.hourglass, 0.0);
  EXPECT_TRUE(s.boundaries.empty() && s.flaws.empty() && s.monitors.empty() && s.regions.empty());
  EXPECT_EQ(s.output.fields, (std::vector<std::string>{"u", "v", "sigma"}));
  EXPECT_EQ(s.output.every, 100);
  EXPECT_TRUE(s.output.xdmf);
  EXPECT_EQ(s.materials[0].where.file, "minimal.toml");
  EXPECT_EQ(s.materials[0].where.line, 9);
}

TEST(Scene, DefaultOutputFollowsThePhysics) {
  const Scene s = parse_scene(minimal_scene, "m.toml",
                              {"physics.seepage=true", "materials.rock.porosity=0.1",
                               "materials.rock.permeability=\"1e-15 m^2\"", "physics.fracture=true",
                               "materials.rock.tensile_strength=\"1 MPa\"",
                               "materials.rock.cohesion=\"2 MPa\"",
                               "materials.rock.friction_angle=\"35 deg\""});
  EXPECT_EQ(s.output.fields, (std::vector<std::string>{"u", "v", "sigma", "p", "D"}));
  expect_rel(*s.materials[0][Prop::permeability], 1e-15);
  expect_rel(*s.materials[0][Prop::friction_angle], 35 * deg);
}

TEST(Scene, OverridesWithUnitStringsAndArrayIndices) {
  const std::vector<std::string> sets{"stage[2].steps=100", "materials.rock.cohesion=5 MPa",
                                      "heterogeneity.modulus=10", "domain.origin[0]=-21",
                                      "discretisation.spacing=\"0.25 m\"", "title=Changed title",
                                      "stage[0].stop = { residual = 1e-4 }"};
  const Scene s = load_scene(example_path, sets);
  EXPECT_EQ(s.stages[2].steps, 100);
  expect_rel(*s.materials[0][Prop::cohesion], 5e6);
  EXPECT_DOUBLE_EQ(s.heterogeneity.modulus, 10);
  EXPECT_EQ(s.heterogeneity.seed, 7u);
  EXPECT_DOUBLE_EQ(s.domain.origin[0], -21);
  EXPECT_DOUBLE_EQ(s.domain.origin[1], -20);
  EXPECT_DOUBLE_EQ(s.discretisation.spacing, 0.25);
  EXPECT_EQ(s.title, "Changed title");
  expect_rel(*s.stages[0].stop.residual, 1e-4);
  EXPECT_FALSE(s.stages[0].stop.kinetic_energy.has_value());
  EXPECT_EQ(s.overrides, sets);
  // the file text is kept verbatim; the resolved text has the overrides
  EXPECT_EQ(s.source_text, read_file(example_path));
  EXPECT_NE(s.source_text.find("cohesion = \"6 MPa\""), std::string::npos);
  EXPECT_NE(s.resolved_text.find("cohesion = '5 MPa'"), std::string::npos) << s.resolved_text;
  EXPECT_NE(s.resolved_text.find("steps = 100"), std::string::npos);
}

TEST(Scene, OverrideCreatesMissingKeysAndTables) {
  const Scene s = parse_scene(minimal_scene, "m.toml",
                              {"seed=42", "physics.gravity=[0.0, -9.81]", "initial.temperature=\"300 K\"",
                               "output.every=5"});
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.physics.gravity, (Vec2{0.0, -9.81}));
  expect_rel(s.initial.temperature, 300 - 273.15);
  EXPECT_EQ(s.output.every, 5);
  EXPECT_EQ(s.initial.where.file, "--set");
  EXPECT_EQ(s.initial.where.line, 0);

  // a [heterogeneity] made by --set enables it; its seed defaults to the scene's
  const Scene f = load_scene(example_path, {"heterogeneity.seed=3"});
  EXPECT_EQ(f.heterogeneity.seed, 3u);
  const Scene g = parse_scene(
      minimal_scene, "m.toml",
      {"physics.fracture=true", "materials.rock.tensile_strength=1e6", "materials.rock.cohesion=2e6",
       "materials.rock.friction_angle=0.5", "heterogeneity.modulus=10", "seed=11"});
  EXPECT_TRUE(g.heterogeneity.enabled);
  EXPECT_DOUBLE_EQ(g.heterogeneity.modulus, 10);
  EXPECT_EQ(g.heterogeneity.seed, 11u);
}

TEST(Scene, ResolvedTextReparsesToTheSameScene) {
  const Scene s = load_scene(example_path, {"materials.rock.cohesion=5 MPa", "stage[1].duration=\"2 h\""});
  const Scene r = parse_scene(s.resolved_text, "resolved.toml");
  EXPECT_EQ(r.title, s.title);
  EXPECT_EQ(r.seed, s.seed);
  EXPECT_EQ(r.domain.holes.size(), 1u);
  EXPECT_EQ(r.domain.holes[0].excavate_at, "excavation");
  EXPECT_EQ(r.materials[0].value, s.materials[0].value);
  expect_rel(*r.materials[0][Prop::cohesion], 5e6);
  expect_rel(*r.stages[1].duration, 7200);
  ASSERT_EQ(r.flaws.size(), s.flaws.size());
  for (std::size_t i = 0; i < r.flaws.size(); ++i) {
    EXPECT_EQ(r.flaws[i].start, s.flaws[i].start);
    EXPECT_EQ(r.flaws[i].end, s.flaws[i].end);
  }
  ASSERT_EQ(r.boundaries.size(), s.boundaries.size());
  for (std::size_t i = 0; i < r.boundaries.size(); ++i) {
    EXPECT_EQ(r.boundaries[i].region, s.boundaries[i].region);
    EXPECT_EQ(r.boundaries[i].value, s.boundaries[i].value);
    EXPECT_EQ(r.boundaries[i].stages, s.boundaries[i].stages);
  }
  EXPECT_EQ(r.monitors.size(), s.monitors.size());
  EXPECT_EQ(r.output.fields, s.output.fields);
  EXPECT_EQ(r.discretisation.support_radius, s.discretisation.support_radius);
  // and formatting again gives the same text
  EXPECT_EQ(r.resolved_text, s.resolved_text);
}

TEST(Scene, MaterialsInheritFromTheBase) {
  const char* text = R"(
[domain]
width = 4.0
height = 2.0

[discretisation]
spacing = 0.1

[[region]]
name = "weak_zone"
shape = "box"
min = [1.0, 0.5]
max = [2.0, 1.5]

[[region]]
name = "lens"
shape = "circle"
centre = [3.0, 1.0]
radius = "20 cm"

[materials.weak]
region = "weak_zone"
cohesion = "1 MPa"
youngs_modulus = "2 GPa"

[materials.rock]
density = 2500
youngs_modulus = "10 GPa"
poisson_ratio = 0.25
tensile_strength = "2 MPa"
cohesion = "8 MPa"
friction_angle = "30 deg"

[materials.hard]
region = "lens"
density = "2.8 g/cm^3"

[physics]
mechanics = true
fracture = true

[[stage]]
name = "load"
kind = "loading"
duration = "1 min"
)";
  const Scene s = parse_scene(text, "inherit.toml");
  ASSERT_EQ(s.materials.size(), 3u);
  EXPECT_EQ(s.materials[0].name, "rock");  // the base first
  EXPECT_EQ(s.materials[1].name, "weak");  // then file order
  EXPECT_EQ(s.materials[2].name, "hard");
  const Material& weak = s.materials[1];
  EXPECT_EQ(weak.region, "weak_zone");
  expect_rel(*weak[Prop::cohesion], 1e6);
  expect_rel(*weak[Prop::youngs_modulus], 2e9);
  expect_rel(*weak[Prop::density], 2500);
  expect_rel(*weak[Prop::friction_angle], 30 * deg);
  expect_rel(*weak[Prop::tensile_strength], 2e6);
  EXPECT_FALSE(weak[Prop::porosity].has_value());
  expect_rel(*s.materials[2][Prop::density], 2800);
  expect_rel(*s.materials[2][Prop::cohesion], 8e6);
  ASSERT_EQ(s.regions.size(), 2u);
  EXPECT_EQ(s.regions[0].shape, RegionShape::box);
  EXPECT_EQ(s.regions[0].max, (Vec2{2.0, 1.5}));
  EXPECT_EQ(s.regions[1].shape, RegionShape::circle);
  expect_rel(s.regions[1].radius, 0.2);
  expect_rel(*s.stages[0].duration, 60);
  EXPECT_EQ(s.stages[0].steps, 0);
}

TEST(Scene, AlternativeForms) {
  const char* text = R"(
[domain]
origin = ["-1 m", "-50 cm"]
width = 2.0
height = 1.0

[[domain.hole]]
name = "bore"
shape = "circle"
centre = [0.0, 0.0]
radius = 0.2

[discretisation]
spacing = "2 cm"
lattice = "hexagonal"
kernel = "wendland_c2"
support_radius = "5 cm"
precision = "float"
link_precision = "float"
gradient_correction = false
boundary_layers = 3
thickness = "10 cm"

[materials.rock]
thermal_diffusivity = "1e-6 m^2/s"

[physics]
heat = true

[initial]
stress = ["-10 MPa", "-20 MPa", 0]
temperature = 60

[[boundary]]
region = "wall:bore"
field = "temperature"
value = "293.15 K"

[[boundary]]
region = "right"
field = "heat_flux"
value = "50 W/m^2"

[[flaw]]
centre = [0.5, 0.0]
length = 0.4
angle = 1.5707963267948966

[[stage]]
name = "cool"
kind = "transient"
steps = 5
dt = "1 s"
reduce_dt = true

[[monitor]]
name = "near_wall"
point = [0.3, 0.0]
quantities = ["T"]

[[monitor]]
name = "radial"
line = { start = [0.25, 0.0], end = [0.9, 0.0] }
quantities = ["T"]
every = 10
)";
  const Scene s = parse_scene(text, "alt.toml");
  EXPECT_EQ(s.domain.origin, (Vec2{-1.0, -0.5}));
  EXPECT_EQ(s.domain.holes[0].shape, HoleShape::circle);
  EXPECT_TRUE(s.domain.holes[0].excavate_at.empty());
  EXPECT_EQ(s.discretisation.lattice, Lattice::hexagonal);
  EXPECT_EQ(s.discretisation.kernel, KernelKind::wendland_c2);
  expect_rel(s.discretisation.support_radius, 0.05);
  EXPECT_EQ(s.discretisation.precision, Precision::float32);
  EXPECT_EQ(s.discretisation.link_precision, Precision::float32);
  EXPECT_FALSE(s.discretisation.gradient_correction);
  EXPECT_EQ(s.discretisation.boundary_layers, 3);
  expect_rel(s.discretisation.thickness, 0.1);
  ASSERT_TRUE(s.initial.stress.has_value());
  expect_rel((*s.initial.stress)[0], -10e6);
  expect_rel((*s.initial.stress)[1], -20e6);
  EXPECT_DOUBLE_EQ((*s.initial.stress)[2], 0.0);
  EXPECT_DOUBLE_EQ(s.initial.temperature, 60.0);  // a bare number is degC
  expect_rel(s.boundaries[0].value, 20.0);         // 293.15 K as a level
  EXPECT_EQ(s.boundaries[1].field, BcField::heat_flux);
  expect_rel(s.flaws[0].start[0], 0.5, 1e-9);
  expect_rel(s.flaws[0].start[1], -0.2, 1e-9);
  expect_rel(s.flaws[0].end[1], 0.2, 1e-9);
  expect_rel(*s.stages[0].dt, 1.0);
  EXPECT_TRUE(s.stages[0].reduce_dt);
  EXPECT_EQ(s.monitors[0].every, 1);
  EXPECT_EQ(s.monitors[1].kind, MonitorKind::line);
  EXPECT_EQ(s.monitors[1].points, 2);
  EXPECT_EQ(s.output.fields, (std::vector<std::string>{"T"}));
}

TEST(Scene, MechanicsOptionsDampingAndSampling) {
  const char* text = R"(
[domain]
width = 4.0
height = 2.0

[discretisation]
spacing = 0.1

[materials.rock]
density = 2500
youngs_modulus = "10 GPa"
poisson_ratio = 0.25

[physics]
mechanics = true

[mechanics]
strain = "green_lagrange"
viscosity_alpha = 0.5
viscosity_beta = 1
hourglass = 0.1

[[stage]]
name = "settle"
kind = "geostatic"
steps = 10
viscous_damping = "50 1/s"
local_damping = 0.8
kinetic_damping = true

[[stage]]
name = "load"
kind = "loading"
steps = 10
viscous_damping = 20

[[stage]]
name = "shake"
kind = "loading"
steps = 10
viscous_damping = "2 kHz"

[[monitor]]
name = "probe"
point = [1.0, 1.0]
quantities = ["s1", "s2", "tau_max"]
sampling = "kernel"

[[monitor]]
name = "plain"
point = [2.0, 1.0]
quantities = ["ux"]

[output]
fields = ["u", "sigma", "active"]
)";
  const Scene s = parse_scene(text, "mech.toml");
  EXPECT_EQ(s.mechanics.strain, StrainMeasure::green_lagrange);
  EXPECT_DOUBLE_EQ(s.mechanics.viscosity_alpha, 0.5);
  EXPECT_DOUBLE_EQ(s.mechanics.viscosity_beta, 1.0);
  EXPECT_DOUBLE_EQ(s.mechanics.hourglass, 0.1);
  EXPECT_EQ(s.mechanics.where.file, "mech.toml");
  EXPECT_EQ(s.mechanics.where.line, 17);
  ASSERT_EQ(s.stages.size(), 3u);
  expect_rel(s.stages[0].viscous_damping, 50);
  expect_rel(s.stages[0].local_damping, 0.8);
  EXPECT_TRUE(s.stages[0].kinetic_damping);
  expect_rel(s.stages[1].viscous_damping, 20);  // a bare number is 1/s
  EXPECT_DOUBLE_EQ(s.stages[1].local_damping, 0.0);
  EXPECT_FALSE(s.stages[1].kinetic_damping);
  expect_rel(s.stages[2].viscous_damping, 2000);
  ASSERT_EQ(s.monitors.size(), 2u);
  EXPECT_EQ(s.monitors[0].sampling, MonitorSampling::kernel);
  EXPECT_EQ(s.monitors[0].quantities, (std::vector<std::string>{"sigma_1", "sigma_2", "tau_max"}));
  EXPECT_EQ(s.monitors[1].sampling, MonitorSampling::nearest);
  EXPECT_EQ(s.output.fields, (std::vector<std::string>{"u", "sigma", "active"}));

  // the resolved text keeps the new keys and reparses to the same values
  EXPECT_NE(s.resolved_text.find("[mechanics]"), std::string::npos) << s.resolved_text;
  EXPECT_NE(s.resolved_text.find("strain = 'green_lagrange'"), std::string::npos) << s.resolved_text;
  EXPECT_NE(s.resolved_text.find("viscous_damping = '50 1/s'"), std::string::npos) << s.resolved_text;
  EXPECT_NE(s.resolved_text.find("sampling = 'kernel'"), std::string::npos) << s.resolved_text;
  const Scene r = parse_scene(s.resolved_text, "resolved.toml");
  EXPECT_EQ(r.mechanics.strain, s.mechanics.strain);
  EXPECT_EQ(r.mechanics.hourglass, s.mechanics.hourglass);
  EXPECT_EQ(r.stages[0].viscous_damping, s.stages[0].viscous_damping);
  EXPECT_EQ(r.stages[0].local_damping, s.stages[0].local_damping);
  EXPECT_EQ(r.stages[0].kinetic_damping, s.stages[0].kinetic_damping);
  EXPECT_EQ(r.monitors[0].sampling, s.monitors[0].sampling);
}

TEST(Scene, MechanicsTableByOverrideAndWithoutMechanics) {
  const Scene s = parse_scene(minimal_scene, "m.toml",
                              {"mechanics.strain=green_lagrange", "mechanics.hourglass=0.05",
                               "stage[0].viscous_damping=\"10 Hz\"", "stage[0].local_damping=0.7"});
  EXPECT_EQ(s.mechanics.strain, StrainMeasure::green_lagrange);
  EXPECT_DOUBLE_EQ(s.mechanics.hourglass, 0.05);
  EXPECT_DOUBLE_EQ(s.mechanics.viscosity_alpha, 1.0);
  EXPECT_EQ(s.mechanics.where.file, "--set");
  expect_rel(s.stages[0].viscous_damping, 10);
  expect_rel(s.stages[0].local_damping, 0.7);
  EXPECT_NE(s.resolved_text.find("hourglass = 0.05"), std::string::npos) << s.resolved_text;

  // a [mechanics] table with physics.mechanics = false is read, not refused
  const Scene h = parse_scene(minimal_scene, "m.toml",
                              {"physics.mechanics=false", "mechanics.viscosity_beta=2"});
  EXPECT_FALSE(h.physics.mechanics);
  EXPECT_DOUBLE_EQ(h.mechanics.viscosity_beta, 2.0);
}

TEST(Scene, NamesInOnePlace) {
  EXPECT_EQ(frame_field_names(), (std::vector<std::string>{"u", "v", "sigma", "p", "T", "D", "vw",
                                                           "kappa", "active", "x"}));
  EXPECT_EQ(monitor_quantity_names(),
            (std::vector<std::string>{"u_x", "u_y", "v_x", "v_y", "sigma_xx", "sigma_yy",
                                      "sigma_xy", "sigma_zz", "sigma_1", "sigma_2", "tau_max",
                                      "p", "T", "D"}));
}

}  // namespace
}  // namespace htmsph
