#include "engine/sim/mechanics/support_forces.hpp"

#include "engine/io/checkpoint_file.hpp"

namespace htmsph {

void BalanceForce::set(const Particles& P) {
  x_.resize(P.n);
  y_.resize(P.n);
  for (std::size_t i = 0; i < P.n; ++i) {
    x_[i] = P.active[i] ? -P.fx[i] : 0.0;
    y_[i] = P.active[i] ? -P.fy[i] : 0.0;
  }
  damage_.assign(P.D.begin(), P.D.end());
}

void BalanceForce::clear() {
  x_.clear();
  y_.clear();
}

void BalanceForce::add(Particles& P, std::size_t b, std::size_t e) {
  const bool release = damage_.size() == P.n && P.D.size() == P.n;
  for (std::size_t i = b; i < e; ++i) {
    // a particle that lost a link since the balance: its force goes (for good)
    if (release && P.D[i] != damage_[i]) x_[i] = y_[i] = 0;
    P.fx[i] += x_[i];
    P.fy[i] += y_[i];
  }
}

void BalanceForce::save(StateRecord& out) const {
  out.put("balance_x", x_);
  out.put("balance_y", y_);
  out.put("balance_D", damage_);
  out.put("balance_pending", pending);
}

void BalanceForce::load(const StateRecord& in) {
  x_ = in.get<double>("balance_x");
  y_ = in.get<double>("balance_y");
  // (a checkpoint written before balance_D was kept: no release, as the run it came from)
  damage_ = in.has("balance_D") ? in.get<double>("balance_D") : std::vector<double>{};
  pending = in.get_bool("balance_pending");
}

void ExcavationRelief::set(const Particles& P, std::span<const double> before_x,
                           std::span<const double> before_y, std::int64_t steps) {
  x_.resize(P.n);
  y_.resize(P.n);
  for (std::size_t i = 0; i < P.n; ++i) {
    x_[i] = P.active[i] ? before_x[i] - P.fx[i] : 0.0;
    y_[i] = P.active[i] ? before_y[i] - P.fy[i] : 0.0;
  }
  steps_ = steps;
}

void ExcavationRelief::clear() {
  x_.clear();
  y_.clear();
  steps_ = 0;
}

double ExcavationRelief::weigh(std::int64_t taken) {
  weight_ = 0;
  if (!x_.empty() && taken < steps_) {
    weight_ = 1.0 - static_cast<double>(taken) / static_cast<double>(steps_);
  }
  return weight_;
}

void ExcavationRelief::add(Particles& P, double w, std::size_t b, std::size_t e) const {
  for (std::size_t i = b; i < e; ++i) {
    P.fx[i] += w * x_[i];
    P.fy[i] += w * y_[i];
  }
}

void ExcavationRelief::save(StateRecord& out) const {
  out.put("relief_x", x_);
  out.put("relief_y", y_);
  out.put("relief_steps", steps_);
}

void ExcavationRelief::load(const StateRecord& in, double weight) {
  x_ = in.get<double>("relief_x");
  y_ = in.get<double>("relief_y");
  steps_ = in.get_int("relief_steps");
  weight_ = weight;
}

}  // namespace htmsph
