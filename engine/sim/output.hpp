#pragma once
// From particle state to the result file: frame columns and monitor samples.
#include <cstddef>
#include <string>
#include <vector>

#include "engine/io/result_file.hpp"
#include "engine/scene/scene.hpp"
#include "engine/state/particles.hpp"

namespace htmsph {

/// The frame datasets of `names` (frame_field_names()) that `particles` holds.
std::vector<FrameColumns> frame_columns(const Particles& particles,
                                        const std::vector<std::string>& names);

/// A monitor resolved to particles: the nearest particle of each sample point.
struct MonitorProbe {
  std::string name;
  std::vector<std::size_t> particle;   // one per sample point
  std::vector<std::string> quantities;
  std::vector<std::string> columns;    // "ux" for a point, "ux[3]" for a line's 4th sample
  std::int64_t every = 1;
};

MonitorProbe resolve_monitor(const Monitor& monitor, const Particles& particles);

/// The current values of a probe's columns (NaN for a field the particles do not hold).
std::vector<double> sample(const MonitorProbe& probe, const Particles& particles);

}  // namespace htmsph
