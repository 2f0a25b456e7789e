// Simulation::run: the stage loop and its parts (the result file and frame log, the
// checkpoint clock, the stability guards, a stop on request, the closing notes).
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <chrono>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>
#include <system_error>

#include "engine/io/result_file.hpp"
#include "engine/sim/assemble.hpp"
#include "engine/sim/checkpointing.hpp"
#include "engine/sim/field_audit.hpp"
#include "engine/sim/fracture.hpp"
#include "engine/sim/frame_log.hpp"
#include "engine/sim/guards.hpp"
#include "engine/sim/mechanics/mechanics_model.hpp"
#include "engine/sim/output.hpp"
#include "engine/sim/progress.hpp"
#include "engine/sim/run_error.hpp"
#include "engine/sim/seepage.hpp"
#include "engine/sim/simulation.hpp"
#include "engine/sim/thermal.hpp"
#include "engine/sim/time_step.hpp"
#include "engine/version.hpp"
#include "kernels/simd.hpp"

namespace htmsph {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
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

/// Checkpoints are due every [checkpoint] every_steps steps or every_wall seconds; they are
/// written at the next step boundary that is not a stage's last step (or before the next
/// stage).
class CheckpointClock {
 public:
  explicit CheckpointClock(const CheckpointOptions& o) : options_(o), last_(Clock::now()) {}
  void note_step(std::int64_t step) {
    if (options_.every_steps > 0 && step % options_.every_steps == 0) due_ = true;
    if (options_.every_wall && seconds_since(last_) >= *options_.every_wall) due_ = true;
  }
  [[nodiscard]] bool due() const { return due_; }
  void written() {
    due_ = false;
    last_ = Clock::now();
  }

 private:
  const CheckpointOptions& options_;
  Clock::time_point last_;
  bool due_ = false;
};

}  // namespace

/// The state of one run(): what its parts share.
struct Simulation::Run {
  const RunOptions& options;
  Clock::time_point wall_start = Clock::now();
  std::vector<StagePlan> plans;
  RunPosition pos;
  bool resuming = false;
  std::optional<StabilityGuard> guard;
  std::ostringstream null_stream;
  std::optional<Progress> progress;
  std::unique_ptr<ResultWriter> writer;
  std::optional<FrameLog> frames;
  std::vector<std::int64_t> stage_steps;
  std::optional<CheckpointClock> clock;
  std::vector<std::filesystem::path> default_checkpoints;  // written by the default interval
  RunSummary summary;
  double guard_seconds = 0;

  explicit Run(const RunOptions& o) : options(o) {}
  [[nodiscard]] bool stop_requested() const {
    return options.stop != nullptr && options.stop->load(std::memory_order_relaxed) != 0;
  }
};

RunSummary Simulation::run(const RunOptions& options) {
  Run r(options);
  const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
  // Plan every stage first, so that a refused time step stops the run before it writes.
  std::int64_t total_steps = 0;
  for (std::size_t s = 0; s < scene_.stages.size(); ++s) {
    r.plans.push_back(plan_stage(scene_, s));
    total_steps += r.plans.back().steps;
  }
  // A resume restores the whole state before anything is written.
  r.resuming = options.resume != nullptr;
  if (r.resuming) {
    require_same_scene(scene_, *options.resume, options.out_dir / "checkpoints");
    r.pos = restore(*options.resume);
  }
  begin_run(r, threads, total_steps);

  try {
    for (std::size_t s = r.resuming ? r.pos.stage : 0;
         s < scene_.stages.size() && !r.summary.stopped; ++s) {
      run_stage(r, s);
    }
  } catch (const RunError&) {
    r.frames->write_good_frame();  // the last state that passed the guards, if no frame holds it
    throw;
  }
  if (!r.summary.stopped) {
    r.frames->sample_monitors(true);
    if (fracture_) r.writer->write_links(fracture_->link_table());
    r.writer->mark_finished(state_.step);
    r.progress->finish(state_.step, state_.time);
    // The default interval's checkpoints guard a run that is killed; a finished run has no
    // use for those it wrote (those the scene asks for, or a resume started from, stay).
    std::error_code ec;
    for (const auto& file : r.default_checkpoints) std::filesystem::remove(file, ec);
  }
  report_totals(r);

  RunSummary& summary = r.summary;
  summary.steps = state_.step;
  summary.time = state_.time;
  summary.frames = r.writer->frames();
  summary.stage_steps = r.stage_steps;
  summary.guard_seconds = r.guard_seconds;
  summary.energy_excess_max = r.guard->excess_max();
  summary.energy_excess_last = r.guard->excess_last();
  r.writer->close();
  summary.result = options.out_dir / "run.h5";
  summary.wall_seconds = seconds_since(r.wall_start);
  return summary;
}

