#pragma once
// Checkpoints of a run directory (docs/CHECKPOINT.md): where they live, which one a resume
// takes, whether a scene may resume it, and how many are kept. The capture and restore of
// the state itself are Simulation's (engine/sim/checkpointing.cpp).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/io/checkpoint_file.hpp"
#include "engine/io/result_file.hpp"
#include "engine/scene/scene.hpp"

namespace htmsph {

/// Where the time loop stands at a checkpoint: at a step boundary inside a stage
/// (stage_step > 0 steps taken, the stage neither done nor at its last step), or before
/// stage `stage` begins (stage_step 0).
struct RunPosition {
  std::size_t stage = 0;
  std::int64_t stage_step = 0;
  std::int64_t last_frame_step = 0;
  std::vector<std::int64_t> last_sampled;  // per monitor: the step of its latest row
  std::vector<std::int64_t> stage_steps;   // steps each finished stage took
  ResumePoint result;                      // frames and monitor rows written so far
  std::vector<double> guard;               // the stability guards' state (StabilityGuard)
};

/// DIR/checkpoints/ckpt_<step>.h5 (step zero-padded to 12 digits).
std::filesystem::path checkpoint_path(const std::filesystem::path& run_dir, std::int64_t step);

/// The checkpoint files of DIR/checkpoints, newest (largest step) first.
std::vector<std::filesystem::path> list_checkpoints(const std::filesystem::path& run_dir);

/// The checkpoint a resume continues from: the newest that reads back whole.
struct FoundCheckpoint {
  std::filesystem::path file;
  CheckpointData data;
  std::vector<std::string> warnings;  // one per newer checkpoint that was damaged
};

/// Read the checkpoints of `run_dir`, newest first, and return the first that is whole; a
/// damaged one is skipped with a warning naming the file and the damage. Throws
/// CheckpointError (not damaged) naming the directory when it has no checkpoint or none
/// reads back, and for a checkpoint that is whole but cannot be used (another format).
FoundCheckpoint find_checkpoint(const std::filesystem::path& run_dir);

/// A scene stored beside a run (a checkpoint's or a result file's /meta): its text, file
/// name and --set overrides (one a line), then `more_overrides`, parsed again. Throws
/// SceneError as parse_scene does.
Scene stored_scene_again(const std::string& text, const std::string& path,
                         const std::string& overrides,
                         const std::vector<std::string>& more_overrides = {});

/// The scene a checkpoint was written with: its text, file name and --set overrides (then
/// `more_overrides`), parsed again. Throws SceneError as parse_scene does.
Scene checkpoint_scene(const CheckpointData& data,
                       const std::vector<std::string>& more_overrides = {});

/// Throw CheckpointError (not damaged) naming `file` and the first differing line when
/// `scene` is not the one the checkpoint was written with; only the [checkpoint] table may
/// differ.
void require_same_scene(const Scene& scene, const CheckpointData& data,
                        const std::filesystem::path& file);

/// Remove all but the newest `keep` checkpoints of `run_dir`, and leftover temporary files.
void prune_checkpoints(const std::filesystem::path& run_dir, std::int64_t keep);
/// Remove every checkpoint of `run_dir` (a new run replaces the previous run's).
void remove_checkpoints(const std::filesystem::path& run_dir);

}  // namespace htmsph
