#pragma once
// What heat and seepage share: a field phi (T in degC, the head H in m) diffusing over the
// links by the link Laplacian of kernels/diffusion.hpp,
//   C_i dphi_i/dt = V_i (L phi)_i + s_i,
// with the model's per-particle capacity C and conductivity (and, for seepage, the
// conductivity of broken links), the fixed values and fluxes of each stage, and the update by
// the method of [heat] / [seepage]: explicit (forward Euler), implicit (backward Euler) or
// steady, the last two solved by engine/sim/diffusion_solve.hpp as the table's solver asks.
// ThermalModel and SeepageModel (engine/sim/thermal.hpp, seepage.hpp) own one each and keep
// what differs: the material properties, the conversion of their conditions to phi, the
// coupling terms, the advection and the permeability laws.
#include <cstddef>
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/boundary.hpp"
#include "engine/sim/diffusion_solve.hpp"
#include "engine/sim/parallel.hpp"
#include "engine/sim/sim_state.hpp"
#include "engine/sim/spans.hpp"
#include "engine/sim/wall_mirror.hpp"
#include "kernels/coupling_sources.hpp"
#include "kernels/diffusion.hpp"

namespace htmsph {

class StateRecord;

/// Figures of a model's updates (HeatStats and SeepageStats add their own).
struct DiffusionStats {
  std::int64_t updates = 0;     // updates in the run
  std::int64_t iterations = 0;  // CG iterations of the latest implicit/steady solve
  double residual = 0;          // its final |r| / |b|
  std::int64_t total_iterations = 0;  // CG iterations over the run
  double time = 0;  // the field's own clock: the sum of its updates' dt (s)
};

/// What a field calls its conditions, for the stages and the messages.
struct DiffusionField {
  std::string name;                // "heat", "seepage": "the implicit heat solve ..."
  std::vector<BcField> fixed;      // the conditions that fix phi
  BcField flux;                    // the flux condition (per unit area, outward positive)
  std::string flux_key;            // its key, "heat_flux" (add_boundary_flux's message)
  std::string fixed_keys;          // "temperature", "pore_pressure or head" (the same)
  std::string steady_hint;         // what a steady solve that failed needs
};

/// The checkpoint keys of the shared state (kept as the models first wrote them).
struct DiffusionKeys {
  const char* fixed_value;                 // "fixed_value", "fixed_head"
  const char* conductivity;                // "conductivity", "kappa"
  const char* broken_conductivity = "";    // "kappa_d"; "": none
};

class DiffusionDriver {
 public:
  /// The solver's scratch, the areas and the link factors of `options`; capacity and
  /// conductivity sized for the model to fill. `broken`: broken links carry
  /// broken_conductivity() (seepage) rather than nothing (heat).
  DiffusionDriver(const Scene& scene, const DiffusionOptions& options, SimState& state,
                  DiffusionField field, bool broken = false);

  /// Whether the field runs in stage `s` (every kind but geostatic).
  [[nodiscard]] bool runs_in(std::size_t s) const;

  /// The fixed rows and values and the fluxes of stage `s`; `value(i, b)` is phi of the
  /// fixed condition `b` at particle i. Throws SceneError for a flux on a region without a
  /// length.
  template <class Value>
  void set_stage_conditions(std::size_t s, Value value);
  /// Check every stage's conditions (a bad one fails at load), then none set.
  template <class Value>
  void check_stages(Value value);

  /// One update of phi over `dt` by the method: explicit (phi and the step's result swap),
  /// implicit or steady (solved in place; `source` the right-hand side's rates). Throws
  /// RunError when the solve does not converge.
  void advance(std::vector<double>& phi, std::span<const double> source, double dt,
               DiffusionStats& stats);

  /// The right-hand side of an update of `dt`: out_i = source_i + rate_i + extra_i, rate the
  /// increment sources of `in` (kernels/coupling_sources.hpp) on the free rows and 0 on the
  /// others (everywhere when `rates` is false); with `strain` non-empty the volumetric strain
  /// of F is written there first (in.y reads it); `extra` empty: 0. Returns dt sum_i rate_i.
  double update_source(const IncrementSource& in, std::span<double> strain, bool rates,
                       std::span<const double> extra, double dt, std::vector<double>& rate,
                       std::vector<double>& out) const;

  /// The link Laplacian with the model's conductivity; `conductivity` given: that one, with
  /// no broken-link conductivity (thermo-osmosis).
  [[nodiscard]] DiffusionOperator op() const;
  [[nodiscard]] DiffusionOperator op(std::span<const double> conductivity) const;

