#pragma once
// In-plane principal stresses and maximum shear stress of a 2D stress state (tension positive).
#include <cmath>

namespace htmsph {

struct Principal {
  double s1;       // maximum (Pa)
  double s2;       // minimum (Pa)
  double tau_max;  // (s1 - s2) / 2 (Pa)
};

inline Principal principal_stresses(double sxx, double syy, double sxy) {
  const double c = 0.5 * (sxx + syy);
  const double r = std::hypot(0.5 * (sxx - syy), sxy);
  return {c + r, c - r, r};
}

}  // namespace htmsph
