#include "engine/sim/mechanics/closed_cracks.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/io/checkpoint_file.hpp"
#include "engine/sim/parallel.hpp"
#include "engine/sim/spans.hpp"
#include "kernels/contact.hpp"

namespace htmsph {

ClosedCrackContact::ClosedCrackContact(const Scene& scene, std::size_t links)
    : on_(scene.physics.fracture && scene.fracture.contact) {
  for (const Material& m : scene.materials) {
    tan_phi_.push_back(std::tan(m[Prop::friction_angle].value_or(0.0)));
  }
  if (on_ && scene.fracture.contact_shear_stiffness > 0) {
    shear_stiffness_ = scene.fracture.contact_shear_stiffness;
    slip_.assign(2 * links, 0.0);
  }
}

void ClosedCrackContact::add_forces(const SimState& state, std::span<const double> area,
                                    std::span<const ElasticConstants> constants, double dt,
                                    std::span<double> fx, std::span<double> fy) {
  if (!on_) return;
  const Particles& P = state.particles;
  const Links& L = state.links;
  const ContactInput ci{link_view(L),      cspan(P.X),      cspan(P.Y),      cspan(P.ux),
                        cspan(P.uy),       cspan(P.vx),     cspan(P.vy),     cspan(P.volume),
                        area,              cspan(P.mass),   cspan(P.material),
                        constants,         cspan(L.mode),   cspan(tan_phi_), cspan(P.active)};
  const ContactOptions co{shear_stiffness_, dt};
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    contact_forces(ci, co, mspan(slip_), fx, fy, b, e);
  });
}

void ClosedCrackContact::save(StateRecord& out) const {
  std::vector<std::uint32_t> slip_links;
  std::vector<double> slip_values;
  for (std::size_t k = 0; 2 * k < slip_.size(); ++k) {
    if (slip_[2 * k] == 0 && slip_[2 * k + 1] == 0) continue;
    slip_links.push_back(static_cast<std::uint32_t>(k));
    slip_values.push_back(slip_[2 * k]);
    slip_values.push_back(slip_[2 * k + 1]);
  }
  out.put("slip_links", slip_links);
  out.put("slip_values", slip_values);
}

void ClosedCrackContact::load(const StateRecord& in) {
  std::fill(slip_.begin(), slip_.end(), 0.0);
  if (!in.has("slip_links")) return;  // (a checkpoint from before the springs: none held)
  const auto& links = in.get<std::uint32_t>("slip_links");
  const auto& values = in.get<double>("slip_values");
  if (values.size() != 2 * links.size()) {
    throw CheckpointError("checkpoint section mechanics: slip_values holds " +
                              std::to_string(values.size()) + " values for " +
                              std::to_string(links.size()) + " links", true);
  }
  for (std::size_t q = 0; q < links.size(); ++q) {
    if (2 * static_cast<std::size_t>(links[q]) + 1 >= slip_.size()) {
      throw CheckpointError("checkpoint section mechanics: slip_links names link " +
                                std::to_string(links[q]) + " of " +
                                std::to_string(slip_.size() / 2), true);
    }
    slip_[2 * links[q]] = values[2 * q];
    slip_[2 * links[q] + 1] = values[2 * q + 1];
  }
}

}  // namespace htmsph
