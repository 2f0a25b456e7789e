#include "kernels/contact.hpp"

namespace htmsph {

void advance_contact_slip(const MomentumInput& in, double shear_stiffness, double dt,
                          std::span<double> slip, std::size_t begin, std::size_t end) {
  const LinkView& L = in.links;
  for (std::size_t i = begin; i < end; ++i) {
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      if (!contact_mode(in.mode[k])) continue;  // intact links never held a slip
      double& sx = slip[2 * static_cast<std::size_t>(k)];
      double& sy = slip[2 * static_cast<std::size_t>(k) + 1];
      ClosedPair c;
      if (!closed_pair(in, i, k, c)) {
        sx = sy = 0;  // open: the next closing starts afresh
        continue;
      }
      // the spring turned into the current tangent plane, then the step's tangential
      // relative displacement added
      const double sn = sx * c.nx + sy * c.ny;
      double tx = sx - sn * c.nx, ty = sy - sn * c.ny;
      const double dx = (in.vx[c.j] - in.vx[i]) * dt, dy = (in.vy[c.j] - in.vy[i]) * dt;
      const double dn = dx * c.nx + dy * c.ny;
      tx += dx - dn * c.nx;
      ty += dy - dn * c.ny;
      // sliding: the spring force at most tan(phi) f_n
      const double kt = shear_stiffness * c.kn;
      const double ft = kt * std::sqrt(tx * tx + ty * ty), cap = c.mu * c.fn;
      if (ft > cap) {
        const double scale = cap / ft;
        tx *= scale;
        ty *= scale;
      }
      sx = tx;
      sy = ty;
    }
  }
}

}  // namespace htmsph
