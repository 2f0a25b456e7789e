#include "engine/capi/embedded.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "engine/io/result_file.hpp"
#include "engine/links/links.hpp"
#include "engine/sim/output.hpp"
#include "engine/sim/seepage.hpp"
#include "engine/sim/thermal.hpp"

namespace htmsph {

namespace {

constexpr std::int64_t kNoStep = std::numeric_limits<std::int64_t>::max();
constexpr double kNoTime = std::numeric_limits<double>::infinity();

/// The particle arrays behind a field name, in the result file's column order.
/// The components of field `name` (the multi-component ones are Particles' blocks).
std::vector<std::span<double>> arrays_of(Particles& p, const std::string& name) {
  if (name == "u") return {p.ux, p.uy};
  if (name == "v") return {p.vx, p.vy};
  if (name == "sigma") return {p.sxx, p.syy, p.sxy, p.szz};
  if (name == "p") return {p.p};
  if (name == "T") return {p.T};
  if (name == "D") return {p.D};
  if (name == "vw") return {p.vwx, p.vwy};
  if (name == "kappa") return {p.kappa};
  if (name == "X") return {p.X, p.Y};
  if (name == "volume") return {p.volume};
  return {};
}

const std::vector<std::string>& known_fields() {
  static const std::vector<std::string> names{"u", "v", "sigma", "p", "T", "D",
                                              "vw", "kappa", "X", "volume"};
  return names;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : " ") + n;
  return out.empty() ? std::string("none") : out;
}

bool held(Particles& p, const std::vector<std::span<double>>& arrays) {
  if (arrays.empty()) return false;
  for (const auto a : arrays) {
    if (a.size() != p.n) return false;
  }
  return true;
}

}  // namespace

EmbeddedRun::EmbeddedRun(Scene scene, EmbedOptions options)
    : sim_(std::make_unique<Simulation>(std::move(scene))),
      options_(std::move(options)),
      result_(options_.out_dir / "run.h5") {
  const Particles& p = sim_->state().particles;
  const SphKernel kernel = sph_kernel_of(sim_->scene().discretisation);
  for (const Monitor& m : sim_->scene().monitors) {
    monitors_.push_back({m.name, resolve_monitor(m, p, &kernel).columns});
  }
  if (!sim_->scene().stages.empty()) status_.stage_name = sim_->scene().stages.front().name;
}

EmbeddedRun::~EmbeddedRun() {
  try {
    close(true);
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor reports nothing
  }
}

void EmbeddedRun::request_stop(bool checkpoint) {
  if (phase_ != Phase::running && phase_ != Phase::paused) return;
  cancel_ = true;
  stop_.store(1);
  if (phase_ == Phase::paused) {  // the worker reads the options again only once woken
    run_options_.stop_checkpoint = checkpoint;
    phase_ = Phase::running;
    cv_.notify_all();
  }
}

void EmbeddedRun::close(bool checkpoint) {
  std::unique_lock lock(mutex_);
  if (closed_) return;
  closed_ = true;
  request_stop(checkpoint);
  cv_.wait(lock, [&] { return phase_ == Phase::idle || phase_ == Phase::done; });
  lock.unlock();
  if (worker_.joinable()) worker_.join();
  lock.lock();
  if (error_) rethrow_failure(lock);
}

bool EmbeddedRun::reached(std::int64_t target_step, double target_time) const {
  const SimState& s = sim_->state();
  if (s.step >= target_step) return true;
  if (target_time != kNoTime) {
    const double tol = 1e-12 * std::max(1.0, std::fabs(target_time));
    if (s.time >= target_time - tol) return true;
  }
  return false;
}

void EmbeddedRun::after_step() {
  std::unique_lock lock(mutex_);
  const StepStatus& st = sim_->step_status();
  status_.step = sim_->state().step;
  status_.time = sim_->state().time;
  status_.stage = st.stage;
  status_.stage_name = sim_->scene().stages[st.stage].name;
  status_.stage_step = st.stage_step;
  status_.stage_steps = st.stage_steps;
  status_.dt = st.dt;
  status_.residual = st.residual;
  if (cancel_ || !reached(target_step_, target_time_)) return;
  phase_ = Phase::paused;
  cv_.notify_all();
  cv_.wait(lock, [&] { return phase_ != Phase::paused; });
  // The program had control: it may have written over held values, which the next step
  // holds again. cancel_: stop_ is set, and the run ends at this step boundary.
  sim_->hold_fixed_values();
}

void EmbeddedRun::rethrow_failure(std::unique_lock<std::mutex>& lock) {
  std::exception_ptr e = std::exchange(error_, nullptr);
  failed_ = true;
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& ex) {
    failure_ = ex.what();
  } catch (...) {
    failure_ = "unknown error";
  }
  lock.unlock();
  std::rethrow_exception(e);
}

