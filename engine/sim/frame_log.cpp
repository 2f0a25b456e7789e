#include "engine/sim/frame_log.hpp"

#include <algorithm>
#include <utility>

namespace htmsph {

namespace {

/// The scene's frame fields; an excavating scene writes `active` in every frame, so that
/// readers can hide the particles removed by then.
std::vector<std::string> frame_fields(const Scene& scene) {
  std::vector<std::string> fields = scene.output.fields;
  bool excavates = false;
  for (const Stage& st : scene.stages) excavates = excavates || !st.excavate.empty();
  if (excavates && scene.physics.mechanics &&
      std::find(fields.begin(), fields.end(), "active") == fields.end()) {
    fields.push_back("active");
  }
  return fields;
}

}  // namespace

FrameLog::FrameLog(ResultWriter& writer, const Scene& scene, const SimState& state,
                   std::vector<MonitorProbe> probes, std::int64_t last_frame_step,
                   std::vector<std::int64_t> last_sampled,
                   std::function<std::vector<FrameScalar>()> scalars)
    : writer_(writer),
      scene_(scene),
      state_(state),
      fields_(frame_fields(scene)),
      probes_(std::move(probes)),
      probe_kernel_(sph_kernel_of(scene.discretisation)),
      last_frame_step_(last_frame_step),
      last_sampled_(std::move(last_sampled)),
      scalars_(std::move(scalars)) {}

void FrameLog::write_frame() {
  const auto cols = frame_columns(state_.particles, fields_, &scratch_);
  writer_.write_frame(state_.step, state_.time, cols, scalars_());
  last_frame_step_ = state_.step;
}

void FrameLog::write_frame_if_new() {
  if (last_frame_step_ != state_.step) write_frame();
}

void FrameLog::keep_good_frame() {
  const auto cols = frame_columns(state_.particles, fields_, &scratch_);
  good_.step = state_.step;
  good_.time = state_.time;
  good_.scalars = scalars_();
  good_.data.clear();
  good_.names.clear();
  good_.columns.clear();
  for (const FrameColumns& c : cols) {
    good_.names.push_back(c.name);
    good_.columns.push_back(c.columns.size());
    for (const auto& col : c.columns) good_.data.emplace_back(col.begin(), col.end());
  }
}

void FrameLog::write_good_frame() {
  if (good_.step <= last_frame_step_) return;
  std::vector<FrameColumns> cols;
  std::size_t at = 0;
  for (std::size_t f = 0; f < good_.names.size(); ++f) {
    FrameColumns c{good_.names[f], {}};
    for (std::size_t j = 0; j < good_.columns[f]; ++j, ++at) {
      c.columns.emplace_back(good_.data[at].data(), good_.data[at].size());
    }
    cols.push_back(std::move(c));
  }
  writer_.write_frame(good_.step, good_.time, cols, good_.scalars);
  last_frame_step_ = good_.step;
}

void FrameLog::sample_monitors(bool force) {
  for (std::size_t m = 0; m < probes_.size(); ++m) {
    const bool due =
        force ? last_sampled_[m] != state_.step : state_.step % probes_[m].every == 0;
    if (!due) continue;
    writer_.append_monitor(probes_[m].name, state_.time, state_.step,
                           sample(probes_[m], state_.particles));
    last_sampled_[m] = state_.step;
  }
}

void FrameLog::resolve_monitors() {
  for (std::size_t m = 0; m < probes_.size(); ++m) {
    probes_[m] = resolve_monitor(scene_.monitors[m], state_.particles, &probe_kernel_);
  }
}

}  // namespace htmsph
