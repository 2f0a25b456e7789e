#include "kernels/simd.hpp"
#include "engine/sim/simulation.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "engine/geometry/domain.hpp"
#include "engine/sim/assemble.hpp"
#include "engine/sim/active_coupling.hpp"
#include "engine/sim/fracture.hpp"
#include "engine/sim/mechanics/mechanics_model.hpp"
#include "engine/sim/seepage.hpp"
#include "engine/sim/thermal.hpp"

namespace htmsph {

namespace {

/// Initial values of the fields the scene holds.
void set_initial_fields(const Scene& scene, Particles& p) {
  if (!p.T.empty()) p.T.assign(p.n, scene.initial.temperature);
  if (!p.p.empty()) p.p.assign(p.n, scene.initial.pore_pressure);
}

}  // namespace

Simulation::Simulation(Scene scene, bool build_particles, const LinkBuilder& links)
    : scene_(std::move(scene)) {
  static_cast<void>(simd_path());  // a bad HTMSPH_SIMD is reported here, before any work
  if (build_particles) {
    state_.particles = discretise(scene_, state_.groups);
    state_.particles.allocate(fields_needed(running_physics(scene_)));
    set_initial_fields(scene_, state_.particles);
    std::vector<double> area(state_.particles.n);
    for (std::size_t i = 0; i < area.size(); ++i) {
      area[i] = state_.particles.volume[i] / scene_.discretisation.thickness;
    }
    const LinkOptions opt = link_options(scene_.discretisation,
                                         {scene_.flaws.data(), scene_.flaws.size()},
                                         scene_.physics.fracture && scene_.fracture.contact);
    state_.links = links ? links(state_.particles.X, state_.particles.Y, area, opt)
                         : build_links(state_.particles.X, state_.particles.Y, area, opt);
    set_float_copies(state_.links,
                     scene_.discretisation.link_precision == Precision::float32);
    // The models of what runs: a seepage or heat nothing reads has none (running_physics).
    const Physics run = running_physics(scene_);
    if (run.mechanics) {
      mechanics_scene_ = mechanics_view(scene_);
      mechanics_ = std::make_unique<MechanicsModel>(mechanics_scene_, state_);
    }
    if (run.fracture) fracture_ = std::make_unique<FractureModel>(scene_, state_);
    if (run.seepage) seepage_ = std::make_unique<SeepageModel>(scene_, state_);
    if (run.heat) thermal_ = std::make_unique<ThermalModel>(scene_, state_);
  }
  assemble_step(graph_, state_, scene_, mechanics_.get(), fracture_.get(), thermal_.get(),
                seepage_.get());
  graph_.compile();
  notes_ = idle_physics(scene_);
  for (std::string& n : unscheduled_physics(scene_, graph_)) notes_.push_back(std::move(n));
  if (state_.links.singular_corrections > 0) {
    notes_.push_back(std::to_string(state_.links.singular_corrections) +
                     " particles have too few links for a gradient correction and keep the "
                     "plain gradient (isolated by flaws, or a flaw through the particle?)");
  }
}

Simulation::~Simulation() = default;

void Simulation::scale_capacities(double heat, double seepage) {
  for (const double f : {heat, seepage}) {
    if (!(std::isfinite(f) && f > 0)) {
      throw std::invalid_argument("Simulation::scale_capacities: a factor must be finite and > 0");
    }
  }
  if (thermal_) thermal_->scale_capacity(heat);
  if (seepage_) seepage_->scale_capacity(seepage);
}

}  // namespace htmsph
