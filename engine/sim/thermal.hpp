#pragma once
// Heat of a scene (the paper's Eq. 16, second line): rho c dT/dt = div(lambda grad T) -
// rho_w c_w v_w . grad T + the thermoelastic source, conduction on the links by the shared
// diffusion driver (engine/sim/diffusion_driver.hpp) with the [heat] method. What is heat's
// own lives here: the mixture properties, the damage-dependent conductivity, the
// thermoelastic source and the upwind advection by the pore water (kernels/advection.hpp),
// and the `heat` node of the step graph (engine/sim/assemble.cpp). docs/HEAT.md holds the
// equations, signs and choices.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/diffusion_driver.hpp"
#include "engine/sim/sim_state.hpp"

namespace htmsph {

class StateRecord;

/// Mixture heat properties of a material (PAPER-NOTES, mixture properties): with porosity
/// n, rho_f = n rho_w + (1-n) rho_s, c_f = n c_w + (1-n) c_s and lambda_f = n lambda_w +
/// (1-n) lambda_s (volume fractions, as the paper); rho c = rho_f c_f. A given
/// thermal_diffusivity a wins: lambda = a rho c (rho c as above when density and
/// specific_heat are given, else 1 J/(m^3 K): then a heat flux is read in K m/s).
/// Water defaults: 1000 kg/m^3, 4186 J/(kg K), 0.6 W/(m K).
struct HeatMixture {
  double rho_c = 0;         // J/(m^3 K)
  double conductivity = 0;  // W/(m K)
  [[nodiscard]] double diffusivity() const { return rho_c > 0 ? conductivity / rho_c : 0.0; }
};
HeatMixture heat_mixture(const Material& m);

/// Figures of the heat updates: the driver's (updates, CG iterations, residual) and heat's.
struct HeatStats : DiffusionStats {
  std::int64_t total_substeps = 0;    // advection substeps over the run
  // coupling terms (kernels/coupling_sources.hpp, kernels/advection.hpp), over the run, J
  // into the rock:
  double thermoelastic_heat = 0;  // the thermoelastic source
  double advected_heat = 0;       // the upwind advection (not conservative: an inflow)
  // the advection of the latest update, explicit in the staggered loop:
  std::int64_t advection_substeps = 0;  // substeps that kept its Courant number <= 1
  double advection_courant = 0;         // heat dt / the advection's stable step (max over rows)
};

class ThermalModel {
 public:
  /// Throws SceneError for a heat flux on a region without a length (not an outer side or
  /// a hole wall).
  ThermalModel(const Scene& scene, SimState& state);

  /// Stage `s` begins: its fixed temperatures (set now) and heat fluxes.
  void begin_stage(std::size_t s);
  /// The fixed temperatures of stage `s`, the current one, on their particles (again), where
  /// heat runs in `s`: begin_stage does it, and Simulation::hold_fixed_values before a step.
  void hold_fixed(std::size_t s);
  /// eps_kk now, as the next update's previous value (Particles::heat_ekk): at the start
  /// and after a zero_displacement (F reset without a strain rate).
  void remember_coupling_state();
  /// Whether heat runs in stage `s` (every kind but geostatic).
  [[nodiscard]] bool runs_in(std::size_t s) const;

  /// The `heat` node: advance T by `dt` (the update's time, engine/sim/assemble.cpp) with
  /// the method of [heat], the advection by the water over `water_dt`, the seepage's time
  /// over the same steps (docs/HEAT.md, "Advection and the time mapping"). Throws RunError
  /// when CG does not converge.
  void update(double dt, double water_dt);
  /// Advance by exactly `dt` (s) with the method of [heat]; the advection over `water_dt`
  /// (the one-argument form: over dt).
  void advance(double dt);
  void advance(double dt, double water_dt);

  /// sum of rho c V T over the particles that take part (J, relative to 0 degC).
  [[nodiscard]] double heat_content() const;
  [[nodiscard]] const HeatStats& stats() const { return stats_; }
  [[nodiscard]] const std::vector<double>& capacity() const { return diffusion_.capacity(); }  // J/K
  [[nodiscard]] const std::vector<double>& conductivity() const {  // W/(m K)
    return diffusion_.conductivity();
  }
  [[nodiscard]] const std::vector<std::uint8_t>& fixed() const { return diffusion_.fixed(); }
  /// The link Laplacian the updates use (its factors normalised with [heat] normalise).
  [[nodiscard]] DiffusionOperator diffusion_operator() const { return diffusion_.op(); }
  /// Study hook (Simulation::scale_capacities): divide every rho c V by `factor` (> 0).
  void scale_capacity(double factor);

  /// Checkpoints (docs/CHECKPOINT.md): every member that a step or a stage changes. A new
  /// such member is saved and loaded here too (tests/test_checkpoint.cpp resumes runs and
  /// compares them bit for bit with uninterrupted ones).
  void save(StateRecord& out) const;
  void load(const StateRecord& in);

 private:
  /// The coupling coefficients per particle (engine/sim/active_coupling.hpp: which terms act).
  void init_coupling();
  /// Advect T by the Darcy velocity over dt, explicit upwind, in substeps of Courant
  /// number <= 1 (a maximum principle); before the conduction (Lie splitting).
  void advect(double dt);
  /// The substeps of advect over dt from the operator's diagonal (0: nothing moves); throws
  /// RunError past 1e5. Sets stats_.advection_courant.
  std::int64_t advection_substeps(double dt);
  /// A row the advection changes: free, with a heat capacity.
  [[nodiscard]] bool advected_row(std::size_t i) const;
  /// The right-hand side of an update of dt: the heat fluxes plus the thermoelastic source
  /// from the strain increment since the previous heat update (explicit, implicit).
  const std::vector<double>& update_source(double dt);
  /// With fracture on: lambda_i from the damage D_i (Eqs. 8-9), before each heat update.
  void refresh_conductivity();

  const Scene& scene_;
  SimState& state_;
  DiffusionDriver diffusion_;  // T over the links: capacity rho c V (J/K), lambda (W/(m K))
  std::vector<double> intact_conductivity_;   // W/(m K), lambda_s: the mixture value
  std::vector<double> damaged_conductivity_;  // W/(m K), lambda_d (Eq. 8; 0 by default, Eq. 9)
  std::vector<double> damage_c1_, damage_c2_;  // per material, Eq. 1 limits
  HeatStats stats_;
  // coupling (kernels/coupling_sources.hpp, kernels/advection.hpp)
  std::vector<double> coupling_e_;     // -(1-n) Theta0 3 K beta_s V_i (J), thermoelastic
  std::vector<double> water_capacity_; // rho_w c_w V_i (J/K), advection (empty: off)
  std::vector<double> strain_;         // e_i = det F - 1 now (-)
  std::vector<double> coupling_rate_;  // W
  std::vector<double> update_source_;  // the heat fluxes + thermoelastic (W)
  std::vector<double> adv_rate_, adv_diag_;  // W, W/K (diag: -rho_w c_w V_i sum_up b_ij)
  std::vector<double> adv_offdiag_;           // W/K per link (kernels/advection.hpp)
};

}  // namespace htmsph
