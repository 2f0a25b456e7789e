#pragma once
// The typed scene model: everything one scene file (scenarios/*.toml) asks for.
// Values are SI; temperatures in degC; angles in rad. The format is documented key by
// key in docs/SCENE_FORMAT.md; the parser (scene/parse.cpp) is its only producer.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/quantities.hpp"
#include "engine/scene/scene_basics.hpp"  // Vec2, SourceRef, Discretisation, Flaw
#include "kernels/link_mean.hpp"

namespace htmsph {

// ---------------------------------------------------------------- [domain]
enum class HoleShape { circle, roadway };

/// A hole cut from the domain rectangle. Circle: centre + radius. Roadway: a rectangle
/// of `width` x `wall_height` standing on its floor centre `centre`, topped by a circular
/// arch of `arch_radius` through the two wall tops (a semicircle when arch_radius = width/2).
struct Hole {
  std::string name;
  HoleShape shape = HoleShape::circle;
  Vec2 centre{0, 0};
  double radius = 0;                                      // circle (m)
  double width = 0, wall_height = 0, arch_radius = 0;     // roadway (m)
  std::string excavate_at;  // derived from [[stage]] excavate: the stage that opens the hole
                            // (empty: open from the start)
  SourceRef where;
};

/// The outline of the rock: the domain rectangle, or the disc inscribed in it (width =
/// height = the diameter; centre at origin + (width, height) / 2).
enum class DomainShape { rectangle, disc };

struct Domain {
  Vec2 origin{0, 0};  // lower-left corner of the rectangle (m)
  double width = 0, height = 0;  // (m)
  DomainShape shape = DomainShape::rectangle;
  std::vector<Hole> holes;
  SourceRef where;
};

// ---------------------------------------------------------------- [materials.NAME]
/// Material properties a scene may give. A property missing from a material is absent
/// (std::nullopt); the physics that needs it asks for it at load time.
enum class Prop : int {
  density,                   // kg/m^3 (skeleton/rock)
  youngs_modulus,            // Pa
  poisson_ratio,             // -
  porosity,                  // -
  biot_coefficient,          // -
  thermal_expansion,         // 1/K, linear, skeleton
  tensile_strength,          // Pa
  cohesion,                  // Pa
  friction_angle,            // rad
  permeability,              // m^2 (intrinsic, storage domain)
  hydraulic_conductivity,    // m/s (storage domain, at the reference temperature)
  damaged_hydraulic_conductivity,  // m/s (damage domain)
  thermal_conductivity,      // W/(m K) (skeleton)
  specific_heat,             // J/(kg K) (skeleton)
  thermal_diffusivity,       // m^2/s
  water_density,             // kg/m^3
  water_compressibility,     // 1/Pa
  water_thermal_expansion,   // 1/K, volumetric
  water_viscosity,           // Pa s (dynamic)
  water_thermal_conductivity,  // W/(m K)
  water_specific_heat,       // J/(kg K)
  damage_lower,              // c1 of Eq. 1, -
  damage_upper,              // c2 of Eq. 1, -
  reference_temperature,     // degC: Theta0 at which hydraulic_conductivity, permeability and
                             // damaged_hydraulic_conductivity hold (Eq. 6)
  fracture_aperture,         // m: b0 of Eqs. 4, 7
  fracture_density,          // 1/m: lambda of Eqs. 4, 7 (storage domain)
  permeability_stress_coupling,  // -: a of Eqs. 4, 7
  damaged_thermal_conductivity,  // W/(m K): lambda_d of Eq. 8 (default 0, Eq. 9)
  soret_coefficient,         // m^2/(s K): D_Theta of Eqs. 11, 38 (thermo-osmosis; default 0)
  grain_bulk_modulus,        // Pa: K_s of the storage (alpha - n) / K_s (absent: rigid grains)
  count
};
inline constexpr int prop_count = static_cast<int>(Prop::count);

struct Material {
  std::string name;
  std::string region = "all";  // particles of this region get this material
  std::array<std::optional<double>, prop_count> value{};
  SourceRef where;