  /// sum of C_i value(i) over the particles that take part.
  template <class Value>
  [[nodiscard]] double content(Value value) const;
  /// A row that is neither fixed nor excavated.
  [[nodiscard]] bool free_row(std::size_t i) const {
    const Particles& P = state_.particles;
    return fixed_[i] == 0 && (P.active.empty() || P.active[i] != 0);
  }

  std::vector<double>& capacity() { return capacity_; }            // C V (J/K, m^2)
  std::vector<double>& conductivity() { return conductivity_; }    // per particle
  std::vector<double>& broken_conductivity() { return broken_; }   // empty: none
  [[nodiscard]] const std::vector<double>& capacity() const { return capacity_; }
  [[nodiscard]] const std::vector<double>& conductivity() const { return conductivity_; }
  [[nodiscard]] const std::vector<double>& broken_conductivity() const { return broken_; }
  [[nodiscard]] const std::vector<std::uint8_t>& fixed() const { return fixed_; }
  [[nodiscard]] const std::vector<double>& fixed_value() const { return fixed_value_; }
  [[nodiscard]] const std::vector<double>& source() const { return source_; }  // the fluxes
  [[nodiscard]] const std::vector<double>& area() const { return area_; }      // V / t (m^2)
  [[nodiscard]] const std::vector<double>& radial() const { return radial_; }  // c_k (1/m^4)
  /// Neighbour records for a SIMD pass (4 doubles a particle, aligned), reused.
  std::span<double> records() { return aligned_records(records_, 4 * state_.particles.n); }
  /// Study hook: divide every capacity by `factor` (> 0).
  void scale_capacity(double factor);

  /// The shared state into / from a model's checkpoint section under `keys`.
  void save(StateRecord& out, const DiffusionKeys& keys) const;
  void load(const StateRecord& in, const DiffusionKeys& keys);

 private:
  void solve(std::vector<double>& phi, std::span<const double> source, double dt, bool steady,
             DiffusionStats& stats);
  void clear_conditions();
  void clear_conditions_of_walls();
  /// The particles of `b`'s region that take part.
  [[nodiscard]] std::vector<std::uint32_t> members(const Boundary& b) const;
  [[nodiscard]] bool fixes(BcField f) const;
  /// The mirror of the hole's wall or the rectangle's side b names (at = "wall"), built on
  /// first use; its index joins wall_holes_.
  std::size_t hold_at_wall(const Boundary& b);
  /// The region of mirror `index`: "wall:HOLE" for the holes in scene order, then "left",
  /// "right", "bottom", "top".
  [[nodiscard]] std::string wall_region(std::size_t index) const;
  /// phi_w of boundary b at particle i (set_stage_conditions's value).
  using ValueAt = std::function<double(std::uint32_t, const Boundary&)>;
  /// The corners of two sides held or insulated at the wall this stage (side_kind per side
  /// left, right, bottom, top: 0 none, 1 held, 2 insulated; side_held: the held ones'
  /// boundaries): their double images.
  void hold_corners(const std::array<std::uint8_t, 4>& side_kind,
                    const std::array<const Boundary*, 4>& side_held, const ValueAt& value);
  /// With [heat] / [seepage] normalise: each row's second moment n_i = sum_j A_j c_ij
  /// r_ij^2 / 4 over the links to particles that take part, plus the ghosts of this stage's
  /// held walls, and the operator's link factors c_ij / sqrt(n_i n_j); else nothing.
  void normalise_links();
  /// After the walls held at the wall change (a stage's start, a load): the rows near them
  /// (wall_rows_) and the normalised factors.
  void walls_changed();
  /// 0-3 for "left", "right", "bottom", "top" (the mirrors' order of the sides); -1 else.
  [[nodiscard]] static int side_index(const std::string& region);
  /// The walls' matrix terms into wall_diag_, wall_off_ and the right-hand side's into
  /// wall_b_ for the field phi (its fixed values); false when no wall holds a value.
  bool wall_terms(const DiffusionOperator& o, std::span<const double> phi);

