// Bad scene input: every message names the file, the line, the key and what is allowed.
#include <gtest/gtest.h>

#include <initializer_list>
#include <string>
#include <vector>

#include "engine/scene/load.hpp"

namespace htmsph {
namespace {

/// A valid scene; each test breaks one thing in it.
const std::string base_scene = R"(title = "errors"

[domain]
width = "10 m"
height = "10 m"

[[domain.hole]]
name = "bore"
shape = "circle"
centre = [5.0, 5.0]
radius = "1 m"

[discretisation]
spacing = "0.5 m"

[materials.rock]
density = 2600
youngs_modulus = "10 GPa"
poisson_ratio = 0.25

[physics]
mechanics = true

[[boundary]]
region = "left"
field = "normal_displacement"
value = 0.0

[[stage]]
name = "load"
kind = "loading"
steps = 10

[[monitor]]
name = "probe"
point = [1.0, 1.0]
quantities = ["ux"]
)";

/// `text` with `from` replaced by `to` (which must occur).
std::string with(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the scene";
  if (at == std::string::npos) return text;
  std::string out = text;
  out.replace(at, from.size(), to);
  return out;
}
std::string with(const std::string& from, const std::string& to) { return with(base_scene, from, to); }

/// The 1-based line of the first occurrence of `needle`.
int line_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << "'" << needle << "' not in the scene";
  int line = 1;
  for (std::size_t i = 0; i < at && i < text.size(); ++i) line += text[i] == '\n' ? 1 : 0;
  return line;
}

/// Parse `text` as bad.toml and check the error: "FILE:LINE: key 'KEY': ..." containing every
/// one of `parts`.
void expect_error(const std::string& text, int line, const std::string& key,
                  std::initializer_list<std::string> parts,
                  const std::vector<std::string>& overrides = {}) {
  const std::string file = line == 0 ? "--set" : "bad.toml";
  try {
    (void)parse_scene(text, "bad.toml", overrides);
    ADD_FAILURE() << "no error; expected one at " << file << ":" << line << " key '" << key << "'";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), file) << what;
    EXPECT_EQ(e.line(), line) << what;
    EXPECT_EQ(e.key(), key) << what;
    const std::string head = file + ":" + std::to_string(line) + ": ";
    EXPECT_EQ(what.rfind(head, 0), 0u) << what;
    if (!key.empty()) {
      EXPECT_NE(what.find("key '" + key + "': found "), std::string::npos) << what;
      EXPECT_NE(what.find("; allowed "), std::string::npos) << what;
    }
    for (const auto& p : parts) EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
  }
}

TEST(SceneErrors, BaseSceneIsValid) { EXPECT_NO_THROW((void)parse_scene(base_scene, "bad.toml")); }

TEST(SceneErrors, UnknownKeySuggestsTheClosest) {
  const std::string t = with("spacing = \"0.5 m\"", "spaceing = \"0.5 m\"");
  expect_error(t, line_of(t, "spaceing"), "discretisation.spaceing",
               {"an unknown key", "did you mean 'spacing'?", "spacing, lattice, kernel"});
}

TEST(SceneErrors, UnknownTopLevelKey) {
  const std::string t = with("title = \"errors\"", "titel = \"errors\"");
  expect_error(t, 1, "titel", {"did you mean 'title'?", "at the top level"});
}

TEST(SceneErrors, UnknownMaterialProperty) {
  const std::string t = with("poisson_ratio = 0.25", "poissons_ratio = 0.25");
  expect_error(t, line_of(t, "poissons_ratio"), "materials.rock.poissons_ratio",
               {"did you mean 'poisson_ratio'?"});
}

TEST(SceneErrors, WrongType) {
  const std::string t = with("width = \"10 m\"", "width = true");
  expect_error(t, line_of(t, "width = true"), "domain.width",
               {"the boolean true", "a length (m, mm, cm, km), > 0 m"});
}

TEST(SceneErrors, FittedWallsNeedRoomAroundTheHole) {
  // The hole's box (4 to 6 m) with fitted_layers + 6 = 10 spacings of 0.5 m around it leaves
  // the 10 m domain; with one layer (3.5 m) it fits.
  const std::string t = with("spacing = \"0.5 m\"", "spacing = \"0.5 m\"\nwalls = \"fitted\"");
  expect_error(t, line_of(t, "walls"), "discretisation.walls",
               {"hole \"bore\" lies within 5 m of the domain's edge", "else \"lattice\""});
  EXPECT_NO_THROW((void)parse_scene(with("spacing = \"0.5 m\"", "spacing = \"0.5 m\"\nwalls = \"fitted\"\nfitted_layers = 1"), "bad.toml"));
  const std::string many = with("spacing = \"0.5 m\"", "spacing = \"0.5 m\"\nfitted_layers = 17");
  expect_error(many, line_of(many, "fitted_layers"), "discretisation.fitted_layers", {"17", "an integer from 1 to 16"});
  const std::string kind = with("spacing = \"0.5 m\"", "spacing = \"0.5 m\"\nwalls = \"curved\"");
  expect_error(kind, line_of(kind, "walls"), "discretisation.walls", {"\"lattice\"", "\"fitted\""});
}