  [[nodiscard]] const std::optional<double>& operator[](Prop p) const {
    return value[static_cast<int>(p)];
  }
  std::optional<double>& operator[](Prop p) { return value[static_cast<int>(p)]; }
};

// ---------------------------------------------------------------- [physics]
struct Physics {
  bool mechanics = false;
  bool fracture = false;
  bool seepage = false;
  bool heat = false;
  /// With mechanics, seepage and heat run only where something that runs reads them
  /// (engine/sim/active_coupling.hpp, running_physics); true runs every field turned on,
  /// read or not (the uncoupled fields as outputs of their own).
  bool run_uncoupled = false;
  Vec2 gravity{0, 0};  // m/s^2
  SourceRef where;
};

// ---------------------------------------------------------------- [coupling]
/// Which coupling terms between the fields are on (docs/SCENE_FORMAT.md, [coupling]; the
/// equations in docs/SEEPAGE.md and docs/HEAT.md). A term acts only where the physics of
/// both its fields runs. `[physics] coupling` gives all at once: "none", "HM" (biot_stress,
/// strain_storage), "TM" (thermal_stress, thermoelastic), "HT" (thermal_pressure,
/// advection, thermal_permeability), "HTM" (all: the default); a [coupling] table then sets
/// single terms.
struct Coupling {
  bool biot_stress = true;       // -alpha (p - p0) I in the stress (Eq. 22)
  bool thermal_stress = true;    // -3 K beta (T - T0) I in the stress (Eq. 22)
  bool strain_storage = true;    // alpha d(eps_kk)/dt in the pore-pressure equation (Eq. 16)
  bool thermal_pressure = true;  // -n beta_w dT/dt in the pore-pressure equation (Eq. 16)
  bool advection = true;         // rho_w c_w v_w . grad T in the heat equation (Eq. 16)
  bool thermoelastic = true;     // (1-n) Theta0 3 K beta_s d(eps_kk)/dt in the heat equation
  bool thermal_permeability = true;  // kappa(Theta) of Eq. 6 from the heat's temperature
  SourceRef where;
};

// ---------------------------------------------------------------- [mechanics]
/// Strain measure of the constitutive law (Eq. 22):
///   euler_almansi:  e = (I - F^-T F^-1) / 2, sigma = C:e + ... (the paper, Eq. 23)
///   green_lagrange: E = (F^T F - I) / 2, S = C:E + ..., sigma = F S F^T / J
///                   (St Venant-Kirchhoff: hyperelastic, conserves energy exactly)
enum class StrainMeasure { euler_almansi, green_lagrange };

/// Free surfaces (docs/MECHANICS.md, "Free surfaces"):
///   none:       the first-order corrected gradient everywhere, the pair force as it is
///   quadratic:  rows with a one-sided neighbourhood get the quadratic gradient correction
///               (kernels/gradient_correction.hpp); the pair force stays the derivative of
///               the discrete energy (for vibrations and waves)
///   consistent: the quadratic correction, and the rows near the outer sides and open hole
///               walls the surface-consistency force (kernels/momentum.hpp): uniform
///               stresses are exact equilibria (for settled states; not energy-conserving)
enum class SurfaceTreatment { none, quadratic, consistent };
/// The scene's words for them, indexed by the enumerator.
inline constexpr std::array<const char*, 3> kSurfaceTreatmentNames{"none", "quadratic",
                                                                   "consistent"};

struct MechanicsOptions {
  StrainMeasure strain = StrainMeasure::euler_almansi;
  SurfaceTreatment surface = SurfaceTreatment::none;
  double viscosity_alpha = 1.0;   // Monaghan-Gingold linear coefficient (Eq. 27), >= 0
  double viscosity_beta = 0.0;    // quadratic coefficient, >= 0
  double hourglass = 0.0;         // zero-energy mode control gamma, >= 0 (0: off)
  SourceRef where;
};

// ---------------------------------------------------------------- [[region]]
enum class RegionShape { box, circle };

/// A named region beside the built-in ones: "all", "left", "right", "bottom", "top"
/// (outer boundary layers), "wall:HOLE" (the wall layer of a hole) and "hole:HOLE" (the
/// particles inside a hole that is excavated at a stage).
struct Region {
  std::string name;
  RegionShape shape = RegionShape::box;
  Vec2 min{0, 0}, max{0, 0};  // box (m)
  Vec2 centre{0, 0};          // circle (m)
  double radius = 0;          // circle (m)
  SourceRef where;
};

// ---------------------------------------------------------------- [[boundary]]
enum class BcField {
  displacement_x,     // m
  displacement_y,     // m
  normal_displacement,  // m, along the outward normal of an outer boundary or hole wall (rollers: 0)
  velocity_x,         // m/s
  velocity_y,         // m/s
  traction_x,         // Pa
  traction_y,         // Pa
  normal_pressure,    // Pa, compressive, on the outward normal
  pore_pressure,      // Pa
  head,               // m
  temperature,        // degC
  water_flux,         // m/s, outward positive
  heat_flux,          // W/m^2, outward positive
};

struct Boundary {
  std::string region;
  BcField field = BcField::displacement_x;
  double value = 0;
  std::vector<std::string> stages;  // empty: every stage
  // at = "wall" (a temperature, pore pressure or head on a hole's wall): the value
  // holds at the wall itself, by mirror values across it (engine/sim/wall_mirror.hpp),
  // instead of on the region's particles ("row", the default)
  bool at_wall = false;
  SourceRef where;
};

// ---------------------------------------------------------------- [heterogeneity]
enum class WeibullParameter { mean, scale };
enum class LinkStrengthRule { mean, minimum };

struct Heterogeneity {
  bool enabled = false;
  double modulus = 0;                 // Weibull modulus m (homogeneity), > 0
  WeibullParameter given = WeibullParameter::mean;  // the material's cohesion is the mean or the scale
  bool tensile_strength = false;      // also draw the tensile strength
  LinkStrengthRule link_rule = LinkStrengthRule::mean;
  std::uint64_t seed = 0;
  SourceRef where;
};

// ---------------------------------------------------------------- [fracture]
/// Where a link's normal and shear stresses are taken (docs/FRACTURE.md):
///   principal: tension when the maximum principal stress of the link stress reaches the
///              tensile strength; shear when its Mohr circle touches the Mohr-Coulomb line
///              (the critical plane);
///   link:      on the plane normal to the link's current direction: tension when the
///              normal stress reaches the tensile strength, shear when
///              |tau| >= c - sigma_n tan(phi) (sigma_n tension positive).
enum class FailurePlane { principal, link };

struct FractureOptions {
  FailurePlane plane = FailurePlane::principal;
  bool recorrect = true;  // recompute the gradient correction of particles that lose links
  /// With recorrect and the gradient correction: a particle whose remaining links no longer
  /// span the plane (a singular correction, or a weakest moment below kReleaseMoment) loses
  /// them too (docs/FRACTURE.md, "Release").
  bool release = true;
  /// > 0: a pair stretched beyond (1 + critical_stretch) of its reference length breaks in
  /// tension whatever the stresses (docs/FRACTURE.md, "Critical stretch"); 0: off.
  double critical_stretch = 0;
  /// Closed cracks (broken links whose stress term is compressive) carry the normal force
  /// and Coulomb friction (docs/FRACTURE.md); off: broken links carry nothing (Eq. 32).
  bool contact = false;
  /// With contact: the tangential springs' stiffness k_t / k_n (kernels/contact.hpp): a
  /// closed crack holds a shear load below its friction; 0: the friction is a dashpot alone,
  /// under which any shear load creeps.
  double contact_shear_stiffness = 0.5;
  /// The stress the criteria read: the effective stress sigma + alpha p I (pore pressure
  /// loosening the rock, Terzaghi; with the Biot stress term on) or the total stress.
  bool effective_stress = true;
  /// The principal reading takes the plane-strain sigma_zz among the principal stresses
  /// (tension on the largest of the three, Mohr-Coulomb on the largest Mohr circle); off:
  /// the in-plane principal stresses alone (docs/FRACTURE.md, "The out-of-plane stress").
  bool out_of_plane_stress = true;
  SourceRef where;
};

// ---------------------------------------------------------------- [heat], [seepage]
/// How a heat or seepage update advances its field (docs/HEAT.md, docs/SEEPAGE.md):
///   explicit: forward Euler, dt <= dx^2 / (4 D) (refused above; D = a or D_h);
///   implicit: backward Euler, any dt (preconditioned CG, or the table's solver);
///   steady:   the steady state of the stage's conditions (heat: at every update; seepage:
///             at the stage's first update, and again on damage with resolve = "on_damage").
enum class DiffusionMethod { explicit_euler, implicit_euler, steady };
// LinkMean (kernels/link_mean.hpp): the link conductivity, the arithmetic mean of the two
// particles' (the paper) or the harmonic mean (series conduction, for material contrasts).

/// The linear solver of the implicit and steady methods (engine/sim/diffusion_solve.hpp):
///   cg:        conjugate gradients to `tolerance` with the two-level preconditioner (Jacobi
///              plus a coarse correction on cells of 4 x 4 spacings);
///   cg_jacobi: conjugate gradients with the Jacobi preconditioner alone (least memory);
///   direct:    a sparse LDL^T factorisation, kept and reused while the matrix is unchanged
///              (fast for many solves with one matrix: fixed dt and conductivities).
enum class DiffusionSolver { cg, cg_jacobi, direct };

/// The keys [heat] and [seepage] share (engine/sim/diffusion_driver.hpp runs them).
struct DiffusionOptions {
  DiffusionMethod method = DiffusionMethod::explicit_euler;
  LinkMean link_mean = LinkMean::arithmetic;
  std::optional<double> dt;   // s advanced per update; absent: `every` x the stage's step
  std::int64_t every = 1;     // steps between updates
  double tolerance = 1e-10;   // CG: |r| <= tolerance |b|
  bool correction = false;    // scale the link factors by the gradient correction B
                              // (kernels/diffusion.hpp); off: the raw kernel gradient
  bool normalise = false;     // divide the link factors by the rows' second moments
                              // (docs/HEAT.md, "Normalised Laplacian"); off: as built
  DiffusionSolver solver = DiffusionSolver::cg;  // implicit and steady solves
  SourceRef where;
};

struct HeatOptions : DiffusionOptions {};

/// The per-particle conductivity (docs/SEEPAGE.md, "Permeability laws"):
///   constant:           kappa_s, kappa_d of the material, interpolated by damage (Eq. 1);
///   stress_temperature: Eqs. 2, 4, 6, 7 from the stress, pore pressure and temperature.
enum class PermeabilityLawKind { constant, stress_temperature };
/// When method = "steady" solves again within a stage:
///   once:      the stage's first update only;
///   on_damage: also every update at which the conductivity field (the particles' kappa or
///              the links' intact state) differs from that of the latest solve.
enum class SteadyResolve { once, on_damage };

struct SeepageOptions : DiffusionOptions {
  PermeabilityLawKind permeability_law = PermeabilityLawKind::constant;
  SteadyResolve resolve = SteadyResolve::once;
  /// split = "fixed_stress": each update predicts the strain of its pressure and temperature
  /// change at a fixed mean total stress (docs/SEEPAGE.md "Coupling"); "fixed_strain"
  /// (false, the default): the strain is the mechanics' latest.
  bool fixed_stress = false;
};

// ---------------------------------------------------------------- [initial]
struct Initial {
  std::optional<double> vertical_stress;  // Pa, compressive magnitude (e.g. 21 MPa)
  double lateral_coefficient = 1.0;       // K0 = sigma_h / sigma_v
  std::optional<std::array<double, 3>> stress;  // xx, yy, xy (Pa, tension positive)
  double pore_pressure = 0;               // Pa
  double temperature = 20;                // degC
  /// With a prestress: make the initial state a discrete equilibrium with the first
  /// mechanics stage's loads (a constant correction force where the SPH boundary
  /// deficiency would otherwise disturb it), again after each zero_displacement.
  bool balance = true;
  SourceRef where;
};

// ---------------------------------------------------------------- [[stage]]
enum class StageKind { geostatic, steady_flow, excavation, loading, transient };

/// Whether heat and seepage subcycle on the steps of a stage of this kind (`every`, the
/// stage's seepage_dt / heat_dt; docs/SEEPAGE.md, "Time mapping"): every kind but
/// steady_flow, whose steps are each one update of the step's dt, and geostatic, where
/// neither runs.
[[nodiscard]] inline bool subcycles(StageKind kind) {
  return kind != StageKind::steady_flow && kind != StageKind::geostatic;
}

struct StopRule {
  std::optional<double> residual;        // relative residual force
  std::optional<double> kinetic_energy;  // relative kinetic energy
};

struct Stage {
  std::string name;
  StageKind kind = StageKind::loading;
  std::int64_t steps = 0;              // maximum mechanical steps (0: run to `duration`)
  std::optional<double> dt;            // s; absent: the stable step times `cfl`
  std::optional<double> duration;      // simulated time (s)
  double cfl = 0.5;
  bool reduce_dt = false;              // a dt above the stable limit is reduced, not refused
  StopRule stop;
  bool zero_displacement = false;      // displacements set to zero at the end of the stage
  std::vector<std::string> excavate;   // holes excavated at the start of this stage
  std::int64_t relief_steps = 0;       // the excavated holes' support is relaxed linearly over
                                       // this many steps (0: removed at once)
  std::int64_t coupling_ramp_steps = 0;  // the change of T and p since the rock last moved
                                         // enters the stress linearly over this many steps
  std::optional<std::int64_t> output_every;  // steps between frames in this stage ([output] every)
  // The time one seepage / heat update advances in this stage (a stage the mechanics steps;
  // replaces [seepage] dt / [heat] dt there): the quasi-static time mapping, stage by stage.
  std::optional<double> seepage_dt, heat_dt;
  // damping for quasi-static stages (all off by default)
  double viscous_damping = 0;          // 1/s: f -= c m v
  double local_damping = 0;            // [0, 1): Cundall's local damping, f -= a |f| sign(v)
  bool kinetic_damping = false;        // dynamic relaxation: v = 0 at each kinetic-energy peak
  SourceRef where;
};

// ---------------------------------------------------------------- [[monitor]]
enum class MonitorKind { point, line };
/// How a monitor point takes its value: the nearest particle, or the Shepard-normalised
/// kernel average of the particles within the support radius.
enum class MonitorSampling { nearest, kernel };

struct Monitor {
  std::string name;
  MonitorKind kind = MonitorKind::point;
  Vec2 point{0, 0};                   // point
  Vec2 start{0, 0}, end{0, 0};        // line
  int points = 2;                     // samples along a line
  std::vector<std::string> quantities;  // names from monitor_quantity_names()
  std::int64_t every = 1;             // steps between samples
  MonitorSampling sampling = MonitorSampling::nearest;
  SourceRef where;
};

// ---------------------------------------------------------------- [output]
struct Output {
  std::vector<std::string> fields;    // frame fields written (names from frame_field_names())
  std::int64_t every = 100;           // steps between frames (the last step always writes)
  bool xdmf = true;
  SourceRef where;
};

// ---------------------------------------------------------------- checkpoints
// [checkpoint]: when the run writes its state to DIR/checkpoints (docs/CHECKPOINT.md). A
// resumed run may change this table; any other difference in the scene refuses the resume.
struct CheckpointOptions {
  /// Without `every_wall` a run still saves its state every 10 minutes of wall-clock time,
  /// so that a killed or preempted batch job resumes; those checkpoints go when it ends.
  static constexpr double default_every_wall = 600.0;
  std::int64_t every_steps = 0;      // steps between checkpoints (0: not by steps)
  std::optional<double> every_wall = default_every_wall;  // wall-clock s; absent: never
  bool wall_defaulted = true;        // every_wall not given: the default interval
  std::int64_t keep = 2;             // newest checkpoints kept, >= 1
  SourceRef where;
};

// ---------------------------------------------------------------- stability guards
// [guards]: the checks that stop a diverging run (docs/CHECKPOINT.md, "Stability guards").
// Every step: finite displacement, velocity, pore pressure and temperature (det F > 0 and a
// finite stress are checked by the stress node). Every `every` steps: the field bounds and,
// with mechanics, the energy balance.
struct GuardOptions {
  std::int64_t every = 100;                            // steps between the interval checks
  std::optional<std::array<double, 2>> temperature;    // allowed T (degC); absolute zero always
  std::optional<std::array<double, 2>> pore_pressure;  // allowed p (Pa)
  double energy_factor = 10;  // kinetic energy above this times the energy put in stops the run
  double energy_balance = 0.25;  // energy above the work done by more than this times the
                                // energies' scale stops the run
  SourceRef where;
};

// ---------------------------------------------------------------- the scene
struct Scene {
  std::string title;
  std::uint64_t seed = 0;
  Domain domain;
  Discretisation discretisation;
  std::vector<Material> materials;
  Physics physics;
  Coupling coupling;
  MechanicsOptions mechanics;
  std::vector<Region> regions;
  std::vector<Boundary> boundaries;
  std::vector<Flaw> flaws;
  Heterogeneity heterogeneity;
  FractureOptions fracture;
  HeatOptions heat;
  SeepageOptions seepage;
  Initial initial;
  std::vector<Stage> stages;
  std::vector<Monitor> monitors;
  Output output;
  CheckpointOptions checkpoint;
  GuardOptions guards;

  std::string source_path;              // the scene file as given
  std::string source_text;              // its text, verbatim
  std::vector<std::string> overrides;   // the --set key=value pairs, in order
  std::string resolved_text;            // the scene after overrides, as TOML
};

/// Names accepted in [output] fields and their meaning; kept in one place for the parser,
/// the writer and --help.
const std::vector<std::string>& frame_field_names();    // u v sigma p T D vw kappa active x
/// u_x u_y v_x v_y sigma_xx sigma_yy sigma_xy sigma_zz sigma_1 sigma_2 tau_max p T D: the
/// frames' component names (XDMF, /views), so that one quantity has one name everywhere.
const std::vector<std::string>& monitor_quantity_names();


}  // namespace htmsph
