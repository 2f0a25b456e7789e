#pragma once
// TLF-SPH mechanics of a scene (the paper's Sect. 2.2): the material table and prestress,
// the step's node bodies over the particle rows, and the stage's begin and end. Its parts
// each have a file of their own in this folder: the stage's constraints and loads
// (stage_conditions), excavation, the balance and relief forces (support_forces), the
// consistent free surface (surface_correction), the contact of closed cracks
// (closed_cracks), the coupling stress's work (coupling_work) and a clamp held at the wall
// (wall_ghosts).
//
// The step graph (engine/sim/assemble.cpp) runs, in velocity Verlet order,
//   kick_drift -> deformation -> stress -> [link_failure] -> force passes -> kick
// where the force passes are force_passes(): one graph node each, in the order listed
// there, which is also the order of every force evaluation outside the graph (forces()).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/mechanics/closed_cracks.hpp"
#include "engine/sim/mechanics/coupling_ramp.hpp"
#include "engine/sim/mechanics/coupling_work.hpp"
#include "engine/sim/mechanics/stage_conditions.hpp"
#include "engine/sim/mechanics/support_forces.hpp"
#include "engine/sim/mechanics/surface_correction.hpp"
#include "engine/sim/mechanics/wall_ghosts.hpp"
#include "engine/sim/sim_state.hpp"
#include "engine/state/fields.hpp"
#include "kernels/stress.hpp"

namespace htmsph {

class StateRecord;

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

class MechanicsModel;

/// One pass of the force evaluation: a node of the step graph with its declared fields.
struct ForcePass {
  const char* name;
  std::vector<Field> reads, writes;
  void (MechanicsModel::*run)(double dt);  // dt: the step (0 outside a step)
  bool damping = false;                    // left out of an undamped evaluation
};

class MechanicsModel {
 public:
  /// Throws SceneError for a boundary condition the geometry cannot carry (a normal load on
  /// a region that has no normal) or a surface treatment the scene cannot use.
  MechanicsModel(const Scene& scene, SimState& state);

  /// Stage `s` begins: the balance (once, when pending), its excavation (with the relief of
  /// the removed rock's support), its constraints and loads, and the forces of the current
  /// state so that the first kick has them.
  void begin_stage(std::size_t s);
  /// Stage `s` ends: the coupling ramp remembers the fields the rock now stands in; with
  /// zero_displacement the stress becomes the prestress and u, v are zeroed (the paper's
  /// Sect. 3.2.1).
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
  /// The force passes a scene needs, in their order (from the scene alone, so that the
  /// graph of a scene can be drawn without building its particles).
  [[nodiscard]] static std::vector<ForcePass> force_passes(const Scene& scene);
  void link_forces(double dt);      // "momentum": internal force of the links (writes f)
  void contact(double dt);          // closed cracks; dt > 0 advances the tangential springs
  void surface_force(double dt);    // the surface-consistency force
  void external_forces(double dt);  // loads, gravity, excavation relief, balance
  void residual(double dt);         // stats().residual: the unbalanced force, undamped
  void damping(double dt);          // the stage's viscous and local damping
  void kick(double dt);        // v += dt/2 f/m; velocity constraints; kinetic damping; stats
  /// Every force pass in order (without damping when `damped` is false); `contact_dt` as
  /// for contact().
  void forces(double contact_dt, bool damped = true);

  /// Excavate the particles of region `hole:NAME` now (also called by begin_stage).
  void excavate(const std::string& hole);

  [[nodiscard]] const std::vector<ElasticConstants>& constants() const { return constants_; }
  [[nodiscard]] const std::vector<Constraint>& constraints() const {
    return conditions_.constraints();
  }
  /// The coupling stress b = alpha (p - p0) + 3 K beta (T - T0) per particle (Pa) that the
  /// latest stress evaluation used; empty when no pore pressure or temperature acts on it.
  [[nodiscard]] const std::vector<double>& coupling_stress() const {
    return coupling_work_.coupling_stress();
  }
  /// The pore pressure the latest stress evaluation read (the stage's coupling ramp's while
  /// it acts, else the state's): the failure criteria's effective stress takes the same.
  [[nodiscard]] std::span<const double> pore_pressure_read() const {
    return ramp_.p(state_.particles, stats_.steps);
  }

  /// Checkpoints (docs/CHECKPOINT.md): every member that a step or a stage changes, its
  /// parts' included. A new such member is saved and loaded here too
  /// (tests/test_checkpoint.cpp resumes runs and compares them bit for bit).
  void save(StateRecord& out) const;
  void load(const StateRecord& in);

 private:
  /// Constraints and loads of stage `s` (opened_walls_only: StageConditions::set).
  void set_conditions(std::size_t s, bool opened_walls_only = false);
  /// F, stress and the forces of the current state.
  void evaluate(bool damped);
  /// The balance force: minus the residual of the current state under stage `s`'s loads.
  void compute_balance(std::size_t s);
  /// The excavation of stage `s` with its relief.
  void excavate_with_relief(std::size_t s);
  /// The power of the external forces and the prescribed velocities' reactions (W) at the
  /// current velocities with the latest forces.
  [[nodiscard]] double external_power() const;
  [[nodiscard]] QuadraticView quadratic_view() const;
  /// v += dt/2 f/m, then the velocity constraints (both halves of velocity Verlet).
  void half_kick(double dt);

  const Scene& scene_;
  SimState& state_;
  std::vector<ElasticConstants> constants_;  // per material
  std::vector<double> area_;                 // V / thickness (m^2)
  std::vector<double> density_;              // m / V per particle (kg/m^3)
  StrainKind strain_ = StrainKind::euler_almansi;
  double h_ = 0;                             // smoothing length (m)
  std::vector<double> qxx_, qxy_, qyx_, qyy_;  // P B per particle, for the momentum kernel
  std::vector<double> packed_;           // the momentum kernel's records (pack_momentum)
  std::vector<double> gradient_packed_;  // the F kernel's records (pack_vector_gradient)
  std::vector<ForcePass> passes_;

  StageConditions conditions_;
  WallGhosts ghosts_;                // a clamp held at the wall: the held rows' mirror images
  std::vector<std::uint8_t> free_;   // 1: counts in the residual
  std::vector<std::string> opened_;  // holes excavated so far
  BalanceForce balance_;
  ExcavationRelief relief_;
  SurfaceCorrection surface_;
  ClosedCrackContact contact_;
  CouplingWork coupling_work_;
  CouplingRamp ramp_;

  std::size_t stage_ = 0;
  MechanicsStats stats_;
  double previous_kinetic_ = 0;
  bool rising_ = false;
};

}  // namespace htmsph