// [[boundary]] at = "wall": only for a held temperature, pore pressure or head on a hole's
// wall, in stages where the hole is open; a value other than "row" or "wall" is refused.
TEST(SceneErrors, HeldAtTheWallOnlyOnAnOpenHolesWall) {
  const std::string heat = with(with("mechanics = true", "mechanics = true\nheat = true"),
                                "poisson_ratio = 0.25",
                                "poisson_ratio = 0.25\nthermal_conductivity = 3.0\nspecific_heat = 800");
  const std::string held = heat + "\n[[boundary]]\nregion = \"wall:bore\"\nfield = \"temperature\"\n"
                                  "value = \"20 degC\"\nat = \"wall\"\n";
  EXPECT_NO_THROW((void)parse_scene(held, "bad.toml"));
  const std::string allowed = "temperature, pore_pressure or head, or a heat_flux or water_flux of 0 (an insulated wall), on wall:HOLE";
  // a mechanical condition
  const std::string mech = with(heat, "value = 0.0", "value = 0.0\nat = \"wall\"");
  expect_error(mech, line_of(mech, "at = \"wall\""), "boundary[0].at",
               {"\"wall\" for field \"normal_displacement\"", allowed});
  // a displacement at the wall: only on a region of held particles beyond the wall
  const std::string side_clamp = with(heat, "field = \"normal_displacement\"\nvalue = 0.0",
                                      "field = \"displacement_x\"\nvalue = 0.0\nat = \"wall\"");
  expect_error(side_clamp, line_of(side_clamp, "at = \"wall\""), "boundary[0].at",
               {"\"wall\" for \"displacement_x\" on \"left\", which has no particles beyond its wall",
                "on a [[region]] box of held particles"});
  // a side of the rectangle, not of a disc; not another region
  const std::string side = held.substr(0, held.rfind("region = \"wall:bore\"")) + "region = \"right\"\n" +
                           "field = \"temperature\"\nvalue = \"20 degC\"\nat = \"wall\"\n";
  EXPECT_NO_THROW((void)parse_scene(side, "good.toml"));
  const std::string disc = with(side, "height = \"10 m\"", "height = \"10 m\"\nshape = \"disc\"");
  expect_error(disc, line_of(disc, "at = \"wall\""), "boundary[1].at",
               {"on the side \"right\" of a disc", allowed});
  const std::string all = with(side, "region = \"right\"", "region = \"all\"");
  expect_error(all, line_of(all, "at = \"wall\""), "boundary[1].at", {"on region \"all\"", allowed});
  // a flux
  const std::string flux = with(held, "field = \"temperature\"\nvalue = \"20 degC\"",
                                "field = \"heat_flux\"\nvalue = \"1 W/m^2\"");
  expect_error(flux, line_of(flux, "at = \"wall\""), "boundary[1].at",
               {"for field \"heat_flux\" with a value other than 0", allowed});
  // an insulated wall: a flux of 0
  EXPECT_NO_THROW((void)parse_scene(with(flux, "value = \"1 W/m^2\"", "value = \"0 W/m^2\""), "good.toml"));
  // a hole excavated by a stage: in every stage, or in one before the excavation
  const std::string later = with(held, "kind = \"loading\"\nsteps = 10",
                                 "kind = \"loading\"\nsteps = 10\n\n[[stage]]\nname = \"dig\"\n"
                                 "kind = \"excavation\"\nexcavate = [\"bore\"]\nsteps = 10");
  expect_error(later, line_of(later, "at = \"wall\""), "boundary[1].at",
               {"excavated at stage \"dig\", in every stage", allowed, "from \"dig\" on"});
  const std::string early = with(later, "at = \"wall\"", "at = \"wall\"\nstages = [\"load\", \"dig\"]");
  expect_error(early, line_of(early, "at = \"wall\""), "boundary[1].at",
               {"in the earlier stage \"load\"", allowed});
  EXPECT_NO_THROW((void)parse_scene(with(later, "at = \"wall\"", "at = \"wall\"\nstages = [\"dig\"]"),
                                    "good.toml"));
  // a roadway's wall
  const std::string road = with(held, "shape = \"circle\"\ncentre = [5.0, 5.0]\nradius = \"1 m\"",
                                "shape = \"roadway\"\ncentre = [5.0, 3.0]\nwidth = \"2 m\"\n"
                                "wall_height = \"1 m\"\narch_radius = \"1 m\"");
  EXPECT_NO_THROW((void)parse_scene(road, "good.toml"));
  // another word
  const std::string word = with(held, "at = \"wall\"", "at = \"surface\"");
  expect_error(word, line_of(word, "at = \"surface\""), "boundary[1].at", {"\"row\"", "\"wall\""});
}

// [[stage]] coupling_ramp_steps: only with a temperature or pore pressure, in a stage that
// moves the rock (a ramp longer than the stage is cut to its steps, not refused).
TEST(SceneErrors, CouplingRampOnlyWhereTheRockMovesUnderAField) {
  const std::string none = with("steps = 10", "steps = 10\ncoupling_ramp_steps = 5");
  expect_error(none, line_of(none, "coupling_ramp_steps"), "stage[0].coupling_ramp_steps",
               {"physics.heat and physics.seepage false", "a temperature or pore pressure"});
  const std::string heated = with(with("mechanics = true", "mechanics = true\nheat = true"),
                                  "poisson_ratio = 0.25",
                                  "poisson_ratio = 0.25\nthermal_conductivity = 3\n"
                                  "specific_heat = 800\nthermal_expansion = 1e-5");
  const std::string flow = with(with(heated, "kind = \"loading\"", "kind = \"steady_flow\""),
                                "steps = 10", "steps = 10\ncoupling_ramp_steps = 5");
  expect_error(flow, line_of(flow, "coupling_ramp_steps"), "stage[0].coupling_ramp_steps",
               {"in a stage of kind \"steady_flow\"", "a stage that moves the rock"});
  EXPECT_NO_THROW((void)parse_scene(with(heated, "steps = 10", "steps = 10\ncoupling_ramp_steps = 11"),
                                    "good.toml"));
}

