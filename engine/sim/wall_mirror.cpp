#include "engine/sim/wall_mirror.hpp"

#include <cmath>
#include <cstdint>

#include "engine/scene/domain_shape.hpp"

namespace htmsph {

WallMirror::WallMirror(const SimState& state, const Hole& h, const SphKernel& kernel,
                       std::span<const double> area) {
  const Particles& P = state.particles;
  // the rows: particles of the rock (outside the outline: a hole excavated later keeps its
  // particles until then) within a support radius of the wall, with their ghosts
  std::vector<std::uint32_t> rows;
  std::vector<OutlineImage> images;
  for (std::size_t i = 0; i < P.n; ++i) {
    const Vec2 x{P.X[i], P.Y[i]};
    if (inside_hole(h, x) || !(distance_to_outline(h, x) < kernel.support)) continue;
    rows.push_back(static_cast<std::uint32_t>(i));
    images.push_back(image_across_outline(h, x));
  }
  build(state, kernel, area, rows, images);
}

WallMirror::WallMirror(const SimState& state, const Domain& domain, const std::string& side,
                       const SphKernel& kernel, std::span<const double> area) {
  const Particles& P = state.particles;
  // the side's line: x = c (left, right) or y = c (bottom, top)
  const bool vertical = side == "left" || side == "right";
  const double c = side == "left"     ? domain.origin[0]
                   : side == "right"  ? domain.origin[0] + domain.width
                   : side == "bottom" ? domain.origin[1]
                                      : domain.origin[1] + domain.height;
  std::vector<std::uint32_t> rows;
  std::vector<OutlineImage> images;
  for (std::size_t i = 0; i < P.n; ++i) {
    const double v = vertical ? P.X[i] : P.Y[i];
    if (!(std::abs(v - c) < kernel.support)) continue;
    rows.push_back(static_cast<std::uint32_t>(i));
    images.push_back(vertical ? OutlineImage{{2 * c - P.X[i], P.Y[i]}, 1.0}
                              : OutlineImage{{P.X[i], 2 * c - P.Y[i]}, 1.0});
  }
  build(state, kernel, area, rows, images);
}

WallMirror::WallMirror(const SimState& state, const Domain& domain, const std::string& vertical,
                       const std::string& horizontal, const SphKernel& kernel,
                       std::span<const double> area) {
  const Particles& P = state.particles;
  const double cx = vertical == "left" ? domain.origin[0] : domain.origin[0] + domain.width;
  const double cy = horizontal == "bottom" ? domain.origin[1] : domain.origin[1] + domain.height;
  std::vector<std::uint32_t> rows;
  std::vector<OutlineImage> images;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!(std::abs(P.X[i] - cx) < kernel.support) || !(std::abs(P.Y[i] - cy) < kernel.support)) {
      continue;
    }
    rows.push_back(static_cast<std::uint32_t>(i));
    images.push_back(OutlineImage{{2 * cx - P.X[i], 2 * cy - P.Y[i]}, 1.0});
  }
  build(state, kernel, area, rows, images);
}