void Simulation::begin_run(Run& r, int threads, std::int64_t total_steps) {
  const RunOptions& options = r.options;
  r.guard.emplace(scene_, state_,
                  mechanics_ ? mechanics_->constants() : std::vector<ElasticConstants>{},
                  mechanics_ ? &mechanics_->coupling_stress() : nullptr);
  if (r.resuming) {
    r.guard->load(r.pos.guard, mechanics_ ? mechanics_->stats().work : 0.0,
                  mechanics_ ? mechanics_->stats().coupling_work : 0.0);
  }
  std::ostream& log = options.log ? *options.log : r.null_stream;
  r.progress.emplace(log, options.terminal && options.log != nullptr, total_steps);
  {
    std::ostringstream head;
    head << "htmsph " << version() << " (" << git_revision() << "): " << state_.particles.n
         << " particles, " << state_.links.size() << " links, " << threads << " thread"
         << (threads == 1 ? "" : "s");
    r.progress->note(head.str());
    for (const auto& n : notes_) r.progress->note("note: " + n);
  }
  open_result(r, threads);
  r.stage_steps = r.resuming ? r.pos.stage_steps : std::vector<std::int64_t>{};
  r.clock.emplace(scene_.checkpoint);
  if (r.resuming) {
    std::ostringstream o;
    o << "resumed at step " << state_.step << " (t = " << state_.time << " s), stage "
      << r.pos.stage + 1 << " step " << r.pos.stage_step << "; " << r.pos.result.frames
      << " frames kept";
    r.progress->note(o.str());
  } else {
    r.frames->write_frame();
    r.frames->sample_monitors(true);
  }
}

void Simulation::open_result(Run& r, int threads) {
  const RunOptions& options = r.options;
  std::vector<MonitorProbe> probes;
  const SphKernel probe_kernel = sph_kernel_of(scene_.discretisation);
  try {
    r.writer = std::make_unique<ResultWriter>(options.out_dir, meta_of(scene_, threads),
                                              state_.particles, state_.groups,
                                              r.resuming ? &r.pos.result : nullptr);
    for (const Monitor& m : scene_.monitors) {
      probes.push_back(resolve_monitor(m, state_.particles, &probe_kernel));
      r.writer->add_monitor(probes.back().name, probes.back().columns, probes.back().units);
    }
    r.writer->finish_resume();
    // A new run into a directory replaces the previous run: its checkpoints go with its
    // run.h5, so that a later resume cannot take them up.
    if (!r.resuming) remove_checkpoints(options.out_dir);
  } catch (const ResultFileError& e) {
    if (!r.resuming) throw;
    // The result file a checkpoint continues is missing, damaged or older than it: the
    // directory given to resume is the bad input. Its files stay as they were.
    throw CheckpointError(std::string(e.what()) + " (the run directory's result file does not "
                                                  "hold what its checkpoint counts)",
                          false);
  }
  const std::size_t monitors = probes.size();
  r.frames.emplace(*r.writer, scene_, state_, std::move(probes),
                   r.resuming ? r.pos.last_frame_step : state_.step,
                   r.resuming ? r.pos.last_sampled : std::vector<std::int64_t>(monitors, -1),
                   [this, &r] { return frame_scalars(r); });
}

std::vector<FrameScalar> Simulation::frame_scalars(const Run& r) const {
  std::vector<FrameScalar> scalars;
  if (fracture_) {
    const FractureStats& f = fracture_->stats();
    scalars = {{"broken_links", static_cast<double>(f.broken)},
               {"broken_tension", static_cast<double>(f.tension)},
               {"broken_shear", static_cast<double>(f.shear)},
               {"released_links", static_cast<double>(f.released)}};
  }
  // Each diffusion field's own clock (the time mapping of docs/SEEPAGE.md): the time its
  // updates have advanced, which under subcycling differs from the frame's step time.
  if (seepage_) scalars.push_back({"seepage_time", seepage_->stats().time});
  if (thermal_) scalars.push_back({"heat_time", thermal_->stats().time});
  // The energy balance's latest relative excess (docs/CHECKPOINT.md, "Stability guards").
  if (mechanics_ && r.guard->has_excess()) {
    scalars.push_back({"energy_excess", r.guard->excess_last()});
  }
  return scalars;
}