TEST(SceneErrors, IntegerExpected) {
  const std::string t = with("steps = 10", "steps = 10.5");
  expect_error(t, line_of(t, "steps = 10.5"), "stage[0].steps", {"the number 10.5", "an integer >= 0"});
}

TEST(SceneErrors, MissingRequiredKey) {
  const std::string t = with("height = \"10 m\"\n", "");
  expect_error(t, line_of(t, "[domain]"), "domain.height", {"required", "a length"});
}

TEST(SceneErrors, MissingRequiredTable) {
  const std::string t = with("[discretisation]\nspacing = \"0.5 m\"\n", "");
  expect_error(t, 1, "discretisation", {"required", "[discretisation]"});
}

TEST(SceneErrors, UnknownUnit) {
  const std::string t = with("youngs_modulus = \"10 GPa\"", "youngs_modulus = \"10 Gpa\"");
  expect_error(t, line_of(t, "youngs_modulus"), "materials.rock.youngs_modulus",
               {"unknown unit 'Gpa'", "did you mean 'GPa'?", "a pressure (Pa, kPa, MPa, GPa, bar), > 0 Pa"});
}

TEST(SceneErrors, UnitOfTheWrongDimension) {
  const std::string t = with("youngs_modulus = \"10 GPa\"", "youngs_modulus = \"10 m\"");
  expect_error(t, line_of(t, "youngs_modulus"), "materials.rock.youngs_modulus",
               {"unit 'm' is a length, expected a pressure (Pa, kPa, MPa, GPa, bar)"});
}

TEST(SceneErrors, NegativeModulus) {
  const std::string t = with("youngs_modulus = \"10 GPa\"", "youngs_modulus = \"-10 GPa\"");
  expect_error(t, line_of(t, "youngs_modulus"), "materials.rock.youngs_modulus",
               {"\"-10 GPa\" (= -1e+10 Pa)", "> 0 Pa"});
}

TEST(SceneErrors, PoissonRatioAtOneHalf) {
  const std::string t = with("poisson_ratio = 0.25", "poisson_ratio = 0.5");
  expect_error(t, line_of(t, "poisson_ratio"), "materials.rock.poisson_ratio",
               {"found 0.5", "in (-1, 0.5)"});
}

TEST(SceneErrors, PoissonRatioAtMinusOne) {
  const std::string t = with("poisson_ratio = 0.25", "poisson_ratio = -1");
  expect_error(t, line_of(t, "poisson_ratio"), "materials.rock.poisson_ratio",
               {"found -1", "in (-1, 0.5)"});
}

TEST(SceneErrors, ZeroSpacing) {
  const std::string t = with("spacing = \"0.5 m\"", "spacing = 0");
  expect_error(t, line_of(t, "spacing"), "discretisation.spacing", {"found 0", "> 0 m"});
}

TEST(SceneErrors, NegativeSpacing) {
  const std::string t = with("spacing = \"0.5 m\"", "spacing = \"-5 cm\"");
  expect_error(t, line_of(t, "spacing"), "discretisation.spacing", {"-0.05", "> 0 m"});
}

TEST(SceneErrors, SupportFactorBelowOne) {
  const std::string t = with("spacing = \"0.5 m\"", "spacing = \"0.5 m\"\nsupport_factor = 0.8");
  expect_error(t, line_of(t, "support_factor"), "discretisation.support_factor", {"found 0.8", ">= 1"});
}

TEST(SceneErrors, SupportRadiusBelowSpacing) {
  const std::string t = with("spacing = \"0.5 m\"", "spacing = \"0.5 m\"\nsupport_radius = \"0.3 m\"");
  expect_error(t, line_of(t, "support_radius"), "discretisation.support_radius",
               {"\"0.3 m\"", ">= spacing = 0.5 m"});
}

TEST(SceneErrors, SupportFactorAndRadiusTogether) {
  const std::string t =
      with("spacing = \"0.5 m\"", "spacing = \"0.5 m\"\nsupport_factor = 3\nsupport_radius = 2.0");
  expect_error(t, line_of(t, "support_radius"), "discretisation.support_radius",
               {"both support_factor and support_radius", "one of support_factor"});
}

TEST(SceneErrors, GeometryThatLeavesNoParticles) {
  std::string t = with("width = \"10 m\"", "width = \"1 m\"");
  t = with(t, "height = \"10 m\"", "height = \"1 m\"");
  t = with(t, "centre = [5.0, 5.0]\nradius = \"1 m\"", "centre = [0.5, 0.5]\nradius = \"0.5 m\"");
  t = with(t, "point = [1.0, 1.0]\n", "point = [0.0, 0.0]\n");
  expect_error(t, line_of(t, "[domain]"), "domain", {"geometry leaves no particles", "at least one"});
}

// shape = "disc": the disc inscribed in the domain rectangle, which must be a square.
std::string disc_scene() {
  std::string t = with("height = \"10 m\"\n", "height = \"10 m\"\nshape = \"disc\"\n");
  t = with(t, "field = \"normal_displacement\"", "field = \"displacement_x\"");
  return with(t, "point = [1.0, 1.0]", "point = [2.0, 5.0]");
}

