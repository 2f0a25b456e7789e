#pragma once
// The link mean of a diffusion coefficient: how the conductivity lambda_ij of a link is
// formed from its two particles' lambda_i, lambda_j. Shared by the link Laplacian
// (kernels/diffusion.hpp), the scene's [heat] / [seepage] link_mean and the stable-step
// bound of engine/sim/time_step.cpp, so that all three mean the same.
// No engine header, no threads.

namespace htmsph {

enum class LinkMean {
  arithmetic,  // (lambda_i + lambda_j) / 2 (the paper)
  harmonic,    // 2 lambda_i lambda_j / (lambda_i + lambda_j): series conduction, the right
               // choice across a material contrast (0 when either is 0)
};

[[nodiscard]] inline double link_conductivity(LinkMean mean, double li, double lj) {
  if (mean == LinkMean::arithmetic) return 0.5 * (li + lj);
  const double s = li + lj;
  return s > 0 ? 2.0 * li * lj / s : 0.0;
}

}  // namespace htmsph