void Simulation::begin_stage(Run& r, std::size_t s) {
  rehold_ = false;  // the models hold this stage's values now
  if (mechanics_) mechanics_->begin_stage(s);
  if (seepage_) seepage_->begin_stage(s);  // after the stage's excavation
  if (thermal_) thermal_->begin_stage(s);
  r.guard->begin_stage(s, mechanics_ ? mechanics_->stats().work : 0.0,
                       mechanics_ ? mechanics_->stats().coupling_work : 0.0);
  // nearest particles may have left the rock
  if (!scene_.stages[s].excavate.empty()) r.frames->resolve_monitors();
}

void Simulation::hold_fixed(std::size_t s) {
  if (seepage_) seepage_->hold_fixed(s);
  if (thermal_) thermal_->hold_fixed(s);
}

void Simulation::run_stage(Run& r, std::size_t s) {
  const Stage& stage = scene_.stages[s];
  const StagePlan& plan = r.plans[s];
  const bool mid_stage = r.resuming && s == r.pos.stage && r.pos.stage_step > 0;
  {
    std::ostringstream o;
    o << "stage " << s + 1 << "/" << scene_.stages.size() << " '" << stage.name << "': "
      << plan.steps << " steps of " << plan.dt << " s (" << plan.governed_by << ")";
    r.progress->note(o.str());
  }
  const std::int64_t frame_every = stage.output_every.value_or(scene_.output.every);
  const std::uint32_t physics = stage_physics(scene_, s);
  const bool moves = mechanics_ && (physics & physics_mechanics) != 0;
  if (!mid_stage) begin_stage(r, s);  // a resumed stage has begun: its state is the checkpoint's
  std::int64_t taken = mid_stage ? r.pos.stage_step : 0;
  // The progress line's estimate follows the residual where a stop rule can end the stage.
  const double target = moves && stage.stop.residual ? *stage.stop.residual : 0.0;
  r.progress->begin_stage(state_.step - taken, plan.steps, target);
  for (std::int64_t k = taken; k < plan.steps; ++k) {
    const double dt = (k + 1 == plan.steps) ? plan.last_dt : plan.dt;
    StepContext step{state_.step, state_.time, dt, physics};
    step.stage = s;
    step.stage_step = k;
    step.stage_steps = plan.steps;
    step.subcycle = subcycles(stage.kind);
    if (rehold_) {  // an embedding program had control since the last step
      rehold_ = false;
      hold_fixed(s);
    }
    if (audit_) {
      FieldAudit audit(state_);
      auto audited = [&](const KernelNode& n) { return audit_only_.empty() || n.name == audit_only_; };
      graph_.run_serial(step, [&](const KernelNode& n) { if (audited(n)) audit.before(n); },
                        [&](const KernelNode& n) { if (audited(n)) audit.after(n); });
    } else {
      graph_.run(step);
    }
    ++taken;
    check_guards(r, moves);
    const bool done = moves && mechanics_->converged();
    if ((k + 1) % frame_every == 0 && !done) r.frames->write_frame();
    r.frames->sample_monitors(false);
    r.progress->update(stage.name, state_.step, state_.time,
                       target > 0 ? mechanics_->stats().residual : 0.0);
    r.clock->note_step(state_.step);
    status_.stage = s;
    status_.stage_step = taken;
    status_.stage_steps = plan.steps;
    status_.dt = dt;
    status_.residual.reset();
    if (moves && (stage.stop.residual || stage.stop.kinetic_energy)) {
      status_.residual = mechanics_->stats().residual;
    }
    if (r.options.after_step) r.options.after_step();
    if (done) {
      std::ostringstream o;
      o << "stage '" << stage.name << "' met its stop rule after " << taken
        << " steps (residual " << mechanics_->stats().residual << ", kinetic energy "
        << mechanics_->stats().kinetic_energy << " J)";
      r.progress->note(o.str());
      break;
    }
    if (k + 1 < plan.steps && step_boundary(r, s, taken)) return;  // stopped
  }
  if (moves && !mechanics_->converged() && (stage.stop.residual || stage.stop.kinetic_energy)) {
    std::ostringstream o;
    o << "stage '" << stage.name << "' ran its " << taken
      << " steps without meeting its stop rule (residual " << mechanics_->stats().residual << ")";
    r.progress->note("note: " + o.str());
  }
  end_stage(r, s, taken, moves);
}

