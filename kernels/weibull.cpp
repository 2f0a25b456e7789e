#include "kernels/weibull.hpp"

#include <cmath>

namespace htmsph {

namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace

double counter_uniform(std::uint64_t seed, std::uint64_t index, std::uint64_t stream) {
  const std::uint64_t h =
      splitmix64(splitmix64(seed ^ (stream * 0xD1B54A32D192ED03ull)) ^ splitmix64(index));
  // 53 random bits, shifted off 0: (k + 0.5) / 2^53 in (0, 1)
  return (static_cast<double>(h >> 11) + 0.5) * 0x1.0p-53;
}

double weibull_scale_for_mean(double mean, double m) { return mean / std::tgamma(1 + 1 / m); }

double weibull_sample(std::uint64_t seed, std::uint64_t index, std::uint64_t stream, double m,
                      double x0) {
  const double u = counter_uniform(seed, index, stream);
  return x0 * std::pow(-std::log1p(-u), 1 / m);
}

}  // namespace htmsph
