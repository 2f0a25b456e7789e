#include "engine/sim/guards.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <sstream>

#include "engine/io/checkpoint_file.hpp"
#include "engine/sim/parallel.hpp"
#include "engine/sim/run_error.hpp"

namespace htmsph {

namespace {

constexpr double kAbsoluteZero = -273.15;  // degC

/// The first particle (lowest index) where a check failed, and which field.
struct FirstBad {
  std::size_t i = std::numeric_limits<std::size_t>::max();
  int field = -1;
  FirstBad operator+(const FirstBad& o) const { return o.i < i ? o : *this; }
};

}  // namespace

StabilityGuard::StabilityGuard(const Scene& scene, const SimState& state,
                               std::vector<ElasticConstants> constants,
                               const std::vector<double>* coupling_stress)
    : scene_(scene), state_(state), constants_(std::move(constants)), b_(coupling_stress) {
  const Particles& P = state_.particles;
  if (!constants_.empty()) {
    double scale = 0;
    for (std::size_t i = 0; i < P.n; ++i) scale += P.volume[i] * constants_[P.material[i]].youngs;
    energy_floor_ = 1e-10 * scale;  // the energy of a strain of about 1e-5
  }
}

void StabilityGuard::begin_stage(std::size_t stage, double work, double coupling_work) {
  stage_ = stage;
  energy_max_ = 0;
  checks_ = 0;
  work0_ = work;
  coupling_work0_ = coupling_work;
  if (constants_.empty()) return;
  energy0_ = kinetic_energy() + stored_energy();
}

void StabilityGuard::fail(std::int64_t step, std::size_t i, const char* field, double value,
                          const std::string& cause) const {
  const Particles& P = state_.particles;
  std::ostringstream m;
  m << "step " << step << ": particle " << i << " at (" << P.X[i] << ", " << P.Y[i]
    << ") m: " << field << " = " << value << ": " << cause;
  throw RunError(m.str());
}

void StabilityGuard::check_step(std::int64_t step) const {
  const Particles& P = state_.particles;
  const std::span<const double> arrays[] = {P.ux, P.uy, P.vx, P.vy, P.p, P.T};
  static constexpr const char* names[] = {"ux", "uy", "vx", "vy", "p", "T"};
  const bool has_active = P.active.size() == P.n;
  const FirstBad bad = sum_rows<FirstBad>(P.n, [&](std::size_t b, std::size_t e) {
    FirstBad out;
    for (int f = 0; f < 6; ++f) {
      const std::span<const double> a = arrays[f];
      if (a.size() != P.n) continue;
      double acc = 0;  // any NaN or Inf makes the sum of a * 0 non-finite: one branch a row range
      for (std::size_t i = b; i < e; ++i) acc += a[i] * 0.0;
      if (std::isfinite(acc)) continue;
      for (std::size_t i = b; i < e && i < out.i; ++i) {
        if (!std::isfinite(a[i]) && (!has_active || P.active[i] != 0)) {
          out = {i, f};
          break;
        }
      }
    }
    return out;
  });
  if (bad.field < 0) return;
  const std::size_t i = bad.i;
  const bool mechanical = bad.field < 4;
  fail(step, i, names[bad.field], arrays[bad.field][i],
       mechanical ? "not finite: the run diverged; likely a time step above the stable limit "
                    "(lower the stage's cfl or dt; reduce_dt = true uses the limit), or "
                    "zero-energy modes ([mechanics] hourglass between 1 and 10 controls them)"
                  : "not finite: the diffusion diverged; likely an explicit time step above "
                    "the stable limit (a permeability or conductivity contrast of many orders "
                    "makes the limit small: use method = \"implicit\" or a smaller dt / every)");
}

double StabilityGuard::strain_energy() const {
  const Particles& P = state_.particles;
  if (P.sxx.size() != P.n || P.Fxx.size() != P.n || P.s0xx.size() != P.n) return 0;
  const bool has_active = P.active.size() == P.n;
  return sum_rows<double>(P.n, [&](std::size_t b, std::size_t e) {
    double s = 0;
    for (std::size_t i = b; i < e; ++i) {
      if (has_active && P.active[i] == 0) continue;
      const double exx = P.Fxx[i] - 1, eyy = P.Fyy[i] - 1, exy = 0.5 * (P.Fxy[i] + P.Fyx[i]);
      s += 0.5 * P.volume[i] *
           ((P.sxx[i] - P.s0xx[i]) * exx + (P.syy[i] - P.s0yy[i]) * eyy +
            2 * (P.sxy[i] - P.s0xy[i]) * exy);
    }
    return s;
  });
}

double StabilityGuard::stored_energy() const {
  const Particles& P = state_.particles;
  if (constants_.empty() || P.Fxx.size() != P.n || P.s0xx.size() != P.n) return 0;
  const bool has_active = P.active.size() == P.n;
  const bool use_b = b_ != nullptr && b_->size() == P.n;
  return sum_rows<double>(P.n, [&](std::size_t lo, std::size_t hi) {
    double s = 0;
    for (std::size_t i = lo; i < hi; ++i) {
      if (has_active && P.active[i] == 0) continue;
      const ElasticConstants& c = constants_[P.material[i]];
      const double fxx = P.Fxx[i], fxy = P.Fxy[i], fyx = P.Fyx[i], fyy = P.Fyy[i];
      const double Exx = 0.5 * (fxx * fxx + fyx * fyx - 1);
      const double Eyy = 0.5 * (fxy * fxy + fyy * fyy - 1);
      const double Exy = 0.5 * (fxx * fxy + fyx * fyy);
      const double tr = Exx + Eyy;
      const double pre = P.s0xx[i] * Exx + P.s0yy[i] * Eyy + 2 * P.s0xy[i] * Exy;
      const double elastic =
          0.5 * c.lambda * tr * tr + c.shear * (Exx * Exx + Eyy * Eyy + 2 * Exy * Exy);
      s += P.volume[i] * (pre + elastic - (use_b ? (*b_)[i] * tr : 0.0));
    }
    return s;
  });
}

std::size_t StabilityGuard::fastest_particle() const {
  const Particles& P = state_.particles;
  const bool has_active = P.active.size() == P.n;
  std::size_t worst = 0;
  double e_max = -1;
  for (std::size_t i = 0; i < P.n; ++i) {  // the first largest by index: deterministic
    if (has_active && P.active[i] == 0) continue;
    const double e = P.mass[i] * (P.vx[i] * P.vx[i] + P.vy[i] * P.vy[i]);
    if (e > e_max) e_max = e, worst = i;
  }
  return worst;
}

double StabilityGuard::kinetic_energy() const {
  const Particles& P = state_.particles;
  if (P.vx.size() != P.n) return 0;
  const bool has_active = P.active.size() == P.n;
  return sum_rows<double>(P.n, [&](std::size_t lo, std::size_t hi) {
    double s = 0;
    for (std::size_t i = lo; i < hi; ++i) {
      if (has_active && P.active[i] == 0) continue;
      s += 0.5 * P.mass[i] * (P.vx[i] * P.vx[i] + P.vy[i] * P.vy[i]);
    }
    return s;
  });
}

void StabilityGuard::check_interval(std::int64_t step, bool moves, double kinetic,
                                    double work_total, double coupling_total) {
  const Particles& P = state_.particles;
  const GuardOptions& g = scene_.guards;
  const bool has_active = P.active.size() == P.n;
  auto bounds = [&](std::span<const double> a, double lo, double hi, const char* field,
                    const std::string& cause) {
    if (a.size() != P.n) return;
    for (std::size_t i = 0; i < P.n; ++i) {
      if (has_active && P.active[i] == 0) continue;
      if (!(a[i] >= lo && a[i] <= hi)) fail(step, i, field, a[i], cause);
    }
  };
  const double T_lo = g.temperature ? (*g.temperature)[0] : kAbsoluteZero;
  const double T_hi = g.temperature ? (*g.temperature)[1] : INFINITY;
  std::ostringstream tc;
  tc << "outside [" << std::max(T_lo, kAbsoluteZero) << ", " << T_hi
     << "] degC ([guards] temperature, absolute zero): likely an explicit heat step above "
        "its stable limit, a conductivity contrast of many orders, or a heat flux too large "
        "for the region";
  bounds(P.T, std::max(T_lo, kAbsoluteZero), T_hi, "T", tc.str());
  if (g.pore_pressure) {
    std::ostringstream pc;
    pc << "outside [" << (*g.pore_pressure)[0] << ", " << (*g.pore_pressure)[1]
       << "] Pa ([guards] pore_pressure): likely an explicit seepage step above its stable "
          "limit, or a permeability contrast of many orders (use method = \"implicit\")";
    bounds(P.p, (*g.pore_pressure)[0], (*g.pore_pressure)[1], "p", pc.str());
  }
  if (!moves || constants_.empty()) return;
  const double energy = kinetic + std::abs(strain_energy());
  // Growth is suspect only beyond what the loads and couplings put in since the stage began
  // (a stage that starts at rest and ramps a relief or a load grows from nothing).
  const double put_in = std::abs(work_total - work0_) + std::abs(coupling_total - coupling_work0_);
  if (!std::isfinite(energy) ||
      (checks_ > 0 && energy > energy_floor_ &&
       energy > g.energy_factor * std::max(energy_max_, put_in))) {
    const std::size_t worst = fastest_particle();  // where the energy grows
    std::ostringstream c;
    c << "the mechanical energy (kinetic + strain) is " << energy << " J, more than "
      << g.energy_factor << " x its largest earlier value in the stage (" << energy_max_
      << " J, [guards] energy_factor): energy grows without a load that puts it in; likely a "
         "time step above the stable limit (lower the stage's cfl) or zero-energy modes "
         "([mechanics] hourglass between 1 and 10); this particle moves fastest";
    fail(step, worst, "v", std::hypot(P.vx[worst], P.vy[worst]), c.str());
  }
  energy_max_ = std::max(energy_max_, energy);
  checks_ += 1;
  // The balance: the energy cannot grow by more than the work done on the rock (what the
  // damping, the artificial viscosity and the fracture take out makes it smaller).
  const double stored = stored_energy();
  const double now = kinetic + stored;
  const double work = work_total - work0_, coupling_work = coupling_total - coupling_work0_;
  const double input = work + coupling_work;
  const double excess = (now - energy0_) - input;
  // Kinetic and stored energy may nearly cancel (a thermal expansion turns negative stored
  // energy into motion): the scale is their magnitudes, not their sum.
  const double scale = std::max({std::abs(energy0_), kinetic + std::abs(stored),
                                 std::abs(work) + std::abs(coupling_work)});
  const double relative = excess / std::max(scale, energy_floor_);
  excess_last_ = relative;
  has_last_ = true;
  excess_max_ = std::max(excess_max_, relative);
  ++balance_checks_;
  if (!(excess <= g.energy_balance * scale + energy_floor_)) {
    const std::size_t worst = fastest_particle();
    std::ostringstream c;
    c << "the energy balance fails: kinetic + stored energy grew by " << now - energy0_
      << " J since the stage began (to " << now << " J: kinetic " << kinetic
      << ", stored " << stored << ") while the work done on the rock is " << input
      << " J (loads, gravity and boundaries " << work << ", pore pressure and temperature "
      << coupling_work << "); the excess " << excess << " J is more than "
      << g.energy_balance << " x the energies' scale " << scale
      << " J ([guards] energy_balance): the integration makes energy; likely a time step "
         "above the stable limit (lower the stage's cfl) or zero-energy modes ([mechanics] "
         "hourglass between 1 and 10); this particle moves fastest";
    fail(step, worst, "v", std::hypot(P.vx[worst], P.vy[worst]), c.str());
  }
}

std::vector<double> StabilityGuard::save() const {
  return {static_cast<double>(stage_), energy_max_, checks_,       energy0_,
          work0_,                     coupling_work0_, excess_last_, has_last_ ? 1.0 : 0.0};
}

void StabilityGuard::load(const std::vector<double>& v, double work, double coupling_work) {
  // 3 values: a checkpoint from before the energy balance, which then starts from the energy
  // and the work counters at the resume.
  // 6 values: one from before the latest excess was kept.
  if (v.size() != 3 && v.size() != 6 && v.size() != 8) {
    throw CheckpointError("checkpoint run/guard holds " + std::to_string(v.size()) +
                              " values, not 8 (or 6, 3)", true);
  }
  if (v.size() == 8) {
    excess_last_ = v[6];
    has_last_ = v[7] != 0;
  }
  stage_ = static_cast<std::size_t>(v[0]);
  energy_max_ = v[1];
  checks_ = v[2];
  if (v.size() >= 6) {
    energy0_ = v[3];
    work0_ = v[4];
    coupling_work0_ = v[5];
  } else {
    energy0_ = kinetic_energy() + stored_energy();
    work0_ = work;
    coupling_work0_ = coupling_work;
  }
}

}  // namespace htmsph
