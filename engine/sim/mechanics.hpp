#pragma once
// TLF-SPH mechanics of a scene (the paper's Sect. 2.2): the material table, the prestress,
// the boundary conditions and loads of each stage, excavation, damping and stop rules, and
// the step's mechanics kernels (kernels/) run over the particle rows. The step graph
// (engine/sim/assemble.cpp) calls the node functions in the order of velocity Verlet:
//   kick_drift -> deformation -> stress -> forces -> kick
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/sim_state.hpp"
#include "kernels/gradient_correction.hpp"
#include "kernels/stress.hpp"

namespace htmsph {

class StateRecord;

/// A kinematic constraint on one particle: the component of u (or v) along n is held.
struct Constraint {
  std::uint32_t particle = 0;
  double nx = 0, ny = 0;   // unit direction
  double value = 0;        // m (displacement) or m/s (velocity)
  bool velocity = false;   // prescribed velocity (u advances with it) instead of displacement
};

/// Convergence figures of the running stage.
struct MechanicsStats {
  double kinetic_energy = 0;  // J, after the step
  double peak_kinetic = 0;    // J, the stage's largest
  double last_peak = 0;       // J, the latest peak (kinetic damping resets there)
  std::int64_t peaks = 0;     // kinetic-energy peaks seen in the stage
  double residual = 0;        // |f_unbalanced| / |f_internal scale|
  std::int64_t steps = 0;     // steps taken in the stage
  double work = 0;            // J, done on the rock in the stage by the loads, gravity, the
                              // balance and relief forces and the prescribed velocities
  double coupling_work = 0;   // J, done on the strain in the stage by the changes of the
                              // coupling stress b: -sum V tr E db, as the stress takes them
};

class MechanicsModel {
 public:
  /// Throws SceneError for a boundary condition the geometry cannot carry (a normal load on
  /// a region that has no normal).
  MechanicsModel(const Scene& scene, SimState& state);

  /// Stage `s` begins: excavate its holes, set its constraints and loads, compute the
  /// forces of the current state so that the first kick has them.
  void begin_stage(std::size_t s);
  /// Stage `s` ends: with zero_displacement the stress becomes the prestress and u, v
  /// are zeroed (the paper's Sect. 3.2.1).
  void end_stage(std::size_t s);
  /// Whether stage `s` moves the rock (every kind but steady_flow).
  [[nodiscard]] bool runs_in(std::size_t s) const;
  /// The running stage's stop rule is met.
  [[nodiscard]] bool converged() const;
  [[nodiscard]] const MechanicsStats& stats() const { return stats_; }

  // ---- the step's nodes
  void kick_drift(double dt);  // v += dt/2 f/m; u += dt v; displacement constraints
                               // (and the work the external forces do over the drift)
  void deformation();          // F from u
  void stress(std::int64_t step);  // sigma, P; throws RunError naming a bad particle
  /// Internal + contact + loads + damping; contact_dt > 0 advances the closed cracks'
  /// tangential springs by that step (once per step), 0 evaluates the current state.
  void forces(double contact_dt);
  void kick(double dt);        // v += dt/2 f/m; velocity constraints; kinetic damping; stats

  /// Excavate the particles of region `hole:NAME` now (also called by begin_stage).
  void excavate(const std::string& hole);

  [[nodiscard]] const std::vector<ElasticConstants>& constants() const { return constants_; }
  [[nodiscard]] const std::vector<Constraint>& constraints() const { return constraints_; }
  /// The coupling stress b = alpha (p - p0) + 3 K beta (T - T0) per particle (Pa) that the
  /// latest stress evaluation used; empty when no pore pressure or temperature acts on it.
  [[nodiscard]] const std::vector<double>& coupling_stress() const { return b_used_; }

  /// Checkpoints (docs/CHECKPOINT.md): every member that a step or a stage changes. A new
  /// such member is saved and loaded here too (tests/test_checkpoint.cpp resumes runs and
  /// compares them bit for bit with uninterrupted ones).
  void save(StateRecord& out) const;
  void load(const StateRecord& in);