  const Scene& scene_;
  const DiffusionOptions& options_;
  SimState& state_;
  DiffusionField field_;
  std::vector<double> area_;          // V / thickness (m^2)
  std::vector<double> radial_;        // per link 2 (-W') / r (1/m^4)
  std::vector<double> norm_;          // normalise: n_i per particle; else empty
  std::vector<double> normalised_;    // normalise: radial_ / sqrt(n_i n_j) per link
  std::vector<double> capacity_;      // C V
  std::vector<double> conductivity_;  // per particle, the current value
  std::vector<double> broken_;        // per particle, what a broken link carries; empty: none
  std::vector<std::uint8_t> fixed_;   // 1: fixed value this stage
  std::vector<double> fixed_value_;   // phi of the fixed rows
  std::vector<double> source_;        // the stage's fluxes into the particle
  std::vector<double> next_, diag_;   // scratch
  std::vector<double> records_;       // the explicit step's neighbour records
  DiffusionScratch scratch_;          // the solver's
  // Values held at walls (at = "wall"): phi_w per wall and row of its mirror, the
  // walls (holes, then the rectangle's sides: wall_region) that hold one this stage, every
  // wall's mirror once built (per index), and the terms of a solve or step.
  std::vector<std::vector<double>> wall_values_;  // per wall: phi_w per row of its mirror
  std::vector<std::uint8_t> wall_insulated_;      // per wall: 1 for the even mirror (no flux)
  std::vector<std::int32_t> wall_holes_;
  std::vector<std::optional<WallMirror>> mirrors_;
  std::vector<double> wall_diag_, wall_off_, wall_b_, wall_source_;
  std::vector<std::uint32_t> wall_rows_;  // the rows near this stage's walls, ascending
};

template <class Value>
void DiffusionDriver::set_stage_conditions(std::size_t s, Value value) {
  clear_conditions();
  fixed_value_.assign(state_.particles.n, 0.0);
  const Stage& stage = scene_.stages[s];
  std::vector<std::uint8_t> held;  // per wall: a value held at it this stage
  std::array<std::uint8_t, 4> side_kind{};      // left, right, bottom, top: 1 held, 2 insulated
  std::array<const Boundary*, 4> side_held{};
  for (const Boundary& b : scene_.boundaries) {
    if (!applies_in(b, stage.name)) continue;
    if (!fixes(b.field) && b.field != field_.flux) continue;
    if (b.at_wall && !fixes(b.field)) {  // an insulated wall (the reader allows 0 only)
      const std::size_t h = hold_at_wall(b);
      if (held.size() <= h || held[h] == 0) wall_insulated_[h] = 1;
      if (const int k = side_index(b.region); k >= 0 && side_kind[static_cast<std::size_t>(k)] == 0) {
        side_kind[static_cast<std::size_t>(k)] = 2;
      }
      continue;
    }
    if (fixes(b.field) && b.at_wall) {
      const std::size_t h = hold_at_wall(b);
      held.resize(mirrors_.size(), 0);
      held[h] = 1;  // a value held at the wall wins over a flux of 0 there
      wall_insulated_[h] = 0;
      if (const int k = side_index(b.region); k >= 0) {
        side_kind[static_cast<std::size_t>(k)] = 1;
        side_held[static_cast<std::size_t>(k)] = &b;
      }
      const std::span<const std::uint32_t> rows = mirrors_[h]->rows();
      for (std::size_t r = 0; r < rows.size(); ++r) wall_values_[h][r] = value(rows[r], b);
      continue;
    }
    const std::vector<std::uint32_t> in = members(b);
    if (fixes(b.field)) {
      for (const std::uint32_t i : in) {
        fixed_[i] = 1;
        fixed_value_[i] = value(i, b);
      }
      continue;
    }
    // A flux over the region's length, shared equally (outward positive: a loss).
    add_boundary_flux(scene_, b, in, field_.flux_key, field_.fixed_keys, source_);
  }
  hold_corners(side_kind, side_held,
               [&](std::uint32_t i, const Boundary& b) { return value(i, b); });
  walls_changed();
}

template <class Value>
void DiffusionDriver::check_stages(Value value) {
  for (std::size_t s = 0; s < scene_.stages.size(); ++s) set_stage_conditions(s, value);
  clear_conditions();
}

template <class Value>
double DiffusionDriver::content(Value value) const {
  const Particles& P = state_.particles;
  return sum_rows<double>(P.n, [&](std::size_t b, std::size_t e) {
    double s = 0;
    for (std::size_t i = b; i < e; ++i) {
      if (P.active.empty() || P.active[i] != 0) s += capacity_[i] * value(i);
    }
    return s;
  });
}

}  // namespace htmsph