TEST(SceneErrors, DiscSceneIsValid) {
  const Scene s = parse_scene(disc_scene(), "bad.toml");
  EXPECT_EQ(s.domain.shape, DomainShape::disc);
  EXPECT_EQ(parse_scene(base_scene, "bad.toml").domain.shape, DomainShape::rectangle);
}

TEST(SceneErrors, DiscInARectangleThatIsNotASquare) {
  const std::string t = with(disc_scene(), "height = \"10 m\"", "height = \"12 m\"");
  expect_error(t, line_of(t, "shape = \"disc\""), "domain.shape",
               {"\"disc\" in a 10 m x 12 m rectangle (width and height differ)",
                "with width = height"});
}

TEST(SceneErrors, DiscOverrideOnARectangleThatIsNotASquare) {
  const std::string t = with("height = \"10 m\"", "height = \"12 m\"");
  expect_error(t, 0, "domain.shape", {"width and height differ"},
               {"domain.shape = \"disc\""});
}

TEST(SceneErrors, UnknownDomainShape) {
  const std::string t = with(disc_scene(), "shape = \"disc\"", "shape = \"circle\"");
  expect_error(t, line_of(t, "height = \"10 m\"") + 1, "domain.shape",
               {"\"rectangle\"", "\"disc\""});
}

TEST(SceneErrors, MonitorOutsideTheDisc) {
  // (1, 1) is in the rectangle but 5.66 m from the centre of the disc of radius 5 m
  const std::string t = with(disc_scene(), "point = [2.0, 5.0]", "point = [1.0, 1.0]");
  expect_error(t, line_of(t, "point = [1.0, 1.0]"), "monitor[0].point",
               {"(1, 1), outside the domain", "inside the disc of centre (5, 5) and radius 5 m"});
}

TEST(SceneErrors, FlawEndOutsideTheDomain) {
  const std::string t = base_scene + "\n[[flaw]]\nstart = [1.0, 1.0]\nend = [12.0, 3.0]\n";
  expect_error(t, line_of(t, "end = [12.0"), "flaw[0].end",
               {"(12, 3), outside the domain", "x in [0, 10], y in [0, 10]"});
}

TEST(SceneErrors, CentredFlawOutsideTheDomain) {
  const std::string t = base_scene + "\n[[flaw]]\ncentre = [9.5, 5.0]\nlength = 2.0\nangle = \"0 deg\"\n";
  expect_error(t, line_of(t, "length = 2.0"), "flaw[0].length", {"outside the domain", "x in [0, 10]"});
}

TEST(SceneErrors, FlawInBothForms) {
  const std::string t =
      base_scene + "\n[[flaw]]\nstart = [1.0, 1.0]\nend = [2.0, 2.0]\nlength = 1.0\n";
  expect_error(t, line_of(t, "length = 1.0"), "flaw[0].length",
               {"both forms", "either start + end, or centre + length + angle"});
}

TEST(SceneErrors, MonitorOutsideTheDomain) {
  const std::string t = with("point = [1.0, 1.0]", "point = [1.0, -0.5]");
  expect_error(t, line_of(t, "point = [1.0, -0.5]"), "monitor[0].point",
               {"(1, -0.5), outside the domain", "x in [0, 10], y in [0, 10]"});
}

TEST(SceneErrors, MonitorLineEndOutsideTheDomain) {
  const std::string t =
      with("point = [1.0, 1.0]", "line = { start = [1.0, 1.0], end = [1.0, 11.0], points = 5 }");
  expect_error(t, line_of(t, "line = {"), "monitor[0].line.end", {"(1, 11), outside the domain"});
}

// A spacing far below the domain's size: refused from an O(1) bound before any lattice is
// counted or stored (the scene fuzzer's finding: 0.2e6 m at 1 mm, 4e9 particles, had the
// parser allocate the lattice); 1e300 lattice steps must not overflow the count either.
TEST(SceneErrors, SpacingGivingMoreParticlesThanMemoryHolds) {
  const std::string t = with("spacing = \"0.5 m\"", "spacing = \"1 mm\"");
  expect_error(with(t, "width = \"10 m\"", "width = \"0.2E6 m\""), line_of(t, "spacing = \"1 mm\""),
               "discretisation.spacing", {"particles", "a coarser spacing or a smaller domain"});
  const std::string tiny = with("spacing = \"0.5 m\"", "spacing = \"1e-300 m\"");
  expect_error(tiny, line_of(tiny, "spacing = \"1e-300 m\""), "discretisation.spacing", {"particles"});
}

TEST(SceneErrors, MonitorInAHole) {
  const std::string t = with("point = [1.0, 1.0]", "point = [5.2, 5.0]");
  expect_error(t, line_of(t, "point = [5.2"), "monitor[0].point",
               {"inside hole 'bore'", "outside the holes open from the start"});
}

TEST(SceneErrors, MonitorInAHoleExcavatedLaterIsFine) {
  std::string t = with("point = [1.0, 1.0]", "point = [5.2, 5.0]");
  t = with(t, "steps = 10", "steps = 10\nexcavate = [\"bore\"]");
  EXPECT_NO_THROW((void)parse_scene(t, "bad.toml"));
}

