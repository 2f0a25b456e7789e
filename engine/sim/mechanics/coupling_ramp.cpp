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

void CouplingRamp::blend(const Particles& P, std::int64_t taken, std::size_t b, std::size_t e) {
  const double w = static_cast<double>(taken) / static_cast<double>(steps_);
  for (std::size_t i = b; i < e && !T_.empty(); ++i) T_[i] = T_from_[i] + w * (P.T[i] - T_from_[i]);
  for (std::size_t i = b; i < e && !p_.empty(); ++i) p_[i] = p_from_[i] + w * (P.p[i] - p_from_[i]);
}

std::span<const double> CouplingRamp::T(const Particles& P, std::int64_t taken) const {
  if (acting(taken) && !T_.empty()) return T_;
  return P.T;
}

std::span<const double> CouplingRamp::p(const Particles& P, std::int64_t taken) const {
  if (acting(taken) && !p_.empty()) return p_;
  return P.p;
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
