#include "engine/sim/mechanics/coupling_ramp.hpp"

#include <string>

#include "engine/io/checkpoint_file.hpp"

namespace htmsph {

CouplingRamp::CouplingRamp(const Scene& scene, const Particles& P) {
  bool ramps = false;
  for (const Stage& s : scene.stages) ramps = ramps || s.coupling_ramp_steps > 0;
  on_ = ramps && (P.T.size() == P.n || P.p.size() == P.n);
  if (!on_) return;
  T_.resize(P.T.size());
  p_.resize(P.p.size());
  remember(P);
}

void CouplingRamp::remember(const Particles& P) {
  if (!on_) return;
  T_from_.assign(P.T.begin(), P.T.end());
  p_from_.assign(P.p.begin(), P.p.end());
}

void CouplingRamp::start(std::int64_t steps) { steps_ = on_ ? steps : 0; }

namespace {

/// out = from + w (now - from) over rows [b, e) (nothing when the field is absent).
void lerp_rows(std::span<const double> from, std::span<const double> now, double w,
               std::vector<double>& out, std::size_t b, std::size_t e) {
  if (out.empty()) return;
  for (std::size_t i = b; i < e; ++i) out[i] = from[i] + w * (now[i] - from[i]);
}

}  // namespace

void CouplingRamp::blend(const Particles& P, std::int64_t taken, std::size_t b, std::size_t e) {
  const double w = static_cast<double>(taken) / static_cast<double>(steps_);
  lerp_rows(T_from_, P.T, w, T_, b, e);
  lerp_rows(p_from_, P.p, w, p_, b, e);
}

std::span<const double> CouplingRamp::T(const Particles& P, std::int64_t taken) const {
  return acting(taken) && !T_.empty() ? std::span<const double>(T_) : std::span<const double>(P.T);
}

std::span<const double> CouplingRamp::p(const Particles& P, std::int64_t taken) const {
  return acting(taken) && !p_.empty() ? std::span<const double>(p_) : std::span<const double>(P.p);
}

void CouplingRamp::save(StateRecord& out) const {
  if (!on_) return;
  out.put("ramp_T_from", T_from_);
  out.put("ramp_p_from", p_from_);
  out.put("ramp_steps", steps_);
}

void CouplingRamp::load(const StateRecord& in) {
  if (!on_) return;
  const auto& T = in.get<double>("ramp_T_from");
  const auto& p = in.get<double>("ramp_p_from");
  if (T.size() != T_.size() || p.size() != p_.size()) {
    throw CheckpointError("checkpoint section mechanics: ramp_T_from / ramp_p_from of another "
                          "length than the particles' fields", true);
  }
  T_from_ = T;
  p_from_ = p;
  steps_ = in.get_int("ramp_steps");
}

}  // namespace htmsph