TEST(SceneErrors, UnknownRegionInABoundary) {
  const std::string t = with("region = \"left\"", "region = \"lefft\"");
  expect_error(t, line_of(t, "lefft"), "boundary[0].region",
               {"\"lefft\" (did you mean \"left\"?)", "all, left, right, bottom, top, wall:bore, hole:bore"});
}

TEST(SceneErrors, BoundaryFieldWithoutItsPhysics) {
  const std::string t = with("field = \"normal_displacement\"", "field = \"pore_pressure\"");
  expect_error(t, line_of(t, "pore_pressure"), "boundary[0].field",
               {"physics.seepage = false", "physics.seepage = true for pore_pressure, head, water_flux"});
}

TEST(SceneErrors, HeatBoundaryWithoutHeat) {
  const std::string t = with("field = \"normal_displacement\"\nvalue = 0.0", "field = \"temperature\"\nvalue = \"20 degC\"");
  expect_error(t, line_of(t, "\"temperature\""), "boundary[0].field",
               {"physics.heat = false", "temperature, heat_flux"});
}

TEST(SceneErrors, BoundaryValueOfTheWrongDimension) {
  const std::string t = with("value = 0.0", "value = \"5 MPa\"");
  expect_error(t, line_of(t, "5 MPa"), "boundary[0].value", {"is a pressure, expected a length"});
}

TEST(SceneErrors, BoundaryInAnUnknownStage) {
  const std::string t = with("value = 0.0", "value = 0.0\nstages = [\"lod\"]");
  expect_error(t, line_of(t, "stages = "), "boundary[0].stages", {"did you mean \"load\"?", "names of stages: load"});
}

TEST(SceneErrors, DuplicateStageName) {
  const std::string t = base_scene + "\n[[stage]]\nname = \"load\"\nkind = \"loading\"\nsteps = 5\n";
  expect_error(t, line_of(t, "steps = 5") - 2, "stage[1].name",
               {"\"load\", the name of an earlier stage too", "unique among the stages"});
}

TEST(SceneErrors, StageWithoutStepsOrDuration) {
  const std::string t = with("steps = 10\n", "");
  expect_error(t, line_of(t, "[[stage]]"), "stage[0].steps",
               {"neither steps nor duration", "steps (an integer > 0) or duration (a time > 0)"});
}

TEST(SceneErrors, UnknownStageKind) {
  const std::string t = with("kind = \"loading\"", "kind = \"lodaing\"");
  expect_error(t, line_of(t, "lodaing"), "stage[0].kind",
               {"did you mean \"loading\"?", "one of \"geostatic\", \"steady_flow\""});
}

TEST(SceneErrors, StageWrittenAsATable) {
  const std::string t = with("[[stage]]", "[stage]");
  expect_error(t, line_of(t, "[stage]"), "stage", {"a table ([stage])", "[[stage]]"});
}

TEST(SceneErrors, UnknownKeyInAnInlineTable) {
  const std::string t = with("steps = 10", "steps = 10\nstop = { residul = 1e-6 }");
  expect_error(t, line_of(t, "stop = "), "stage[0].stop.residul", {"did you mean 'residual'?"});
}

TEST(SceneErrors, ExcavatingAnUnknownHole) {
  const std::string t = with("steps = 10", "steps = 10\nexcavate = [\"boer\"]");
  expect_error(t, line_of(t, "excavate"), "stage[0].excavate", {"did you mean \"bore\"?", "names of holes: bore"});
}

// Excavation is the mechanics': in a scene without it a hole is open from the start (an
// excavate there was once accepted and left the hole's rock in place).
TEST(SceneErrors, ExcavatingWithoutMechanics) {
  const std::string t = with(with("steps = 10", "steps = 10\nexcavate = [\"bore\"]"),
                             "mechanics = true", "mechanics = false\nheat = true");
  const std::string heat = with(t, "poisson_ratio = 0.25",
                                "poisson_ratio = 0.25\nthermal_conductivity = 3.0\nspecific_heat = 800");
  const std::string no_mech = heat.substr(0, heat.find("[[boundary]]")) +
                              heat.substr(heat.find("[[stage]]"));
  expect_error(no_mech, line_of(no_mech, "excavate"), "stage[0].excavate",
               {"physics.mechanics = false", "excavate only with physics.mechanics = true"});
}

TEST(SceneErrors, HoleExcavatedTwice) {
  std::string t = with("steps = 10", "steps = 10\nexcavate = [\"bore\"]");
  t += "\n[[stage]]\nname = \"dig\"\nkind = \"excavation\"\nsteps = 5\nexcavate = [\"bore\"]\n";
  expect_error(t, line_of(t, "steps = 5") + 1, "stage[1].excavate",
               {"which stage 'load' excavates already", "at most one stage"});
}

TEST(SceneErrors, HoleOutsideTheDomain) {
  const std::string t = with("centre = [5.0, 5.0]", "centre = [9.5, 5.0]");
  expect_error(t, line_of(t, "centre = [9.5"), "domain.hole[0].centre",
               {"x in [8.5, 10.5]", "inside the domain rectangle"});
}

TEST(SceneErrors, RoadwayArchTooSmall) {
  const std::string t = with("shape = \"circle\"\ncentre = [5.0, 5.0]\nradius = \"1 m\"",
                             "shape = \"roadway\"\ncentre = [5.0, 3.0]\nwidth = 4.0\narch_radius = 1.5");
  expect_error(t, line_of(t, "arch_radius"), "domain.hole[0].arch_radius", {"1.5 m", ">= width / 2 = 2 m"});
}

