#pragma once
// The solver of the diffusion driver shared by heat and seepage
// (engine/sim/diffusion_driver.cpp) for the symmetric system of kernels/diffusion.hpp (backward Euler
// or steady state): conjugate gradients threaded over rows on the assembled matrix, with
// the two-level preconditioner (Jacobi plus a coarse correction) or Jacobi alone, or a
// sparse LDL^T factorisation (Eigen's SimplicialLDLT, AMD ordering) kept between solves
// and reused while the matrix is unchanged (docs/HEAT.md, "Solvers").
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/boundary.hpp"
#include "engine/sim/sim_state.hpp"

#include "kernels/diffusion.hpp"

namespace htmsph {

class StateRecord;

/// c_k = 2 (-W') / r of every link (kernels/diffusion.hpp radial_factors) in the reference
/// configuration, scaled by the gradient correction when `correction` ([heat] / [seepage]
/// correction): the link factors of the heat and seepage operators.
std::vector<double> link_radial_factors(const SimState& state, const Discretisation& d,
                                        bool correction);

/// The factorisation of the direct solver and the matrix it belongs to (diffusion_solve.cpp).
struct DirectFactor;

/// The coarse level of CG's two-level preconditioner (diffusion_solve.cpp): the particles
/// grouped into aggregates, its Galerkin matrix and factor.
struct CoarseLevel;

/// Scratch of the solve, sized on first use and kept between solves; `direct` selects the
/// sparse factorisation instead of CG (the scene's [heat] / [seepage] solver = "direct").
struct DiffusionScratch {
  std::vector<double> b, r, z, p, q, inv, diag;
  std::vector<double> off;      // CG: the off-diagonal entries, per link
  std::vector<double> off_new;  // CG: this solve's, until compared with off
  /// CG: the products read the off-diagonal entries in single precision (`off_single`;
  /// [discretisation] precision = "float"), the diagonal moved by their rounding so that
  /// every row's sum, and with it the conservation of the operator, is kept.
  bool single_matrix = false;
  std::vector<float> off_single;
  std::vector<std::uint8_t> fixed;
  bool direct = false;
  std::shared_ptr<DirectFactor> factor;
  /// CG's coarse level: aggregate index per particle (set_coarse_grid; empty: Jacobi only).
  std::vector<std::int32_t> aggregate;
  std::int32_t aggregates = 0;
  std::shared_ptr<CoarseLevel> coarse;
  /// CG: the matrix the coarse level was last prepared for (its diagonal, `off` and the
  /// fixed rows, bitwise); a solve whose assembled matrix equals it keeps the coarse factor
  /// (and the float entries) instead of preparing them again. The level is a function of
  /// the matrix alone, so a resumed run, which prepares it anew, solves with the same numbers.
  std::vector<double> prepared_diag;
  std::vector<std::uint8_t> prepared_fixed;
  bool prepared = false, prepared_two_level = false, prepared_single = false;
  /// CG's start of a transient solve: the change x - x_old of the latest transient solve
  /// and its step (0: none yet, or a steady solve came last). The model keeps these in its
  /// checkpoint section, so that a resumed run starts its solves where the original did.
  std::vector<double> last_change;
  double last_dt = 0;
  std::vector<double> start;  // scratch: x_old
};

/// CG's start (last_change, last_dt) into / from a model's checkpoint section (keys
/// cg_last_change, cg_last_dt). A section without them (a checkpoint written before they
/// were kept) starts the next solve from the old values, as a first solve does.
void save_start_guess(StateRecord& out, const DiffusionScratch& scratch);
void load_start_guess(const StateRecord& in, DiffusionScratch& scratch);

/// Group the particles into square cells of `cells_per_side` spacings (by reference
/// position) as CG's coarse level: the additive two-level preconditioner
///   z = D^-1 r + P (P^T M P)^-1 P^T r
/// (P piecewise constant on the cells over the free rows) removes the smooth error that
/// Jacobi alone leaves for many iterations (docs/HEAT.md, "Solvers").
void set_coarse_grid(DiffusionScratch& scratch, std::span<const double> X,
                     std::span<const double> Y, double spacing, int cells_per_side = 4);

/// The scratch of a model's solves as its scene asks: the direct factorisation or CG, the
/// single-precision matrix ([discretisation] precision = "float") and, for CG with an
/// implicit or steady method, the coarse level over the particles' reference positions.
void configure_scratch(DiffusionScratch& scratch, DiffusionSolver solver, DiffusionMethod method,
                       const Discretisation& d, std::span<const double> X,
                       std::span<const double> Y);

struct DiffusionSolveResult {
  std::int64_t iterations = 0;  // CG iterations; direct: 0
  double residual = 0;          // final |r| / |b| (|b| over the unknowns)
  bool converged = true;
  bool factorised = false;      // the matrix changed: direct: factorised anew; CG: its
                                // coarse level (and float entries) prepared anew
};

/// Solve M x = b for the system `sys` (its `fixed` rows keep the values in x), b from
/// diffusion_system_rhs with the old/Dirichlet values in x and `source`; x is updated in
/// place. `dt` is the step of a transient solve (0: steady): CG then starts its free rows
/// from x + (dt / dt') (x' - x'_old), the latest transient solve's change scaled to this
/// step (a linear extrapolation in time; scratch.last_change), instead of x: a field that
/// changes smoothly from step to step starts closer to the solution. Free rows with no
/// diagonal (isolated particles of a steady solve) keep their value. CG stops at
/// |r| <= tolerance |b| or 4 n (at least 1000) iterations. The direct
/// solver factorises when the matrix differs from the last one it factorised (its pattern:
/// ordering and factorisation; only values: factorisation), otherwise reuses the factor;
/// its residual is measured, and a solve above `tolerance` (a singular system) is not
/// converged.
DiffusionSolveResult solve_diffusion_system(const DiffusionSystem& sys, std::span<double> x,
                                            std::span<const double> source, double tolerance,
                                            DiffusionScratch& scratch, double dt = 0);

}  // namespace htmsph
