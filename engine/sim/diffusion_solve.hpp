#pragma once
// The solver shared by the heat and seepage models (engine/sim/thermal.cpp,
// engine/sim/seepage.cpp): Jacobi-preconditioned conjugate gradients on the symmetric
// system of kernels/diffusion.hpp (backward Euler or steady state), threaded over rows.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/scene/scene.hpp"
#include "engine/sim/boundary.hpp"

#include "kernels/diffusion.hpp"

namespace htmsph {

/// Scratch vectors of the solve, sized on first use and kept between solves.
struct DiffusionScratch {
  std::vector<double> b, r, z, p, q, inv;
  std::vector<std::uint8_t> fixed;
};

struct DiffusionSolveResult {
  std::int64_t iterations = 0;
  double residual = 0;  // final |r| / |b| (|b| over the unknowns)
  bool converged = true;
};

/// Solve M x = b for the system `sys` (its `fixed` rows keep the values in x), b from
/// diffusion_system_rhs with the old/Dirichlet values in x and `source`; x is updated in
/// place. Free rows with no diagonal (isolated particles of a steady solve) keep their
/// value. Stops at |r| <= tolerance |b| or 4 n (at least 1000) iterations.
DiffusionSolveResult solve_diffusion_system(const DiffusionSystem& sys, std::span<double> x,
                                            std::span<const double> source, double tolerance,
                                            DiffusionScratch& scratch);

}  // namespace htmsph