TEST(SceneErrors, DuplicateHoleName) {
  const std::string t = with("[discretisation]",
                             "[[domain.hole]]\nname = \"bore\"\nshape = \"circle\"\ncentre = [2.0, 2.0]\n"
                             "radius = 0.5\n\n[discretisation]");
  expect_error(t, line_of(t, "centre = [2.0") - 2, "domain.hole[1].name", {"an earlier hole too"});
}

TEST(SceneErrors, TomlSyntaxErrorWithLine) {
  const std::string t = with("poisson_ratio = 0.25", "poisson_ratio = = 0.25");
  const int line = line_of(t, "poisson_ratio");
  try {
    (void)parse_scene(t, "bad.toml");
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("bad.toml:" + std::to_string(line) + ": TOML syntax error: ", 0), 0u) << what;
    EXPECT_EQ(e.line(), line);
    EXPECT_TRUE(e.key().empty());
  }
}

TEST(SceneErrors, MissingFile) {
  try {
    (void)load_scene("no_such_scene.toml");
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), "no_such_scene.toml: cannot open scene file");
    EXPECT_EQ(e.line(), 0);
  }
}

TEST(SceneErrors, BadSetValue) {
  expect_error(base_scene, 0, "materials.rock.youngs_modulus",
               {"unknown unit 'Gpa'", "from --set 'materials.rock.youngs_modulus=10 Gpa'",
                "a pressure (Pa, kPa, MPa, GPa, bar)"},
               {"materials.rock.youngs_modulus=10 Gpa"});
}

TEST(SceneErrors, SetOnAMissingArrayElement) {
  expect_error(base_scene, 0, "stage[3]",
               {"no element 3 ('stage' has 1 elements)", "an index from 0 to 0", "in --set 'stage[3].steps=100'"},
               {"stage[3].steps=100"});
}

TEST(SceneErrors, SetOnAMissingArray) {
  expect_error(base_scene, 0, "flaw[0]", {"no array 'flaw'"}, {"flaw[0].start=[1.0, 1.0]"});
}

TEST(SceneErrors, SetWithoutEquals) {
  expect_error(base_scene, 0, "", {"not of the form key=value", "KEY.PATH=VALUE"}, {"stage[0].steps"});
}

TEST(SceneErrors, SetCreatingAnUnknownKey) {
  expect_error(base_scene, 0, "discretisation.spacng",
               {"did you mean 'spacing'?", "from --set 'discretisation.spacng=0.1'"},
               {"discretisation.spacng=0.1"});
}

TEST(SceneErrors, FrictionAngleWithoutUnit) {
  std::string t = with("mechanics = true", "mechanics = true\nfracture = true");
  t = with(t, "poisson_ratio = 0.25",
           "poisson_ratio = 0.25\ntensile_strength = \"1 MPa\"\ncohesion = \"5 MPa\"\nfriction_angle = 30");
  expect_error(t, line_of(t, "friction_angle"), "materials.rock.friction_angle",
               {"30 (a bare number is rad)", "[0, 90 deg)", "write \"30 deg\""});
}

TEST(SceneErrors, FractureOutOfPlaneStressChoice) {
  std::string t = with("mechanics = true", "mechanics = true\nfracture = true");
  t = with(t, "poisson_ratio = 0.25",
           "poisson_ratio = 0.25\ntensile_strength = \"1 MPa\"\ncohesion = \"5 MPa\"\n"
           "friction_angle = \"30 deg\"");
  t += "\n[fracture]\nout_of_plane_stress = \"plane_stress\"\n";
  expect_error(t, line_of(t, "out_of_plane_stress"), "fracture.out_of_plane_stress",
               {"found \"plane_stress\"", "one of \"included\", \"ignored\""});
  t = with(t, "\"plane_stress\"", "\"ignored\"");
  EXPECT_FALSE(parse_scene(t, "bad.toml").fracture.out_of_plane_stress);
  EXPECT_TRUE(parse_scene(with(t, "\"ignored\"", "\"included\""), "bad.toml")
                  .fracture.out_of_plane_stress);
}

TEST(SceneErrors, HeterogeneityWithoutFracture) {
  const std::string t = base_scene + "\n[heterogeneity]\nmodulus = 10\n";
  expect_error(t, line_of(t, "[heterogeneity]"), "heterogeneity",
               {"physics.fracture = false", "only with physics.fracture = true"});
}

TEST(SceneErrors, FractureWithoutMechanics) {
  const std::string t = with("mechanics = true", "fracture = true");
  expect_error(t, line_of(t, "fracture = true"), "physics.fracture", {"mechanics = false", "together with mechanics = true"});
}

TEST(SceneErrors, MissingPropertyForThePhysics) {
  const std::string t = with("youngs_modulus = \"10 GPa\"\n", "");
  expect_error(t, line_of(t, "[materials.rock]"), "materials.rock.youngs_modulus",
               {"no youngs_modulus (physics.mechanics = true needs it)", "base material 'rock'"});
}

TEST(SceneErrors, SeepageWithoutConductivity) {
  const std::string t = with("poisson_ratio = 0.25", "poisson_ratio = 0.25\nporosity = 0.1");
  expect_error(t, line_of(t, "[materials.rock]"), "materials.rock.hydraulic_conductivity",
               {"neither hydraulic_conductivity nor permeability"}, {"physics.seepage=true"});
}

