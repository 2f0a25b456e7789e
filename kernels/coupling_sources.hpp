#pragma once
// The coupling terms between mechanics, seepage and heat (the paper's Eqs. 16-18, read as in
// PAPER-NOTES), as sources of the staggered scheme (Sect. 2.4, Fig. 5): each field takes the
// others' latest values and their increments since its own previous update.
//
//   volumetric strain        eps_kk = J - 1 = det F - 1 (plane strain, F_zz = 1)      (-)
//   pore-pressure equation   n alpha_w dp/dt - n beta_w dT/dt + alpha d(eps_kk)/dt
//                              = -div v_w                                        (Eqs. 16-17)
//     in head form per particle, the coupling terms moved to the right-hand side:
//       q_i = V_i [n beta_w (T_i - T'_i) - alpha (e_i - e'_i)] / dt                  (m^3/s)
//   heat equation            rho c dT/dt = div(lambda grad T) - rho_w c_w v_w . grad T
//                              - (1 - n) Theta0 3 K beta_s d(eps_kk)/dt       (Eq. 16, line 2)
//     thermoelastic source   q_i = -(1 - n) Theta0 3 K beta_s V_i (e_i - e'_i) / dt          (W)
//     advection              R_i = -rho_w c_w V_i sum_up b_ij (T_i - T_j)   (kernels/advection.hpp)
// with e' and T' the values at the receiving field's previous update and dt its own step, so
// that the whole increment passes whatever the clocks of the fields (an increment form).
//
// Pure functions over index ranges [begin, end); no engine header, no threads.
#include <cstddef>
#include <span>

namespace htmsph {

/// e_i = det F_i - 1 for rows [begin, end).
void volumetric_strain(std::span<const double> Fxx, std::span<const double> Fxy,
                       std::span<const double> Fyx, std::span<const double> Fyy,
                       std::span<double> e, std::size_t begin, std::size_t end);

/// out_i = [a_i (x_i - x'_i) + b_i (y_i - y'_i)] / dt for rows [begin, end): the increment
/// sources above with the coefficients a_i, b_i (their units times V, signs included) per
/// particle. An empty pair (a, x, x') or (b, y, y') contributes nothing.
struct IncrementSource {
  std::span<const double> a, x, x_previous;
  std::span<const double> b, y, y_previous;
};
void increment_source(const IncrementSource& in, double dt, std::span<double> out,
                      std::size_t begin, std::size_t end);

}  // namespace htmsph