bool EmbeddedRun::advance_to(std::int64_t target_step, double target_time,
                             const AdvanceHooks& hooks) {
  std::unique_lock lock(mutex_);
  if (failed_) throw EmbedStateError("the run failed earlier: " + failure_);
  if (phase_ == Phase::done && summary_.stopped) {
    throw EmbedStateError("the run was stopped at step " + std::to_string(summary_.steps) +
                          (summary_.checkpoint.empty()
                               ? std::string(" without a checkpoint")
                               : "; htmsph run --resume " + options_.out_dir.string() +
                                     " goes on from its checkpoint"));
  }
  if (phase_ == Phase::done) {
    throw EmbedStateError("the run has ended (step " + std::to_string(sim_->state().step) +
                          ", t = " + std::to_string(sim_->state().time) + " s)");
  }
  if (closed_) throw EmbedStateError("the run was closed before it began");
  target_step_ = target_step;
  target_time_ = target_time;
  if (reached(target_step, target_time)) return true;
  if (phase_ == Phase::idle) {
    phase_ = Phase::running;
    run_options_.out_dir = options_.out_dir;
    run_options_.threads = options_.threads;
    run_options_.log = options_.log;
    run_options_.stop = &stop_;
    run_options_.after_step = [this] { after_step(); };
    worker_ = std::thread([this] {
      RunSummary summary;
      std::exception_ptr error;
      try {
        summary = sim_->run(run_options_);
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard done_lock(mutex_);
      summary_ = std::move(summary);
      error_ = error;
      status_.step = sim_->state().step;
      status_.time = sim_->state().time;
      phase_ = Phase::done;
      cv_.notify_all();
    });
  } else {
    phase_ = Phase::running;
    cv_.notify_all();
  }
  const auto ready = [&] { return phase_ == Phase::paused || phase_ == Phase::done; };
  bool interrupted = false;
  if (!hooks.interrupted) {
    cv_.wait(lock, ready);
  } else {
    while (!cv_.wait_for(lock, hooks.poll, ready)) {
      lock.unlock();
      const bool stop = hooks.interrupted();
      lock.lock();
      if (stop) {
        interrupted = true;
        request_stop(true);
        cv_.wait(lock, [&] { return phase_ == Phase::done; });
        break;
      }
    }
  }
  if (phase_ == Phase::done && error_) rethrow_failure(lock);
  if (interrupted) {
    std::string where = "the run stopped at step " + std::to_string(sim_->state().step);
    if (!summary_.checkpoint.empty()) where += " (checkpoint " + summary_.checkpoint.string() + ")";
    throw EmbedInterrupted(where);
  }
  return phase_ == Phase::paused;
}

void EmbeddedRun::advance(std::int64_t target_step, double target_time,
                          const AdvanceHooks& hooks) {
  const std::int64_t every = hooks.on_step ? hooks.every : 0;
  if (hooks.on_step && every <= 0) {
    throw std::invalid_argument("the steps between calls must be >= 1, not " +
                                std::to_string(every));
  }
  for (;;) {
    const std::int64_t from = steps();
    std::int64_t pause = target_step;
    if (every > 0) pause = std::min(pause, (from / every + 1) * every);
    if (!advance_to(pause, target_time, hooks)) return;  // the run ended
    bool at_target = false;
    {
      std::lock_guard lock(mutex_);
      at_target = reached(target_step, target_time);
    }
    const std::int64_t now = steps();
    if (every > 0 && now != from && now % every == 0 && !hooks.on_step()) return;
    if (at_target) return;
  }
}

void EmbeddedRun::step(std::int64_t steps, const AdvanceHooks& hooks) {
  if (steps < 0) throw std::invalid_argument("steps must be >= 0, not " + std::to_string(steps));
  advance(this->steps() + steps, kNoTime, hooks);
}

void EmbeddedRun::run_to(double time, const AdvanceHooks& hooks) {
  if (!std::isfinite(time)) throw std::invalid_argument("the time to run to must be finite");
  advance(kNoStep, time, hooks);
}

void EmbeddedRun::run_to_end(const AdvanceHooks& hooks) { advance(kNoStep, kNoTime, hooks); }

bool EmbeddedRun::finished() const {
  std::lock_guard lock(mutex_);
  return phase_ == Phase::done && !failed_ && !error_ && !summary_.stopped;
}

bool EmbeddedRun::stopped() const {
  std::lock_guard lock(mutex_);
  return phase_ == Phase::done && !failed_ && !error_ && summary_.stopped;
}

std::string EmbeddedRun::state() const {
  std::lock_guard lock(mutex_);
  if (failed_ || error_) return "failed";
  switch (phase_) {
    case Phase::idle: return closed_ ? "closed" : "new";
    case Phase::running: return "running";
    case Phase::paused: return "paused";
    case Phase::done: return summary_.stopped ? "stopped" : "finished";
  }
  return "failed";
}

std::int64_t EmbeddedRun::steps() const {
  std::lock_guard lock(mutex_);
  return status_.step;
}

double EmbeddedRun::time() const {
  std::lock_guard lock(mutex_);
  return status_.time;
}

EmbedStatus EmbeddedRun::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

std::size_t EmbeddedRun::particles() const { return sim_->state().particles.n; }

void EmbeddedRun::require_not_running() const {
  std::lock_guard lock(mutex_);
  if (phase_ == Phase::running) {
    throw EmbedStateError("the run is advancing on another thread; read it between steps");
  }
}

std::vector<double> EmbeddedRun::positions() const {
  require_not_running();
  const Particles& p = sim_->state().particles;
  const bool moved = p.ux.size() == p.n && p.uy.size() == p.n;
  std::vector<double> out(2 * p.n);
  for (std::size_t i = 0; i < p.n; ++i) {
    out[2 * i] = moved ? p.X[i] + p.ux[i] : p.X[i];
    out[2 * i + 1] = moved ? p.Y[i] + p.uy[i] : p.Y[i];
  }
  return out;
}

const std::vector<std::string>& EmbeddedRun::region_names() const {
  return sim_->state().groups.names;
}

std::vector<std::string> EmbeddedRun::material_names() const {
  std::vector<std::string> out;
  for (const Material& m : sim_->scene().materials) out.push_back(m.name);
  return out;
}

std::vector<std::string> EmbeddedRun::stage_names() const {
  std::vector<std::string> out;
  for (const Stage& s : sim_->scene().stages) out.push_back(s.name);
  return out;
}

std::vector<std::uint8_t> EmbeddedRun::region_mask(const std::string& name) const {
  const int bit = sim_->state().groups.bit(name);
  if (bit < 0) {
    throw std::invalid_argument("no region '" + name + "'; the scene has: " +
                                joined(region_names()));
  }
  const Particles& p = sim_->state().particles;
  std::vector<std::uint8_t> out(p.n);
  for (std::size_t i = 0; i < p.n; ++i) out[i] = p.in_group(i, bit) ? 1 : 0;
  return out;
}

std::vector<std::uint8_t> EmbeddedRun::material_mask(const std::string& name) const {
  const std::vector<std::string> names = material_names();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    throw std::invalid_argument("no material '" + name + "'; the scene has: " + joined(names));
  }
  const auto m = static_cast<std::uint16_t>(it - names.begin());
  const Particles& p = sim_->state().particles;
  std::vector<std::uint8_t> out(p.n);
  for (std::size_t i = 0; i < p.n; ++i) out[i] = p.material[i] == m ? 1 : 0;
  return out;
}