TEST(SceneErrors, NoBaseMaterial) {
  const std::string t = with("[materials.rock]", "[[region]]\nname = \"zone\"\nshape = \"box\"\n"
                             "min = [0.0, 0.0]\nmax = [1.0, 1.0]\n\n[materials.rock]\nregion = \"zone\"");
  expect_error(t, line_of(t, "[materials.rock]"), "materials",
               {"no material with region \"all\"", "exactly one material with region = \"all\""});
}

TEST(SceneErrors, TwoBaseMaterials) {
  const std::string t = with("[physics]", "[materials.other]\nregion = \"all\"\n\n[physics]");
  expect_error(t, line_of(t, "region = \"all\""), "materials.other.region",
               {"a second material with region \"all\"", "exactly one"});
}

TEST(SceneErrors, PorosityOfOne) {
  const std::string t = with("poisson_ratio = 0.25", "poisson_ratio = 0.25\nporosity = \"100 %\"");
  expect_error(t, line_of(t, "porosity"), "materials.rock.porosity", {"\"100 %\" (= 1)", "in [0, 1)"});
}

TEST(SceneErrors, DamageBoundsOutOfOrder) {
  const std::string t = with("poisson_ratio = 0.25", "poisson_ratio = 0.25\ndamage_lower = 0.8\ndamage_upper = 0.4");
  expect_error(t, line_of(t, "damage_lower"), "materials.rock.damage_lower", {"above damage_upper", "damage_lower <= damage_upper"});
}

TEST(SceneErrors, OutputFieldWithoutItsPhysics) {
  const std::string t = base_scene + "\n[output]\nfields = [\"u\", \"p\"]\n";
  expect_error(t, line_of(t, "fields = "), "output.fields", {"\"p\" with physics.seepage = false"});
}

TEST(SceneErrors, UnknownOutputField) {
  const std::string t = base_scene + "\n[output]\nfields = [\"sigma\", \"stress\"]\n";
  expect_error(t, line_of(t, "fields = "), "output.fields", {"\"stress\"", "u, v, sigma, p, T, D, vw, kappa"});
}

TEST(SceneErrors, UnknownMonitorQuantity) {
  const std::string t = with("quantities = [\"ux\"]", "quantities = [\"ux\", \"uz\"]");
  expect_error(t, line_of(t, "quantities"), "monitor[0].quantities", {"\"uz\"", "u_x, u_y, v_x, v_y"});
}

TEST(SceneErrors, MonitorWithPointAndLine) {
  const std::string t = with("point = [1.0, 1.0]", "point = [1.0, 1.0]\nline = { start = [1.0, 1.0], end = [2.0, 2.0] }");
  expect_error(t, line_of(t, "line = "), "monitor[0].line", {"both point and line"});
}

TEST(SceneErrors, InitialStressGivenTwice) {
  const std::string t = base_scene + "\n[initial]\nvertical_stress = \"10 MPa\"\nstress = [0, 0, 0]\n";
  expect_error(t, line_of(t, "stress = [0"), "initial.stress", {"both stress and vertical_stress"});
}

TEST(SceneErrors, LatticeChoiceSuggestion) {
  const std::string t = with("spacing = \"0.5 m\"", "spacing = \"0.5 m\"\nlattice = \"hexagnal\"");
  expect_error(t, line_of(t, "lattice"), "discretisation.lattice",
               {"did you mean \"hexagonal\"?", "one of \"square\", \"hexagonal\""});
}

TEST(SceneErrors, LinkPrecisionChoice) {
  const std::string t = with("spacing = \"0.5 m\"", "spacing = \"0.5 m\"\nlink_precision = \"half\"");
  expect_error(t, line_of(t, "link_precision"), "discretisation.link_precision",
               {"\"half\"", "one of \"double\", \"float\""});
}

TEST(SceneErrors, BuiltInRegionName) {
  const std::string t = with("[materials.rock]", "[[region]]\nname = \"top\"\nshape = \"box\"\n"
                             "min = [0.0, 0.0]\nmax = [1.0, 1.0]\n\n[materials.rock]");
  expect_error(t, line_of(t, "name = \"top\""), "region[0].name", {"\"top\"", "other than the built-in"});
}

TEST(SceneErrors, NegativeSeed) {
  const std::string t = with("title = \"errors\"", "title = \"errors\"\nseed = -1");
  expect_error(t, 2, "seed", {"found -1", "an integer >= 0"});
}

TEST(SceneErrors, TemperatureBelowAbsoluteZero) {
  const std::string t = base_scene + "\n[initial]\ntemperature = \"-10 K\"\n";
  expect_error(t, line_of(t, "temperature"), "initial.temperature", {">= -273.15 degC"});
}

// ---------------------------------------------------------------- [mechanics], damping, sampling

TEST(SceneErrors, UnknownKeyInMechanics) {
  const std::string t = base_scene + "\n[mechanics]\nstrian = \"green_lagrange\"\n";
  expect_error(t, line_of(t, "strian"), "mechanics.strian",
               {"found an unknown key (did you mean 'strain'?)",
                "allowed the keys in [mechanics]: strain, viscosity_alpha, viscosity_beta, hourglass"});
}

TEST(SceneErrors, MechanicsNotATable) {
  const std::string t = with("title = \"errors\"", "title = \"errors\"\nmechanics = 1");
  expect_error(t, 2, "mechanics", {"found the integer 1", "allowed a table ([mechanics] or { ... })"});
}

