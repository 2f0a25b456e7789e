#pragma once
// Seepage in intact and damaged rock (the paper's Eqs. 1, 38-40), in head form:
//   S dH/dt = div(kappa grad H),  S = n alpha_w rho_w g (1/m),
//   H = p / (rho_w g) + z  (z the elevation, -g.X/|g|, with gravity on; else H = p/(rho_w g)),
// on the links by the diffusion driver shared with heat (engine/sim/diffusion_driver.hpp:
// the link Laplacian of kernels/diffusion.hpp, broken links carrying the damage-domain
// conductivity, the [seepage] method and solver). What is seepage's own lives here: the
// material constants and permeability laws, the pressure-head conversion, the Darcy velocity,
// the coupling sources (strain storage, thermal pressure, the fixed-stress split) and
// thermo-osmosis. The `seepage` node of the step graph (engine/sim/assemble.cpp) calls
// update(). docs/SEEPAGE.md holds the equations.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/diffusion_driver.hpp"
#include "engine/sim/sim_state.hpp"
#include "kernels/rock_laws.hpp"

namespace htmsph {

class StateRecord;

/// Per-material seepage constants.
struct SeepageMaterial {
  double rho_w = 1000;      // kg/m^3
  double g = 9.80665;       // m/s^2, |gravity| (standard g with gravity off)
  double storage = 0;       // S = n alpha_w rho_w g (1/m)
  double kappa_s = 0;       // storage-domain conductivity (m/s)
  double kappa_d = 0;       // damage-domain conductivity (m/s)
  double c1 = 0.5, c2 = 0.5;  // damage_lower, damage_upper
  /// With [seepage] permeability_law = "stress_temperature": Eqs. 2, 4, 6, 7 per particle
  /// (kappa_s, kappa_d above are then its values at the reference temperature and zero
  /// effective stress).
  bool stress_temperature = false;
  rock::PermeabilityLaw law;
  /// kappa of a particle with damage D (Eq. 1): (1 - chi) kappa_s + chi kappa_d.
  [[nodiscard]] double conductivity(double D) const;
};
SeepageMaterial seepage_material(const Material& m, const Physics& physics);

/// 1/M of the pore-pressure equation (1/Pa): n alpha_w + (alpha - n) / K_s, the water's
/// compressibility in the pores and the grains' (K_s = grain_bulk_modulus; absent: rigid
/// grains, the second term 0). docs/SEEPAGE.md.
double storage_coefficient(const Material& m);
/// The same with the [seepage] options: with permeability_law = "stress_temperature" also
/// the law of Eqs. 2, 4, 6, 7 (kernels/rock_laws.hpp) from the material's keys.
SeepageMaterial seepage_material(const Material& m, const Physics& physics,
                                 const SeepageOptions& options);

/// chi of Eq. 1: 0 below c1, 1 from c2, linear between (a step at c1 when c1 = c2).
double damage_fraction(double D, double c1, double c2);

/// Figures of the seepage updates that solved or stepped: the driver's and seepage's.
struct SeepageStats : DiffusionStats {
  /// Water the coupling terms added over the run (m^3 of water, as sum S V H counts it):
  /// sum over the updates of dt sum_i q_i over the free rows (kernels/coupling_sources.hpp).
  double coupling_volume = 0;
};

class SeepageModel {
 public:
  /// Throws SceneError for a water flux on a region without a length.
  SeepageModel(const Scene& scene, SimState& state);

  /// Stage `s` begins (after its excavation): its fixed pressures/heads (set now) and fluxes.
  void begin_stage(std::size_t s);
  /// The fixed pore pressures of stage `s`, the current one, on their particles (again), where
  /// seepage runs in `s`: begin_stage does it, and Simulation::hold_fixed_values before a step.
  void hold_fixed(std::size_t s);
  /// After a zero_displacement (F reset without a strain rate): the coupling increments
  /// start again from eps_kk and T now, with no fixed-stress prediction pending.
  void restart_coupling_history();
  /// Whether seepage runs in stage `s` (every kind but geostatic).
  [[nodiscard]] bool runs_in(std::size_t s) const;

  /// The `seepage` node: advance by `dt`, the update's time (the step graph's time mapping,
  /// engine/sim/assemble.cpp). With method =
  /// "steady" the stage's first update solves, later ones only with resolve = "on_damage"
  /// and a conductivity field changed since the latest solve. `mechanics_runs`: the
  /// mechanics steps in this stage (before this node). Throws RunError when CG fails.
  void update(double dt, bool mechanics_runs = false);
  /// A stage that moves the rock ends: if the mechanics stepped after this model's latest
  /// update (a stage without seepage, or seepage every few steps), the fixed-stress split's
  /// predictions meet the mechanics' strain at the next update.
  void end_moving_stage();
  /// Advance by exactly `dt` (s) with the method of [seepage] (steady: always solves).
  void advance(double dt);

