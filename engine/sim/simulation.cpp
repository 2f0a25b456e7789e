#include "engine/sim/simulation.hpp"

#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "engine/geometry/domain.hpp"
#include "engine/io/result_file.hpp"
#include "engine/sim/assemble.hpp"
#include "engine/sim/checkpointing.hpp"
#include "engine/sim/active_coupling.hpp"
#include "engine/sim/fracture.hpp"
#include "engine/sim/guards.hpp"
#include "engine/sim/mechanics.hpp"
#include "engine/sim/output.hpp"
#include "engine/sim/progress.hpp"
#include "engine/sim/run_error.hpp"
#include "engine/sim/seepage.hpp"
#include "engine/sim/thermal.hpp"
#include "engine/sim/time_step.hpp"
#include "engine/version.hpp"
#include "kernels/simd.hpp"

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
  if (scene.discretisation.link_precision == Precision::float32) m.precision += ", float link data";
  m.simd = std::string(simd_instruction_set());
  return m;
}

}  // namespace

Simulation::Simulation(Scene scene, bool build_particles, const LinkBuilder& links)
    : scene_(std::move(scene)) {
  if (build_particles) {
    state_.particles = discretise(scene_, state_.groups);
    state_.particles.allocate(fields_needed(scene_.physics));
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
    if (scene_.physics.mechanics) {
      mechanics_scene_ = mechanics_view(scene_);
      mechanics_ = std::make_unique<MechanicsModel>(mechanics_scene_, state_);
    }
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

void Simulation::scale_capacities(double heat, double seepage) {
  for (const double f : {heat, seepage}) {
    if (!(std::isfinite(f) && f > 0)) {
      throw std::invalid_argument("Simulation::scale_capacities: a factor must be finite and > 0");
    }
  }
  if (thermal_) thermal_->scale_capacity(heat);
  if (seepage_) seepage_->scale_capacity(seepage);
}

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

  // A resume restores the whole state before anything is written.
  RunPosition pos;
  const bool resuming = options.resume != nullptr;
  if (resuming) {
    require_same_scene(scene_, *options.resume, options.out_dir / "checkpoints");
    pos = restore(*options.resume);
  }
  StabilityGuard guard(scene_, state_,
                       mechanics_ ? mechanics_->constants() : std::vector<ElasticConstants>{},
                       mechanics_ ? &mechanics_->coupling_stress() : nullptr);
  if (resuming) {
    guard.load(pos.guard, mechanics_ ? mechanics_->stats().work : 0.0,
               mechanics_ ? mechanics_->stats().coupling_work : 0.0);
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

  std::unique_ptr<ResultWriter> result;
  std::vector<MonitorProbe> probes;
  const SphKernel probe_kernel = sph_kernel_of(scene_.discretisation);
  try {
    result = std::make_unique<ResultWriter>(options.out_dir, meta_of(scene_, threads),
                                            state_.particles, state_.groups,
                                            resuming ? &pos.result : nullptr);
    for (const Monitor& m : scene_.monitors) {
      probes.push_back(resolve_monitor(m, state_.particles, &probe_kernel));
      result->add_monitor(probes.back().name, probes.back().columns);
    }
    result->finish_resume();
    // A new run into a directory replaces the previous run: its checkpoints go with its
    // run.h5, so that a later resume cannot take them up.
    if (!resuming) remove_checkpoints(options.out_dir);
  } catch (const ResultFileError& e) {
    if (!resuming) throw;
    // The result file a checkpoint continues is missing, damaged or older than it: the
    // directory given to resume is the bad input. Its files stay as they were.
    throw CheckpointError(std::string(e.what()) + " (the run directory's result file does not "
                                                  "hold what its checkpoint counts)",
                          false);
  }
  ResultWriter& writer = *result;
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
  auto frame_scalars = [&] {
    std::vector<FrameScalar> scalars;
    if (fracture_) {
      const FractureStats& f = fracture_->stats();
      scalars = {{"broken_links", static_cast<double>(f.broken)},
                 {"broken_tension", static_cast<double>(f.tension)},
                 {"broken_shear", static_cast<double>(f.shear)},
                 {"released_links", static_cast<double>(f.released)}};
    }
    // The energy balance's latest relative excess (docs/CHECKPOINT.md, "Stability guards").
    if (mechanics_ && guard.has_excess()) {
      scalars.push_back({"energy_excess", guard.excess_last()});
    }
    return scalars;
  };
  std::int64_t last_frame_step = resuming ? pos.last_frame_step : state_.step;
  auto write_frame = [&] {
    const auto cols = frame_columns(state_.particles, frame_fields, &frame_scratch);
    writer.write_frame(state_.step, state_.time, cols, frame_scalars());
    last_frame_step = state_.step;
  };
  // The last state that passed the interval guards, as a frame: written when a later step
  // diverges and no frame newer than it was written.
  struct GoodFrame {
    std::int64_t step = -1;
    double time = 0;
    std::vector<std::vector<double>> data;
    std::vector<std::string> names;
    std::vector<std::size_t> columns;
    std::vector<FrameScalar> scalars;
  } good;
  auto keep_good_frame = [&] {
    const auto cols = frame_columns(state_.particles, frame_fields, &frame_scratch);
    good.step = state_.step;
    good.time = state_.time;
    good.scalars = frame_scalars();
    good.data.clear();
    good.names.clear();
    good.columns.clear();
    for (const FrameColumns& c : cols) {
      good.names.push_back(c.name);
      good.columns.push_back(c.columns.size());
      for (const auto& col : c.columns) good.data.emplace_back(col.begin(), col.end());
    }
  };
  auto write_good_frame = [&] {
    if (good.step <= last_frame_step) return;
    std::vector<FrameColumns> cols;
    std::size_t at = 0;
    for (std::size_t f = 0; f < good.names.size(); ++f) {
      FrameColumns c{good.names[f], {}};
      for (std::size_t j = 0; j < good.columns[f]; ++j, ++at) {
        c.columns.emplace_back(good.data[at].data(), good.data[at].size());
      }
      cols.push_back(std::move(c));
    }
    writer.write_frame(good.step, good.time, cols, good.scalars);
    last_frame_step = good.step;
  };

  std::vector<std::int64_t> last_sampled =
      resuming ? pos.last_sampled : std::vector<std::int64_t>(probes.size(), -1);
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
  std::vector<std::int64_t> summary_steps = resuming ? pos.stage_steps : std::vector<std::int64_t>{};

  // Checkpoints: due every [checkpoint] every_steps steps or every_wall seconds, written at
  // the next step boundary that is not a stage's last step (or before the next stage).
  const CheckpointOptions& cko = scene_.checkpoint;
  auto last_checkpoint_wall = std::chrono::steady_clock::now();
  bool checkpoint_due = false;
  RunSummary summary;
  auto stop_requested = [&] {
    return options.stop != nullptr && options.stop->load(std::memory_order_relaxed) != 0;
  };
  auto write_checkpoint_at = [&](std::size_t stage, std::int64_t stage_step) {
    RunPosition at;
    at.stage = stage;
    at.stage_step = stage_step;
    at.last_frame_step = last_frame_step;
    at.last_sampled = last_sampled;
    at.stage_steps = summary_steps;
    at.result.frames = writer.frames();
    for (const MonitorProbe& p : probes) {
      at.result.monitor_rows.emplace_back(p.name, writer.monitor_rows(p.name));
    }
    at.guard = guard.save();
    writer.flush();  // the result file on disk holds all the checkpoint counts
    std::error_code ec;
    std::filesystem::create_directories(options.out_dir / "checkpoints", ec);
    const std::filesystem::path file = checkpoint_path(options.out_dir, state_.step);
    write_checkpoint(file, capture(at));
    prune_checkpoints(options.out_dir, cko.keep);
    ++summary.checkpoints;
    summary.checkpoint = file;
    checkpoint_due = false;
    last_checkpoint_wall = std::chrono::steady_clock::now();
  };
  auto note_due = [&] {
    if (cko.every_steps > 0 && state_.step % cko.every_steps == 0) checkpoint_due = true;
    if (cko.every_wall &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint_wall)
                .count() >= *cko.every_wall) {
      checkpoint_due = true;
    }
  };
  // Stopped by a signal: checkpoint, the current state as a frame, the monitors, the links.
  auto stop_here = [&](std::size_t stage, std::int64_t stage_step) {
    write_checkpoint_at(stage, stage_step);
    if (last_frame_step != state_.step) write_frame();
    sample_monitors(true);
    if (fracture_) writer.write_links(fracture_->link_table());
    std::ostringstream o;
    o << "stopped at step " << state_.step << " on request; resume with --resume "
      << options.out_dir.string() << " (" << summary.checkpoint.filename().string() << ")";
    progress.note(o.str());
    summary.stopped = true;
  };
  double guard_seconds = 0;

  if (resuming) {
    std::ostringstream o;
    o << "resumed at step " << state_.step << " (t = " << state_.time << " s), stage "
      << pos.stage + 1 << " step " << pos.stage_step << "; " << pos.result.frames
      << " frames kept";
    progress.note(o.str());
  } else {
    write_frame();
    sample_monitors(true);
  }

  try {
    for (std::size_t s = resuming ? pos.stage : 0; s < scene_.stages.size() && !summary.stopped;
         ++s) {
      const Stage& stage = scene_.stages[s];
      const StagePlan& plan = plans[s];
      const bool mid_stage = resuming && s == pos.stage && pos.stage_step > 0;
      {
        std::ostringstream o;
        o << "stage " << s + 1 << "/" << scene_.stages.size() << " '" << stage.name << "': "
          << plan.steps << " steps of " << plan.dt << " s (" << plan.governed_by << ")";
        progress.note(o.str());
      }
      const std::int64_t frame_every = stage.output_every.value_or(scene_.output.every);
      const std::uint32_t physics = stage_physics(scene_, s);
      const bool moves = mechanics_ && (physics & physics_mechanics) != 0;
      if (!mid_stage) {  // a resumed stage has begun: its state is the checkpoint's
        if (mechanics_) mechanics_->begin_stage(s);
        if (seepage_) seepage_->begin_stage(s);  // after the stage's excavation
        if (thermal_) thermal_->begin_stage(s);
        guard.begin_stage(s, mechanics_ ? mechanics_->stats().work : 0.0,
                          mechanics_ ? mechanics_->stats().coupling_work : 0.0);
        if (!stage.excavate.empty()) {  // nearest particles may have left the rock
          for (std::size_t m = 0; m < probes.size(); ++m) {
            probes[m] = resolve_monitor(scene_.monitors[m], state_.particles, &probe_kernel);
          }
        }
      }
      std::int64_t taken = mid_stage ? pos.stage_step : 0;
      for (std::int64_t k = taken; k < plan.steps; ++k) {
        const double dt = (k + 1 == plan.steps) ? plan.last_dt : plan.dt;
        graph_.run(StepContext{state_.step, state_.time, dt, physics});
        ++taken;
        {
          const auto g0 = std::chrono::steady_clock::now();
          guard.check_step(state_.step);
          if (guard.interval_due(state_.step)) {
            const MechanicsStats* ms = moves ? &mechanics_->stats() : nullptr;
            guard.check_interval(state_.step, moves, ms ? ms->kinetic_energy : 0.0,
                                 ms ? ms->work : 0.0, ms ? ms->coupling_work : 0.0);
            keep_good_frame();
          }
          guard_seconds +=
              std::chrono::duration<double>(std::chrono::steady_clock::now() - g0).count();
        }
        const bool done = moves && mechanics_->converged();
        if ((k + 1) % frame_every == 0 && !done) write_frame();
        sample_monitors(false);
        progress.update(stage.name, state_.step, state_.time);
        note_due();
        if (options.after_step) options.after_step();
        if (done) {
          std::ostringstream o;
          o << "stage '" << stage.name << "' met its stop rule after " << taken
            << " steps (residual " << mechanics_->stats().residual << ", kinetic energy "
            << mechanics_->stats().kinetic_energy << " J)";
          progress.note(o.str());
          break;
        }
        if (k + 1 < plan.steps) {  // a step boundary inside the stage
          if (stop_requested()) {
            stop_here(s, taken);
            break;
          }
          if (checkpoint_due) write_checkpoint_at(s, taken);
        }
      }
      if (summary.stopped) break;
      if (moves && !mechanics_->converged() &&
          (stage.stop.residual || stage.stop.kinetic_energy)) {
        std::ostringstream o;
        o << "stage '" << stage.name << "' ran its " << taken
          << " steps without meeting its stop rule (residual " << mechanics_->stats().residual
          << ")";
        progress.note("note: " + o.str());
      }
      summary_steps.push_back(taken);
      if (last_frame_step != state_.step) write_frame();  // every stage ends with a frame
      if (mechanics_) mechanics_->end_stage(s);
      if (seepage_ && moves) seepage_->end_moving_stage();
      if (stage.zero_displacement) {  // F is reset: no strain rate from the reset
        if (seepage_) seepage_->restart_coupling_history();
        if (thermal_) thermal_->remember_coupling_state();
      }
      if (s + 1 < scene_.stages.size()) {  // before the next stage begins
        if (stop_requested()) {
          stop_here(s + 1, 0);
          break;
        }
        if (checkpoint_due) write_checkpoint_at(s + 1, 0);
      }
    }
  } catch (const RunError&) {
    write_good_frame();  // the last state that passed the guards, if no frame holds it
    throw;
  }
  if (!summary.stopped) {
    sample_monitors(true);
    if (fracture_) writer.write_links(fracture_->link_table());
    progress.finish(state_.step, state_.time);
  }
  {
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    std::ostringstream o;
    o << "stability guards: " << guard_seconds * 1e3 << " ms ("
      << (wall > 0 ? 100 * guard_seconds / wall : 0.0) << "% of the run)";
    if (guard.balance_checks() > 0) {
      o << "; energy balance: largest excess of energy over work " << guard.excess_max()
        << " of the energies' scale (below 0: dissipated)";
    }
    progress.note(o.str());
    // The implicit and steady solves' work over the run (docs/HEAT.md, "Solvers").
    std::ostringstream c;
    if (thermal_ && thermal_->stats().updates > 0) {
      c << "heat: " << thermal_->stats().updates << " updates, "
        << thermal_->stats().total_iterations << " CG iterations";
      if (thermal_->stats().total_substeps > 0) {
        c << ", " << thermal_->stats().total_substeps << " advection substeps";
      }
    }
    if (seepage_ && seepage_->stats().updates > 0) {
      c << (c.tellp() > 0 ? "; " : "") << "seepage: " << seepage_->stats().updates
        << " updates, " << seepage_->stats().total_iterations << " CG iterations";
    }
    if (c.tellp() > 0) progress.note(c.str());
  }

  summary.steps = state_.step;
  summary.time = state_.time;
  summary.frames = writer.frames();
  summary.stage_steps = summary_steps;
  summary.guard_seconds = guard_seconds;
  summary.energy_excess_max = guard.excess_max();
  summary.energy_excess_last = guard.excess_last();
  writer.close();
  summary.result = options.out_dir / "run.h5";
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return summary;
}

}  // namespace htmsph