void WallMirror::build(const SimState& state, const SphKernel& kernel,
                       std::span<const double> area, const std::vector<std::uint32_t>& rows,
                       const std::vector<OutlineImage>& images) {
  const Particles& P = state.particles;
  const Links& L = state.links;
  const double d = kernel.support;
  rows_ = rows;
  std::vector<double> gx, gy, ga;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    gx.push_back(images[r].point[0]);
    gy.push_back(images[r].point[1]);
    ga.push_back(images[r].area_ratio * area[rows[r]]);
  }
  const std::size_t m = rows_.size();
  // row r's view of row q's ghost: A_g(q) c(|x_i - x_g(q)|), 0 beyond the support
  const auto seen = [&](std::size_t r, std::size_t q) {
    const std::uint32_t i = rows_[r];
    const double dist = std::hypot(P.X[i] - gx[q], P.Y[i] - gy[q]);
    if (!(dist > 0) || dist >= d) return 0.0;
    return ga[q] * 2.0 * (-kernel.derivative(dist)) / dist;
  };
  std::vector<std::int32_t> row_of(P.n, -1);
  for (std::size_t r = 0; r < m; ++r) row_of[rows_[r]] = static_cast<std::int32_t>(r);

  // A_g c r^2 / 4 of row r's view of row q's ghost
  const auto moment = [&](std::size_t r, std::size_t q) {
    const std::uint32_t i = rows_[r];
    const double dx = P.X[i] - gx[q], dy = P.Y[i] - gy[q];
    return 0.25 * seen(r, q) * (dx * dx + dy * dy);
  };
  begin_.push_back(0);
  for (std::size_t r = 0; r < m; ++r) {
    const std::uint32_t i = rows_[r];
    self_.push_back(seen(r, r));
    double mom = moment(r, r);
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      const std::uint32_t j = L.neighbour[k];
      if (row_of[j] < 0) continue;
      const auto q = static_cast<std::size_t>(row_of[j]);
      // V_i A_g(j) c_ij' and V_j A_g(i) c_ji' averaged, over V_i (V_i A_j = V_j A_i at a
      // uniform thickness, so V_j / V_i = A_j / A_i)
      const double g = 0.5 * (seen(r, q) + (area[j] / area[i]) * seen(q, r));
      mom += moment(r, q);
      if (g > 0) {
        link_.push_back(k);
        geo_.push_back(g);
      }
    }
    begin_.push_back(static_cast<std::uint32_t>(link_.size()));
    moment_.push_back(mom);
  }
}

void WallMirror::add_moments(std::span<double> n) const {
  for (std::size_t r = 0; r < rows_.size(); ++r) n[rows_[r]] += moment_[r];
}

void WallMirror::clear(const DiffusionOperator& op, std::span<double> wall_diag,
                       std::span<double> wall_off, std::span<double> wall_b) const {
  for (const std::uint32_t i : rows_) {
    wall_diag[i] = 0;
    wall_b[i] = 0;
    for (std::uint32_t k = op.offsets[i]; k < op.offsets[i + 1]; ++k) wall_off[k] = 0;
  }
}

void WallMirror::add(const DiffusionOperator& op, std::span<const double> volume,
                     std::span<const std::uint8_t> fixed, std::span<const double> phi,
                     std::span<const double> wall_value, std::span<double> wall_diag,
                     std::span<double> wall_off, std::span<double> wall_b,
                     std::span<const double> norm, bool insulated) const {
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    const std::uint32_t i = rows_[r];
    if (fixed[i] != 0 || !takes_part(op.active, i)) continue;
    const double v = volume[i], pw = insulated ? 0.0 : wall_value[r];
    const double ni = norm.empty() ? 1.0 : norm[i];
    const double own = v * op.conductivity[i] * self_[r] / ni;
    double diag = insulated ? 0.0 : 2 * own, b = insulated ? 0.0 : 2 * pw * own;
    for (std::uint32_t e = begin_[r]; e < begin_[r + 1]; ++e) {
      const std::uint32_t k = link_[e], j = op.neighbour[k];
      if (!takes_part(op.active, j)) continue;
      double w = v * link_lambda(op, i, k) * geo_[e];  // the link's own lambda
      if (!norm.empty()) w /= std::sqrt(ni * norm[j]);
      diag += w;
      if (insulated) {  // w (phi_j - phi_i)
        if (fixed[j] != 0) {
          b += w * phi[j];
        } else {
          wall_off[k] -= w;
        }
      } else if (fixed[j] != 0) {
        b += w * (2 * pw - phi[j]);  // the ghost's value is known
      } else {
        b += 2 * pw * w;
        wall_off[k] += w;
      }
    }
    wall_diag[i] += diag;
    wall_b[i] += b;
  }
}

void add_wall_rate(const DiffusionOperator& op, std::span<const std::uint32_t> rows,
                   std::span<const double> phi, std::span<const double> wall_diag,
                   std::span<const double> wall_off, std::span<const double> wall_b,
                   std::span<double> rate) {
  for (const std::uint32_t i : rows) {
    double s = wall_b[i] - wall_diag[i] * phi[i];
    for (std::uint32_t k = op.offsets[i]; k < op.offsets[i + 1]; ++k) {
      s -= wall_off[k] * phi[op.neighbour[k]];
    }
    rate[i] += s;
  }
}

}  // namespace htmsph
