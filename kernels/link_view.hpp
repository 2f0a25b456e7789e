#pragma once
// The CSR link arrays a kernel reads, as spans: row i holds links offsets[i] <= k <
// offsets[i+1], link k runs i -> neighbour[k], twin[k] is the link back. No engine header.
#include <cstddef>
#include <cstdint>
#include <span>

namespace htmsph {

struct LinkView {
  std::span<const std::uint32_t> offsets;    // n + 1
  std::span<const std::uint32_t> neighbour;  // j, per link
  std::span<const std::uint32_t> twin;       // j -> i, per link
  std::span<const std::uint8_t> intact;      // f_k (Eq. 29): 1 intact, 0 broken
  std::span<const double> W;                 // W_ij in the reference configuration (1/m^2)
  std::span<const double> dWx, dWy;          // corrected reference gradient grad_i W_ij (1/m^3)
  // float copies of W, dWx, dWy: when given, the F loop and the momentum SIMD path read
  // these instead (half the bytes); the scalar paths read the doubles
  std::span<const float> Wf = {}, dWxf = {}, dWyf = {};

  [[nodiscard]] bool float_gradients() const { return !dWxf.empty(); }
};

}  // namespace htmsph