TEST(SceneErrors, UnknownStrainMeasure) {
  const std::string t = base_scene + "\n[mechanics]\nstrain = \"small\"\n";
  expect_error(t, line_of(t, "strain = "), "mechanics.strain",
               {"found \"small\"; allowed one of \"euler_almansi\", \"green_lagrange\""});
}

TEST(SceneErrors, StrainMeasureSuggestion) {
  const std::string t = base_scene + "\n[mechanics]\nstrain = \"green_lagrang\"\n";
  expect_error(t, line_of(t, "strain = "), "mechanics.strain",
               {"\"green_lagrang\" (did you mean \"green_lagrange\"?)", "one of \"euler_almansi\""});
}

TEST(SceneErrors, NegativeViscosityAlpha) {
  const std::string t = base_scene + "\n[mechanics]\nviscosity_alpha = -1\n";
  expect_error(t, line_of(t, "viscosity_alpha"), "mechanics.viscosity_alpha",
               {"found -1; allowed a dimensionless number, >= 0"});
}

TEST(SceneErrors, ViscosityBetaOfTheWrongType) {
  const std::string t = base_scene + "\n[mechanics]\nviscosity_beta = true\n";
  expect_error(t, line_of(t, "viscosity_beta"), "mechanics.viscosity_beta",
               {"found the boolean true; allowed a dimensionless number, >= 0"});
}

TEST(SceneErrors, HourglassNotANumber) {
  const std::string t = base_scene + "\n[mechanics]\nhourglass = \"abc\"\n";
  expect_error(t, line_of(t, "hourglass"), "mechanics.hourglass",
               {"found \"abc\": 'abc' does not start with a number",
                "; allowed a dimensionless number, >= 0"});
}

TEST(SceneErrors, LocalDampingOfOne) {
  const std::string t = with("steps = 10", "steps = 10\nlocal_damping = 1.0");
  expect_error(t, line_of(t, "local_damping"), "stage[0].local_damping",
               {"found 1; allowed a dimensionless number, in [0, 1)"});
}

TEST(SceneErrors, NegativeLocalDamping) {
  const std::string t = with("steps = 10", "steps = 10\nlocal_damping = -0.1");
  expect_error(t, line_of(t, "local_damping"), "stage[0].local_damping", {"found -0.1", "in [0, 1)"});
}

TEST(SceneErrors, ViscousDampingOfTheWrongUnit) {
  const std::string t = with("steps = 10", "steps = 10\nviscous_damping = \"5 m\"");
  expect_error(t, line_of(t, "viscous_damping"), "stage[0].viscous_damping",
               {"found \"5 m\": unit 'm' is a length, expected a rate (1/s, Hz)",
                "; allowed a rate (1/s, Hz), >= 0 1/s"});
}

TEST(SceneErrors, NegativeViscousDamping) {
  const std::string t = with("steps = 10", "steps = 10\nviscous_damping = \"-5 1/s\"");
  expect_error(t, line_of(t, "viscous_damping"), "stage[0].viscous_damping",
               {"found \"-5 1/s\" (= -5 1/s)", "allowed a rate (1/s, Hz), >= 0 1/s"});
}

TEST(SceneErrors, KineticDampingNotABoolean) {
  const std::string t = with("steps = 10", "steps = 10\nkinetic_damping = 3");
  expect_error(t, line_of(t, "kinetic_damping"), "stage[0].kinetic_damping",
               {"found the integer 3; allowed true or false"});
}

TEST(SceneErrors, MisspeltStageDampingKey) {
  const std::string t = with("steps = 10", "steps = 10\nkinetic_dampng = true");
  expect_error(t, line_of(t, "kinetic_dampng"), "stage[0].kinetic_dampng",
               {"did you mean 'kinetic_damping'?", "viscous_damping, local_damping, kinetic_damping"});
}

TEST(SceneErrors, UnknownMonitorSampling) {
  const std::string t = with("quantities = [\"ux\"]", "quantities = [\"ux\"]\nsampling = \"linear\"");
  expect_error(t, line_of(t, "sampling"), "monitor[0].sampling",
               {"found \"linear\"; allowed one of \"nearest\", \"kernel\""});
}

TEST(SceneErrors, PrincipalStressWithoutMechanics) {
  std::string t = with("mechanics = true", "mechanics = false");
  t = with(t, "[[boundary]]\nregion = \"left\"\nfield = \"normal_displacement\"\nvalue = 0.0\n", "");
  t = with(t, "quantities = [\"ux\"]", "quantities = [\"tau_max\"]");
  expect_error(t, line_of(t, "tau_max"), "monitor[0].quantities",
               {"found \"tau_max\" with physics.mechanics = false",
                "(physics.mechanics = true for \"tau_max\")"});
}

TEST(SceneErrors, NewNamesAreListed) {
  const std::string t = with("quantities = [\"ux\"]", "quantities = [\"ux\", \"tau\"]");
  expect_error(t, line_of(t, "quantities"), "monitor[0].quantities",
               {"sigma_xy, sigma_zz, sigma_1, sigma_2, tau_max, p, T, D"});
  const std::string o = base_scene + "\n[output]\nfields = [\"u\", \"alive\"]\n";
  expect_error(o, line_of(o, "fields = "), "output.fields",
               {"\"alive\" (did you mean \"active\"?)", "u, v, sigma, p, T, D, vw, kappa, active"});
}

}  // namespace
}  // namespace htmsph
