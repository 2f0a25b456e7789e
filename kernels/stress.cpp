#include "kernels/stress.hpp"

#include <cmath>

#include "kernels/simd.hpp"
#include "kernels/simd/paths.hpp"
#include "kernels/stress_law.hpp"

namespace htmsph {

ElasticConstants ElasticConstants::from(double E, double nu, double rho, double biot, double beta) {
  ElasticConstants c;
  c.lambda = E * nu / ((1 + nu) * (1 - 2 * nu));
  c.shear = E / (2 * (1 + nu));
  c.biot = biot;
  c.thermal = E / (1 - 2 * nu) * beta;
  c.density = rho;
  c.wave_speed = rho > 0 ? std::sqrt((c.lambda + 2 * c.shear) / rho) : 0.0;
  c.youngs = E;
  return c;
}

namespace {

template <StrainKind Kind>
StressStatus stress_rows(const StressInput& in, const StressOutput& out, std::size_t begin,
                         std::size_t end) {
  StressStatus status;
  for (std::size_t i = begin; i < end; ++i) {
    if (!stress_row<Kind == StrainKind::euler_almansi>(in, out, i) && status.ok()) {
      status.particle = i;
      status.det_F = in.Fxx[i] * in.Fyy[i] - in.Fxy[i] * in.Fyx[i];
    }
  }
  return status;
}

}  // namespace

StressStatus stress_reference(const StressInput& in, const StressOutput& out, StrainKind strain,
                              std::size_t begin, std::size_t end) {
  return strain == StrainKind::euler_almansi
             ? stress_rows<StrainKind::euler_almansi>(in, out, begin, end)
             : stress_rows<StrainKind::green_lagrange>(in, out, begin, end);
}

StressStatus stress(const StressInput& in, const StressOutput& out, StrainKind strain,
                    std::size_t begin, std::size_t end) {
  if (const simd::Kernels* k = simd::kernels()) return k->stress(in, out, strain, begin, end);
  return stress_reference(in, out, strain, begin, end);
}

}  // namespace htmsph
