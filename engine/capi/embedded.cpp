#include "engine/capi/embedded.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "engine/io/result_file.hpp"
#include "engine/links/links.hpp"
#include "engine/sim/output.hpp"

namespace htmsph {

namespace {

constexpr std::int64_t kNoStep = std::numeric_limits<std::int64_t>::max();
constexpr double kNoTime = std::numeric_limits<double>::infinity();

/// The particle arrays behind a field name, in the result file's column order.
std::vector<std::vector<double>*> arrays_of(Particles& p, const std::string& name) {
  if (name == "u") return {&p.ux, &p.uy};
  if (name == "v") return {&p.vx, &p.vy};
  if (name == "sigma") return {&p.sxx, &p.syy, &p.sxy, &p.szz};
  if (name == "p") return {&p.p};
  if (name == "T") return {&p.T};
  if (name == "D") return {&p.D};
  if (name == "vw") return {&p.vwx, &p.vwy};
  if (name == "kappa") return {&p.kappa};
  if (name == "X") return {&p.X, &p.Y};
  if (name == "volume") return {&p.volume};
  return {};
}

const std::vector<std::string>& known_fields() {
  static const std::vector<std::string> names{"u", "v", "sigma", "p", "T", "D",
                                              "vw", "kappa", "X", "volume"};
  return names;
}

bool held(Particles& p, const std::vector<std::vector<double>*>& arrays) {
  if (arrays.empty()) return false;
  for (const auto* a : arrays) {
    if (a->size() != p.n) return false;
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
}

EmbeddedRun::~EmbeddedRun() {
  {
    std::lock_guard lock(mutex_);
    if (phase_ == Phase::paused) {
      cancel_ = true;
      stop_.store(1);
      phase_ = Phase::running;
    }
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

bool EmbeddedRun::reached() const {
  const SimState& s = sim_->state();
  if (s.step >= target_step_) return true;
  if (target_time_ != kNoTime) {
    const double tol = 1e-12 * std::max(1.0, std::fabs(target_time_));
    if (s.time >= target_time_ - tol) return true;
  }
  return false;
}

void EmbeddedRun::after_step() {
  std::unique_lock lock(mutex_);
  if (!reached()) return;
  phase_ = Phase::paused;
  cv_.notify_all();
  cv_.wait(lock, [&] { return phase_ != Phase::paused; });
  // cancel_: stop_ is set, and the run ends at this step boundary with a checkpoint.
}

void EmbeddedRun::advance(std::int64_t target_step, double target_time) {
  std::unique_lock lock(mutex_);
  if (failed_) throw EmbedStateError("the run failed earlier: " + failure_);
  if (phase_ == Phase::done) {
    throw EmbedStateError("the run has ended (step " + std::to_string(sim_->state().step) +
                          ", t = " + std::to_string(sim_->state().time) + " s)");
  }
  target_step_ = target_step;
  target_time_ = target_time;
  if (reached()) return;
  if (phase_ == Phase::idle) {
    phase_ = Phase::running;
    worker_ = std::thread([this] {
      RunOptions ro;
      ro.out_dir = options_.out_dir;
      ro.threads = options_.threads;
      ro.log = options_.log;
      ro.stop = &stop_;
      ro.after_step = [this] { after_step(); };
      RunSummary summary;
      std::exception_ptr error;
      try {
        summary = sim_->run(ro);
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard done_lock(mutex_);
      summary_ = std::move(summary);
      error_ = error;
      phase_ = Phase::done;
      cv_.notify_all();
    });
  } else {
    phase_ = Phase::running;
    cv_.notify_all();
  }
  cv_.wait(lock, [&] { return phase_ == Phase::paused || phase_ == Phase::done; });
  if (phase_ == Phase::done && error_) {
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
}

void EmbeddedRun::step(std::int64_t steps) {
  if (steps < 0) throw std::invalid_argument("steps must be >= 0, not " + std::to_string(steps));
  advance(sim_->state().step + steps, kNoTime);
}

void EmbeddedRun::run_to(double time) {
  if (!std::isfinite(time)) throw std::invalid_argument("the time to run to must be finite");
  advance(kNoStep, time);
}

void EmbeddedRun::run_to_end() { advance(kNoStep, kNoTime); }

bool EmbeddedRun::finished() const {
  std::lock_guard lock(mutex_);
  return phase_ == Phase::done && !failed_ && !error_;
}

std::int64_t EmbeddedRun::steps() const { return sim_->state().step; }
double EmbeddedRun::time() const { return sim_->state().time; }
std::size_t EmbeddedRun::particles() const { return sim_->state().particles.n; }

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