  /// sum of S V H over the particles that take part (m^3 of water, relative to H = 0).
  [[nodiscard]] double water_content() const;
  /// The head of particle i from its pore pressure.
  [[nodiscard]] double head(std::size_t i) const;
  [[nodiscard]] const SeepageStats& stats() const { return stats_; }
  [[nodiscard]] const std::vector<std::uint8_t>& fixed() const { return diffusion_.fixed(); }
  /// Study hook (Simulation::scale_capacities): divide every S V by `factor` (> 0).
  void scale_capacity(double factor);

  /// Checkpoints (docs/CHECKPOINT.md): every member that a step or a stage changes. A new
  /// such member is saved and loaded here too (tests/test_checkpoint.cpp resumes runs and
  /// compares them bit for bit with uninterrupted ones).
  void save(StateRecord& out) const;
  void load(const StateRecord& in);

 private:
  /// The head of a fixed pressure or head condition at a particle (DiffusionDriver's value).
  [[nodiscard]] std::function<double(std::size_t, const Boundary&)> fixed_head_of() const;
  void refresh_conductivity();
  /// Whether the conductivity field (kappa, kappa_d per particle, the links' intact state)
  /// differs from the one of the latest steady solve (resolve = "on_damage").
  [[nodiscard]] bool conductivity_changed() const;
  void remember_solved_conductivity();
  void darcy_velocity();
  /// Rows [begin, end): add the flux of the broken links (kappa_d) to v_w.
  void channel_velocity(std::size_t begin, std::size_t end);
  /// The coupling coefficients per particle (engine/sim/active_coupling.hpp: which terms act).
  void init_coupling();
  /// The right-hand-side rates of an update of `dt`: the water fluxes, the thermo-osmotic
  /// flux (every method) and, for the explicit and implicit methods, the coupling terms'
  /// increments over dt (Eqs. 16-17).
  const std::vector<double>& update_source(double dt);
  /// eps_kk and T now, as the next update's previous values (Particles::seep_ekk, seep_T).
  void remember_coupling_state();
  /// Fixed-stress split, before an update's sources: the pending prediction meets the
  /// mechanics' strain if it moved, and the update's temperature change is taken.
  void begin_split_update();
  /// The strain of the latest update's pressure and temperature change predicted by the
  /// fixed-stress split, added to pending_ (counted already).
  void add_predicted_strain();

  const Scene& scene_;
  SimState& state_;
  // H over the links: capacity S V (m^2), conductivity kappa (m/s, damage-interpolated),
  // broken links kappa_d (m/s, damage domain), fixed heads (m), water fluxes (m^3/s)
  DiffusionDriver diffusion_;
  std::vector<SeepageMaterial> mat_;
  std::vector<double> elevation_;     // z (m)
  std::vector<double> H_;             // the head of the update (m)
  std::vector<double> grad_tx_, grad_ty_;  // grad T for the thermal-osmosis term
  bool solved_this_stage_ = false;
  std::vector<double> solved_kappa_, solved_kappa_d_;  // at the latest steady solve (m/s)
  std::vector<std::uint8_t> solved_intact_;            // f_k at the latest steady solve
  SeepageStats stats_;
  // coupling (kernels/coupling_sources.hpp): q_i = [a_i (T_i - T'_i) + b_i (e_i - e'_i)] / dt
  std::vector<double> coupling_T_;     // a_i = beta_z V_i (m^3/K), thermal pressure term
  // split = "fixed_stress": the strain per unit pressure (1/Pa) and temperature (1/K) change
  // at a fixed mean total stress; empty without it. p_before_: p at the update's start;
  // dT_: the update's temperature change; pending_: the strain predicted since the mechanics
  // last moved (-), moved_: it moved since the previous update.
  std::vector<double> predict_p_, predict_T_, p_before_, dT_, pending_;
  bool moved_ = false;
  std::int64_t last_update_step_ = -1;  // state step of the latest update call
  std::vector<double> coupling_e_;     // b_i = -alpha V_i (m^3), strain storage term
  std::vector<double> strain_;         // e_i = det F - 1 now (-)
  std::vector<double> coupling_rate_;  // q_i (m^3/s)
  std::vector<double> update_source_;  // the water fluxes + q + s_Theta (m^3/s)
  // thermo-osmosis (Eqs. 11, 38): water driven by the temperature gradient, D_Theta grad T
  std::vector<double> soret_;          // D_Theta per particle (m^2/(s K)); empty: none
  std::vector<double> soret_flux_;     // s_Theta,i = V_i div(D_Theta grad T)_i (m^3/s)
  /// s_Theta from the current temperatures (soret_ non-empty).
  void soret_source();
};

}  // namespace htmsph
