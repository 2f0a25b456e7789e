#include "engine/sim/simulation.hpp"

#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <ostream>
#include <sstream>

#include "engine/geometry/domain.hpp"
#include "engine/io/result_file.hpp"
#include "engine/sim/assemble.hpp"
#include "engine/sim/fracture.hpp"
#include "engine/sim/mechanics.hpp"
#include "engine/sim/output.hpp"
#include "engine/sim/progress.hpp"
#include "engine/sim/seepage.hpp"
#include "engine/sim/thermal.hpp"
#include "engine/sim/time_step.hpp"
#include "engine/version.hpp"

namespace htmsph {

namespace {

/// Initial values of the fields the scene holds.
void set_initial_fields(const Scene& scene, Particles& p) {
  if (!p.T.empty()) p.T.assign(p.n, scene.initial.temperature);
  if (!p.p.empty()) p.p.assign(p.n, scene.initial.pore_pressure);
}

RunMeta meta_of(const Scene& scene, int threads) {
  RunMeta m;
  m.scene_path = scene.source_path;
  m.scene_text = scene.source_text;
  m.resolved_scene = scene.resolved_text;
  m.overrides = scene.overrides;
  m.version = version();
  m.git_revision = git_revision();
  m.seed = scene.seed;
  m.threads = threads;
  m.precision = scene.discretisation.precision == Precision::float32 ? "float" : "double";
  return m;
}

}  // namespace

Simulation::Simulation(Scene scene, bool build_particles) : scene_(std::move(scene)) {
  if (build_particles) {
    state_.particles = discretise(scene_, state_.groups);
    state_.particles.allocate(fields_needed(scene_.physics));
    set_initial_fields(scene_, state_.particles);
    std::vector<double> area(state_.particles.n);
    for (std::size_t i = 0; i < area.size(); ++i) {
      area[i] = state_.particles.volume[i] / scene_.discretisation.thickness;
    }
    LinkOptions opt{sph_kernel_of(scene_.discretisation),
                    scene_.discretisation.gradient_correction,
                    {scene_.flaws.data(), scene_.flaws.size()},
                    scene_.physics.fracture && scene_.fracture.contact};
    state_.links = build_links(state_.particles.X, state_.particles.Y, area, opt);
    if (scene_.physics.mechanics) mechanics_ = std::make_unique<MechanicsModel>(scene_, state_);
    if (scene_.physics.fracture) fracture_ = std::make_unique<FractureModel>(scene_, state_);
    if (scene_.physics.seepage) seepage_ = std::make_unique<SeepageModel>(scene_, state_);
    if (scene_.physics.heat) thermal_ = std::make_unique<ThermalModel>(scene_, state_);
  }
  assemble_step(graph_, state_, scene_, mechanics_.get(), fracture_.get(), thermal_.get(),
                seepage_.get());
  graph_.compile();
  notes_ = unscheduled_physics(scene_, graph_);
  if (state_.links.singular_corrections > 0) {
    notes_.push_back(std::to_string(state_.links.singular_corrections) +
                     " particles have too few links for a gradient correction and keep the "
                     "plain gradient (isolated by flaws, or a flaw through the particle?)");
  }
}

Simulation::~Simulation() = default;

RunSummary Simulation::run(const RunOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  const int threads =
      options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));

  // Plan every stage first, so that a refused time step stops the run before it writes.
  std::vector<StagePlan> plans;
  std::int64_t total_steps = 0;
  for (std::size_t s = 0; s < scene_.stages.size(); ++s) {
    plans.push_back(plan_stage(scene_, s));
    total_steps += plans.back().steps;
  }

  std::ostringstream null_stream;
  std::ostream& log = options.log ? *options.log : null_stream;
  Progress progress(log, options.terminal && options.log != nullptr, total_steps);
  {
    std::ostringstream head;
    head << "htmsph " << version() << " (" << git_revision() << "): " << state_.particles.n
         << " particles, " << state_.links.size() << " links, " << threads << " thread"
         << (threads == 1 ? "" : "s");
    progress.note(head.str());
    for (const auto& n : notes_) progress.note("note: " + n);
  }

  ResultWriter writer(options.out_dir, meta_of(scene_, threads), state_.particles, state_.groups);
  std::vector<MonitorProbe> probes;
  for (const Monitor& m : scene_.monitors) {
    const SphKernel kernel = sph_kernel_of(scene_.discretisation);
    probes.push_back(resolve_monitor(m, state_.particles, &kernel));
    writer.add_monitor(probes.back().name, probes.back().columns);
  }
  // An excavating scene writes `active` in every frame, so that readers can hide the
  // particles removed by then.
  std::vector<std::string> frame_fields = scene_.output.fields;
  bool excavates = false;
  for (const Stage& st : scene_.stages) excavates = excavates || !st.excavate.empty();
  if (excavates && scene_.physics.mechanics &&
      std::find(frame_fields.begin(), frame_fields.end(), "active") == frame_fields.end()) {
    frame_fields.push_back("active");
  }
  std::vector<double> frame_scratch;
  auto write_frame = [&] {
    const auto cols = frame_columns(state_.particles, frame_fields, &frame_scratch);
    std::vector<FrameScalar> scalars;
    if (fracture_) {
      const FractureStats& f = fracture_->stats();
      scalars = {{"broken_links", static_cast<double>(f.broken)},
                 {"broken_tension", static_cast<double>(f.tension)},
                 {"broken_shear", static_cast<double>(f.shear)}};
    }
    writer.write_frame(state_.step, state_.time, cols, scalars);
  };
  std::vector<std::int64_t> last_sampled(probes.size(), -1);
  // Sample the probes due at this step (or all not yet sampled at it, when `force`).
  auto sample_monitors = [&](bool force) {
    for (std::size_t m = 0; m < probes.size(); ++m) {
      const bool due = force ? last_sampled[m] != state_.step : state_.step % probes[m].every == 0;
      if (!due) continue;
      writer.append_monitor(probes[m].name, state_.time, state_.step,
                            sample(probes[m], state_.particles));
      last_sampled[m] = state_.step;
    }
  };

  write_frame();
  sample_monitors(true);
  std::int64_t last_frame_step = state_.step;
  std::vector<std::int64_t> summary_steps;

  for (std::size_t s = 0; s < scene_.stages.size(); ++s) {
    const Stage& stage = scene_.stages[s];
    const StagePlan& plan = plans[s];
    {
      std::ostringstream o;
      o << "stage " << s + 1 << "/" << scene_.stages.size() << " '" << stage.name << "': "
        << plan.steps << " steps of " << plan.dt << " s (" << plan.governed_by << ")";
      progress.note(o.str());
    }
    const std::int64_t frame_every = stage.output_every.value_or(scene_.output.every);
    const std::uint32_t physics = stage_physics(scene_, s);
    const bool moves = mechanics_ && (physics & physics_mechanics) != 0;
    if (mechanics_) mechanics_->begin_stage(s);
    if (seepage_) seepage_->begin_stage(s);  // after the stage's excavation
    if (thermal_) thermal_->begin_stage(s);
    if (!stage.excavate.empty()) {  // nearest particles may have left the rock
      const SphKernel kernel = sph_kernel_of(scene_.discretisation);
      for (std::size_t m = 0; m < probes.size(); ++m) {
        probes[m] = resolve_monitor(scene_.monitors[m], state_.particles, &kernel);
      }
    }
    std::int64_t taken = 0;
    for (std::int64_t k = 0; k < plan.steps; ++k) {
      const double dt = (k + 1 == plan.steps) ? plan.last_dt : plan.dt;
      graph_.run(StepContext{state_.step, state_.time, dt, physics});
      ++taken;
      const bool done = moves && mechanics_->converged();
      if ((k + 1) % frame_every == 0 && !done) {
        write_frame();
        last_frame_step = state_.step;
      }
      sample_monitors(false);
      progress.update(stage.name, state_.step, state_.time);
      if (done) {
        std::ostringstream o;
        o << "stage '" << stage.name << "' met its stop rule after " << taken << " steps (residual "
          << mechanics_->stats().residual << ", kinetic energy " << mechanics_->stats().kinetic_energy
          << " J)";
        progress.note(o.str());
        break;
      }
    }
    if (moves && !mechanics_->converged() && (stage.stop.residual || stage.stop.kinetic_energy)) {
      std::ostringstream o;
      o << "stage '" << stage.name << "' ran its " << taken
        << " steps without meeting its stop rule (residual " << mechanics_->stats().residual
        << ")";
      progress.note("note: " + o.str());
    }
    summary_steps.push_back(taken);
    if (last_frame_step != state_.step) {  // every stage ends with a frame
      write_frame();
      last_frame_step = state_.step;
    }
    if (mechanics_) mechanics_->end_stage(s);
  }
  sample_monitors(true);
  if (fracture_) writer.write_links(fracture_->link_table());
  progress.finish(state_.step, state_.time);

  RunSummary summary;
  summary.steps = state_.step;
  summary.time = state_.time;
  summary.frames = writer.frames();
  summary.stage_steps = summary_steps;
  writer.close();
  summary.result = options.out_dir / "run.h5";
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return summary;
}

}  // namespace htmsph
