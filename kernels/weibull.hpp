#pragma once
// Weibull-distributed strengths (the paper's Eq. 33, PAPER-NOTES): density
// (m / x0) (x / x0)^(m - 1) exp(-(x / x0)^m), mean x0 Gamma(1 + 1/m). A sample is a pure
// function of (seed, index): a counter-based generator (SplitMix64 of the seed and the
// index) gives the uniform u, and x = x0 (-ln(1 - u))^(1/m). The field is therefore the
// same for every thread count, coupling condition and run.
#include <cstdint>

namespace htmsph {

/// Uniform in (0, 1) from (seed, index, stream).
double counter_uniform(std::uint64_t seed, std::uint64_t index, std::uint64_t stream);

/// The Weibull scale x0 whose mean is `mean` for modulus m.
double weibull_scale_for_mean(double mean, double m);

/// Sample `index` of stream `stream` of a Weibull(m, x0) field.
double weibull_sample(std::uint64_t seed, std::uint64_t index, std::uint64_t stream, double m,
                      double x0);

}  // namespace htmsph
