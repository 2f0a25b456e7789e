#include "engine/sim/boundary.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/geometry/domain.hpp"
#include "engine/scene/load.hpp"

namespace htmsph {

bool applies_in(const Boundary& b, const std::string& stage) {
  return b.stages.empty() || std::find(b.stages.begin(), b.stages.end(), stage) != b.stages.end();
}

double boundary_length(const Scene& scene, const std::string& region) {
  double length = 0;
  if (region == "left" || region == "right") length = scene.domain.height;
  else if (region == "bottom" || region == "top") length = scene.domain.width;
  if (scene.domain.shape == DomainShape::disc && length > 0) {
    length = 0.5 * std::numbers::pi * disc_radius(scene.domain);
  } else if (region.rfind("wall:", 0) == 0) {
    for (const Hole& h : scene.domain.holes) {
      if ("wall:" + h.name != region) continue;
      if (h.shape == HoleShape::circle) {
        length = 2 * std::numbers::pi * h.radius;
      } else {
        const double a = 0.5 * h.width;
        length = h.width + 2 * h.wall_height +
                 2 * h.arch_radius * std::asin(std::min(1.0, a / h.arch_radius));
      }
    }
  }
  return length;
}

void add_boundary_flux(const Scene& scene, const Boundary& b,
                       const std::vector<std::uint32_t>& members, const std::string& field,
                       const std::string& fixed, std::vector<double>& source) {
  const double length = boundary_length(scene, b.region);
  if (length == 0) {
    throw SceneError(b.where.file.empty() ? scene.source_path : b.where.file, b.where.line,
                     "boundary.field",
                     "a " + field + " condition on region '" + b.region +
                         "', which has no outward normal or length",
                     field + " on left, right, bottom, top or wall:HOLE; " + fixed +
                         " on any region");
  }
  if (members.empty()) return;
  const double tributary = length * scene.discretisation.thickness /
                           static_cast<double>(members.size());  // m^2 each
  for (const std::uint32_t i : members) source[i] -= b.value * tributary;
}

}  // namespace htmsph
