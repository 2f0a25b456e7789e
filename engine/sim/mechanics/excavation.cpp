#include "engine/sim/mechanics/excavation.hpp"

#include <algorithm>
#include <climits>

#include "engine/links/links.hpp"
#include "engine/sim/spans.hpp"

namespace htmsph {

std::vector<std::uint32_t> excavate_hole(const Scene& scene, SimState& state,
                                         const std::string& hole, std::span<const double> area) {
  Particles& P = state.particles;
  Links& L = state.links;
  const int bit = state.groups.bit("hole:" + hole);
  const auto step = static_cast<std::int32_t>(std::min<std::int64_t>(state.step, INT32_MAX));
  std::vector<std::uint8_t> touched(P.n, 0);
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!P.in_group(i, bit) || P.active[i] == 0) continue;
    P.active[i] = 0;
    P.vx[i] = P.vy[i] = P.fx[i] = P.fy[i] = 0;
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      touched[L.neighbour[k]] = 1;
      if (L.intact[k] == 0) continue;  // broken before (a crack): keeps its mode
      for (const std::uint32_t e : {k, L.twin[k]}) {
        L.intact[e] = 0;
        L.mode[e] = static_cast<std::uint8_t>(LinkFailureMode::excavated);
        L.broken_step[e] = step;
      }
    }
  }
  std::vector<std::uint32_t> rows;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (touched[i] && P.active[i]) rows.push_back(static_cast<std::uint32_t>(i));
  }
  const LinkOptions opt = link_options(scene.discretisation);
  recorrect_rows(L, cspan(P.X), cspan(P.Y), area, opt, rows);
  return rows;
}

}  // namespace htmsph
