#include "engine/sim/mechanics/coupling_work.hpp"

#include <string>

#include "engine/io/checkpoint_file.hpp"
#include "engine/sim/parallel.hpp"

namespace htmsph {

CouplingWork::CouplingWork(const Particles& P, std::span<const ElasticConstants> constants,
                           double p0, double T0)
    : p0_(p0), T0_(T0) {
  const bool has_p = P.p.size() == P.n, has_T = P.T.size() == P.n;
  bool coupled = false;
  for (const ElasticConstants& c : constants) {
    coupled = coupled || (c.biot != 0 && has_p) || (c.thermal != 0 && has_T);
  }
  if (!coupled) return;
  b_.resize(P.n);
  trE_.assign(P.n, 0.0);
  for (std::size_t i = 0; i < P.n; ++i) {
    const ElasticConstants& c = constants[P.material[i]];
    b_[i] = (has_p ? c.biot * (P.p[i] - p0) : 0.0) + (has_T ? c.thermal * (P.T[i] - T0) : 0.0);
  }
}

double CouplingWork::account(const Particles& P, std::span<const ElasticConstants> constants,
                             std::span<const double> p, std::span<const double> T) {
  const bool has_p = p.size() == P.n, has_T = T.size() == P.n;
  return sum_rows<double>(P.n, [&](std::size_t lo, std::size_t hi) {
    double w = 0;
    for (std::size_t i = lo; i < hi; ++i) {
      if (!P.active[i]) continue;
      const double trE = 0.5 * (P.Fxx[i] * P.Fxx[i] + P.Fyx[i] * P.Fyx[i] - 1) +
                         0.5 * (P.Fxy[i] * P.Fxy[i] + P.Fyy[i] * P.Fyy[i] - 1);
      const ElasticConstants& c = constants[P.material[i]];
      const double b =
          (has_p ? c.biot * (p[i] - p0_) : 0.0) + (has_T ? c.thermal * (T[i] - T0_) : 0.0);
      const double db = b - b_[i];
      b_[i] = b;
      w -= P.volume[i] * 0.5 * (trE + trE_[i]) * db;
      trE_[i] = trE;
    }
    return w;
  });
}

void CouplingWork::save(StateRecord& out) const {
  out.put("b_used", b_);
  out.put("trE_used", trE_);
}

void CouplingWork::load(const StateRecord& in) {
  if (!in.has("b_used")) return;
  const auto& b = in.get<double>("b_used");
  if (b.size() != b_.size()) {
    throw CheckpointError("checkpoint section mechanics: b_used holds " +
                              std::to_string(b.size()) + " values, not " +
                              std::to_string(b_.size()), true);
  }
  b_ = b;
  const auto& t = in.get<double>("trE_used");
  if (t.size() != b_.size()) {
    throw CheckpointError("checkpoint section mechanics: trE_used of another length", true);
  }
  trE_ = t;
}

}  // namespace htmsph
