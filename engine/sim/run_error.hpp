#pragma once
// A run that cannot go on: a particle inverted (det F <= 0), a non-finite value, a field out
// of its bounds, energy that grows without bound (engine/sim/guards.hpp). what() names the
// step, the particle (id and reference position), the field and the value, and the likely
// cause.
#include <stdexcept>
#include <string>

namespace htmsph {

class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace htmsph