std::vector<std::uint8_t> EmbeddedRun::held_mask(const std::string& field) const {
  require_not_running();
  const std::vector<std::uint8_t>* fixed = nullptr;
  if (field == "T" && sim_->thermal() != nullptr) fixed = &sim_->thermal()->fixed();
  if (field == "p" && sim_->seepage() != nullptr) fixed = &sim_->seepage()->fixed();
  if (fixed == nullptr) {
    throw std::invalid_argument("no held values for field '" + field +
                                "': p (with seepage) and T (with heat) are held");
  }
  return *fixed;  // set when a stage begins: all 0 before the first step
}

FieldView EmbeddedRun::field(const std::string& name) {
  Particles& p = sim_->mutable_state().particles;
  auto arrays = arrays_of(p, name);
  if (arrays.empty()) {
    std::string allowed;
    for (const auto& n : known_fields()) allowed += (allowed.empty() ? "" : " ") + n;
    throw std::invalid_argument("unknown field '" + name + "'; allowed: " + allowed);
  }
  if (!held(p, arrays)) {
    std::string have;
    for (const auto& n : field_names()) have += (have.empty() ? "" : " ") + n;
    throw std::invalid_argument("field '" + name + "' is not held by this scene's physics; it holds: " + have);
  }
  return FieldView{name, std::move(arrays)};
}

std::vector<std::string> EmbeddedRun::field_names() const {
  Particles& p = sim_->mutable_state().particles;
  std::vector<std::string> out;
  for (const auto& n : known_fields()) {
    if (held(p, arrays_of(p, n))) out.push_back(n);
  }
  return out;
}

std::size_t EmbeddedRun::monitor_index(const std::string& name) const {
  for (std::size_t m = 0; m < monitors_.size(); ++m) {
    if (monitors_[m].name == name) return m;
  }
  std::string have;
  for (const auto& m : monitors_) have += (have.empty() ? "" : " ") + m.name;
  throw std::invalid_argument("no monitor '" + name + "'; the scene has: " +
                              (have.empty() ? std::string("none") : have));
}

std::vector<double> EmbeddedRun::sample_monitor(const std::string& name) {
  const std::size_t m = monitor_index(name);
  require_not_running();
  const Particles& p = sim_->state().particles;
  const SphKernel kernel = sph_kernel_of(sim_->scene().discretisation);
  // Resolved now: excavation may have removed the nearest particles since the start.
  return sample(resolve_monitor(sim_->scene().monitors[m], p, &kernel), p);
}

std::vector<double> EmbeddedRun::monitor_table(const std::string& name) {
  monitor_index(name);
  if (!finished()) throw EmbedStateError("the monitor table is read once the run has finished");
  return read_dataset(result_, "/monitors/" + name);
}

}  // namespace htmsph
