#pragma once
// From particle state to the result file: frame columns and monitor samples.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/io/result_file.hpp"
#include "engine/scene/scene.hpp"
#include "engine/state/particles.hpp"
#include "kernels/sph_kernel.hpp"

namespace htmsph {

/// The frame datasets of `names` (frame_field_names()) that `particles` holds.
/// Fields computed or stored in another type (`active`, bytes; `x`, the current positions
/// X + u) are written into `scratch`, which must outlive the returned spans.
std::vector<FrameColumns> frame_columns(const Particles& particles,
                                        const std::vector<std::string>& names,
                                        std::vector<double>* scratch = nullptr);

/// A monitor resolved to particles: the nearest particle of each sample point, and for
/// kernel sampling the particles within the support radius with their Shepard weights.
struct MonitorProbe {
  std::string name;
  std::vector<std::size_t> particle;   // one per sample point: the nearest in the rock
  std::vector<std::uint8_t> opened;    // per sample point: 1 where an excavation removed the
                                       // particle nearest to it (the point is in the opening)
  std::vector<std::vector<std::size_t>> neighbours;  // kernel sampling: per sample point
  std::vector<std::vector<double>> weights;          // matching, summing to 1
  std::vector<std::string> quantities;
  std::vector<std::string> columns;    // "u_x" for a point, "u_x[3]" for a line's 4th sample
  std::vector<std::string> units;      // of each column (quantity_units)
  std::int64_t every = 1;
};

/// `kernel` is needed for MonitorSampling::kernel (nullptr: nearest particle). Excavated
/// particles (active = 0) are skipped where the particles hold `active`; a sample point whose
/// nearest particle of all is excavated lies in the opening and samples NaN.
MonitorProbe resolve_monitor(const Monitor& monitor, const Particles& particles,
                             const SphKernel* kernel = nullptr);

/// The current values of a probe's columns (NaN for a field the particles do not hold).
std::vector<double> sample(const MonitorProbe& probe, const Particles& particles);

}  // namespace htmsph
