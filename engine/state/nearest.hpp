#pragma once
// The particle nearest a point of the reference configuration.
#include <cmath>
#include <cstddef>

#include "engine/state/particles.hpp"

namespace htmsph {

/// The particle nearest (x, y) in the reference configuration (the first by index among
/// equals; 0 when there is none).
inline std::size_t nearest_particle(const Particles& p, double x, double y) {
  std::size_t best = 0;
  double d = INFINITY;
  for (std::size_t i = 0; i < p.n; ++i) {
    const double e = std::hypot(p.X[i] - x, p.Y[i] - y);
    if (e < d) d = e, best = i;
  }
  return best;
}

}  // namespace htmsph
