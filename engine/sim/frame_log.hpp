#pragma once
// What a run writes of its state as it goes: the frames (the scene's fields, with
// `active` where the scene excavates), the monitors' samples, and the last state that passed
// the interval guards, kept so that a run that diverges still ends with a good frame.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/io/result_file.hpp"
#include "engine/scene/scene.hpp"
#include "engine/sim/output.hpp"
#include "engine/sim/sim_state.hpp"
#include "kernels/sph_kernel.hpp"

namespace htmsph {

class FrameLog {
 public:
  /// `probes`: the scene's monitors, resolved and added to `writer`; `last_frame_step` and
  /// `last_sampled` (one per probe, -1: none yet) where a resumed run left them; `scalars`
  /// gives the attributes of each frame.
  FrameLog(ResultWriter& writer, const Scene& scene, const SimState& state,
           std::vector<MonitorProbe> probes, std::int64_t last_frame_step,
           std::vector<std::int64_t> last_sampled,
           std::function<std::vector<FrameScalar>()> scalars);

  /// A frame of the current state.
  void write_frame();
  /// A frame of the current state unless the latest frame is of this step.
  void write_frame_if_new();
  /// Keep the current state as the last good one (after the interval guards passed it).
  void keep_good_frame();
  /// Write the last good state as a frame, unless a frame at least as new exists.
  void write_good_frame();
  /// Sample the monitors due at this step (every monitor not yet sampled at it: `force`).
  void sample_monitors(bool force);
  /// Resolve the monitors again (after an excavation: the nearest particles may be gone).
  void resolve_monitors();

  [[nodiscard]] std::int64_t last_frame_step() const { return last_frame_step_; }
  [[nodiscard]] const std::vector<std::int64_t>& last_sampled() const { return last_sampled_; }
  [[nodiscard]] const std::vector<MonitorProbe>& probes() const { return probes_; }

 private:
  struct GoodFrame {
    std::int64_t step = -1;
    double time = 0;
    std::vector<std::vector<double>> data;
    std::vector<std::string> names;
    std::vector<std::size_t> columns;
    std::vector<FrameScalar> scalars;
  };

  ResultWriter& writer_;
  const Scene& scene_;
  const SimState& state_;
  std::vector<std::string> fields_;
  std::vector<double> scratch_;
  std::vector<MonitorProbe> probes_;
  SphKernel probe_kernel_;
  std::int64_t last_frame_step_;
  std::vector<std::int64_t> last_sampled_;
  std::function<std::vector<FrameScalar>()> scalars_;
  GoodFrame good_;
};

}  // namespace htmsph