 private:
  /// Constraints and loads of stage `s`; with `opened_walls_only` loads on the walls of
  /// holes not yet excavated are left out (for the balance).
  void set_stage_conditions(std::size_t s, bool opened_walls_only = false);
  /// The balance force: minus the residual of the current state under stage `s`'s loads.
  void compute_balance(std::size_t s);
  /// Internal force, contact, loads, gravity and balance, without damping (contact_dt: forces).
  void undamped_forces(double contact_dt);
  void apply_displacement_constraints(double dt);
  void apply_velocity_constraints();
  /// [mechanics] surface = "consistent": the quadratic correction of `rows` (all when
  /// empty) over their intact links, then the rows the momentum kernel treats as surface rows.
  void correct_surface(std::span<const std::uint32_t> rows);
  [[nodiscard]] QuadraticView quadratic_view() const;
  /// surface = "consistent": c_i of the rows near the open surfaces (kernels/momentum.hpp).
  void surface_consistency();

  const Scene& scene_;
  SimState& state_;
  std::vector<ElasticConstants> constants_;  // per material
  std::vector<double> area_;                 // V / thickness (m^2)
  std::vector<double> tan_phi_;              // per material, crack friction (contact)
  // (s_x, s_y) per link: the tangential springs of the closed cracks (m; empty without
  // contact or with [fracture] contact_shear_stiffness = 0; kernels/contact.hpp)
  std::vector<double> slip_;
  std::vector<double> density_;              // m / V per particle (kg/m^3)
  std::vector<double> qxx_, qxy_, qyx_, qyy_;  // P B per particle, for the momentum kernel
  std::vector<double> packed_;  // the momentum kernel's neighbour records (pack_momentum)
  std::vector<double> gradient_packed_;  // the F kernel's records (pack_vector_gradient)
  // surface = "consistent" (empty when off): the quadratic correction per particle (see
  // kernels/gradient_correction.hpp) and the surface-consistency force (kernels/momentum.hpp)
  bool quadratic_ = false;
  std::vector<std::uint8_t> quad_on_;          // 1: the row has A_i, C_i
  std::vector<std::uint8_t> surface_rows_;     // 1: the row or a neighbour has them
  std::vector<double> qaxx_, qaxy_, qayx_, qayy_;
  std::vector<double> qcx0_, qcx1_, qcx2_, qcy0_, qcy1_, qcy2_;
  std::vector<double> rx0_, rx1_, rx2_, ry0_, ry1_, ry2_;  // P C (Pa)
  bool consistent_ = false;                    // the surface-consistency force
  std::vector<std::uint32_t> cons_rows_;       // rows with c_i != 0
  std::vector<double> cons_cx_, cons_cy_;      // c_i per listed row (m^2)
  StrainKind strain_ = StrainKind::euler_almansi;
  double h_ = 0;                             // smoothing length (m)
  /// The power of the external forces and the prescribed velocities' reactions (W) at the
  /// current velocities with the latest forces.
  [[nodiscard]] double external_power() const;
  std::vector<Constraint> constraints_;
  std::vector<std::uint32_t> load_particle_;  // external loads of the stage
  std::vector<double> load_x_, load_y_;       // N
  std::vector<std::uint8_t> free_;            // 1: counts in the residual
  std::vector<double> balance_x_, balance_y_; // N, constant (empty: no balance)
  // Damage of each particle when the balance was computed (empty without fracture): a
  // particle whose damage has changed since (it lost a link) no longer has the
  // neighbourhood its balance force balanced, and the force is dropped (docs/MECHANICS.md).
  std::vector<double> balance_D_;
  bool balance_pending_ = false;
  std::vector<std::string> opened_;           // holes excavated so far
  std::vector<double> relief_x_, relief_y_;   // N: the removed rock's support, relaxed
  std::int64_t relief_steps_ = 0;             // over this many steps of the stage
  double relief_w_ = 0;                       // the relief weight of the latest forces
  std::vector<double> b_used_;                // N: b of the latest stress (coupled only)
  std::vector<double> trE_used_;              // N: tr E (Green-Lagrange) of it
  /// After a stress evaluation: the work of the change of b since the one before (at the
  /// new F) into stats_.coupling_work, and b_used_ to this one's.
  void account_coupling();
  std::size_t stage_ = 0;
  MechanicsStats stats_;
  double previous_kinetic_ = 0;
  bool rising_ = false;
};

}  // namespace htmsph