void Simulation::end_stage(Run& r, std::size_t s, std::int64_t taken, bool moves) {
  r.stage_steps.push_back(taken);
  r.progress->end_stage(state_.step);
  r.frames->write_frame_if_new();  // every stage ends with a frame
  if (mechanics_) mechanics_->end_stage(s);
  if (seepage_ && moves) seepage_->end_moving_stage();
  if (scene_.stages[s].zero_displacement) {  // F is reset: no strain rate from the reset
    if (seepage_) seepage_->restart_coupling_history();
    if (thermal_) thermal_->remember_coupling_state();
  }
  if (s + 1 < scene_.stages.size()) step_boundary(r, s + 1, 0);  // before the next stage
}

void Simulation::check_guards(Run& r, bool moves) {
  const auto g0 = Clock::now();
  r.guard->check_step(state_.step);
  if (r.guard->interval_due(state_.step)) {
    const MechanicsStats* ms = moves ? &mechanics_->stats() : nullptr;
    r.guard->check_interval(state_.step, moves, ms ? ms->kinetic_energy : 0.0,
                            ms ? ms->work : 0.0, ms ? ms->coupling_work : 0.0);
    r.frames->keep_good_frame();
  }
  r.guard_seconds += seconds_since(g0);
}

bool Simulation::step_boundary(Run& r, std::size_t stage, std::int64_t stage_step) {
  if (r.stop_requested()) {
    stop_here(r, stage, stage_step);
    return true;
  }
  if (r.clock->due()) write_checkpoint_at(r, stage, stage_step);
  return false;
}

void Simulation::write_checkpoint_at(Run& r, std::size_t stage, std::int64_t stage_step) {
  RunPosition at;
  at.stage = stage;
  at.stage_step = stage_step;
  at.last_frame_step = r.frames->last_frame_step();
  at.last_sampled = r.frames->last_sampled();
  at.stage_steps = r.stage_steps;
  at.result.frames = r.writer->frames();
  for (const MonitorProbe& p : r.frames->probes()) {
    at.result.monitor_rows.emplace_back(p.name, r.writer->monitor_rows(p.name));
  }
  at.guard = r.guard->save();
  r.writer->flush();  // the result file on disk holds all the checkpoint counts
  std::error_code ec;
  std::filesystem::create_directories(r.options.out_dir / "checkpoints", ec);
  const std::filesystem::path file = checkpoint_path(r.options.out_dir, state_.step);
  write_checkpoint(file, capture(at));
  const CheckpointOptions& ck = scene_.checkpoint;
  if (ck.wall_defaulted && ck.every_steps == 0 && !r.stop_requested()) {
    r.default_checkpoints.push_back(file);
  }
  prune_checkpoints(r.options.out_dir, ck.keep);
  ++r.summary.checkpoints;
  r.summary.checkpoint = file;
  r.clock->written();
}

void Simulation::stop_here(Run& r, std::size_t stage, std::int64_t stage_step) {
  // Stopped by a signal: checkpoint, the current state as a frame, the monitors, the links.
  if (r.options.stop_checkpoint) write_checkpoint_at(r, stage, stage_step);
  r.frames->write_frame_if_new();
  r.frames->sample_monitors(true);
  if (fracture_) r.writer->write_links(fracture_->link_table());
  std::ostringstream o;
  o << "stopped at step " << state_.step << " on request";
  if (r.options.stop_checkpoint) {
    o << "; resume with --resume " << r.options.out_dir.string() << " ("
      << r.summary.checkpoint.filename().string() << ")";
  } else {
    o << " without a checkpoint";
  }
  r.progress->note(o.str());
  r.summary.stopped = true;
}

void Simulation::report_totals(Run& r) const {
  const double wall = seconds_since(r.wall_start);
  std::ostringstream o;
  o << "stability guards: " << r.guard_seconds * 1e3 << " ms ("
    << (wall > 0 ? 100 * r.guard_seconds / wall : 0.0) << "% of the run)";
  if (r.guard->balance_checks() > 0) {
    o << "; energy balance: largest excess of energy over work " << r.guard->excess_max()
      << " of the energies' scale (below 0: dissipated)";
  }
  r.progress->note(o.str());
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
  if (c.tellp() > 0) r.progress->note(c.str());
}

}  // namespace htmsph
