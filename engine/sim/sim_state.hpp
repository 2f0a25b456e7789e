#pragma once
// Everything a running simulation holds: particles, links, regions and the clock.
#include <cstdint>

#include "engine/links/links.hpp"
#include "engine/scene/scene.hpp"
#include "engine/state/particles.hpp"

namespace htmsph {

struct SimState {
  GroupTable groups;
  Particles particles;
  Links links;
  std::int64_t step = 0;  // steps taken over the whole run
  double time = 0;        // simulated time (s)
};

}  // namespace htmsph
