#pragma once
// A sweep file (docs/SWEEP.md): a base scene, fixed overrides, axes over scene keys (the
// --set key syntax) and the summary figures of each case; its expansion into cases, and the
// check of every case's scene before any case runs.
//
// Errors are SceneErrors in the scene format's form, naming the sweep file and line:
//   sweep.toml:14: key 'axis[0].range.count': found 0; allowed an integer >= 1
// and, for a case whose scene refuses an axis value, the sweep file's axis line, the scene
// key and the case:
//   sweep.toml:12: key 'materials.rock.cohesio': found an unknown key ... (from axis[0] ..., case 0003); allowed ...
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace htmsph::sweep {

/// One value an axis takes: the override value in TOML syntax and, where it is a number
/// or a "number unit" string, that number (in the axis's `unit`) for the summary table.
struct AxisValue {
  std::string toml;               // "5", "0.25", "\"5 MPa\"", "true", "[0, -9.81]"
  std::optional<double> number;   // 5 for "5 MPa" when the axis unit is "MPa"
};

enum class AxisKind { values, linear, log, random };

/// An axis: a scene key and the values it takes. Axes of one `group` advance together
/// (zipped); groups combine as a Cartesian product, the first group varying slowest.
struct Axis {
  std::string key;                // scene key path, as --set writes it: "stage[2].steps"
  AxisKind kind = AxisKind::values;
  std::string unit;               // the unit of every value's number ("MPa"); "" for plain
                                  // numbers, or when the values have no common unit
  std::vector<AxisValue> values;
  std::string group;              // "" : a group of its own
  int line = 0;                   // of the [[axis]] table in the sweep file
};

/// Where a summary figure comes from.
enum class SummarySource {
  monitor,  // a column of a monitor table (DIR/cases/ID/monitors/NAME.csv)
  field,    // a field of the last frame, over the particles still in the rock
  links,    // the /links crack summary at the end of the run
};
enum class SummaryStat { final_value, initial, max, min, mean, max_abs };
enum class LinkFigure { damage_ratio, broken, tension, shear, crack_length };

struct Summary {
  std::string name;
  SummarySource source = SummarySource::monitor;
  std::string monitor, column;      // monitor: its name and column ("uy", "T", "syy[3]")
  std::string field;                // field: frame dataset ("D", "sigma", "u", "p", "T", ...)
  int component = -1;               // field: column of a multi-column field; -1 magnitude
  LinkFigure links = LinkFigure::damage_ratio;
  SummaryStat stat = SummaryStat::final_value;
  int line = 0;                     // of the [[summary]] table
};

/// A fixed override of every case, with the line that gave it (0: the command line).
struct FixedOverride {
  std::string text;                 // "key=value"
  int line = 0;
};

struct SweepSpec {
  std::filesystem::path file;       // the sweep file as given
  std::string text;                 // its text, verbatim
  std::string title;
  std::filesystem::path scene;      // the base scene (relative paths resolved against the
                                    // sweep file's folder)
  int scene_line = 0;
  std::vector<FixedOverride> set;   // the sweep's `set`, then the command line's --set
  std::vector<Axis> axes;
  std::vector<Summary> summaries;
  std::optional<double> timeout;    // s per case; absent: none
};

/// One case: a value of every axis.
struct Case {
  std::size_t index = 0;
  std::string id;                       // zero-padded index: "0003" (DIR/cases/0003)
  std::vector<std::size_t> value;       // index into axes[a].values, per axis
  std::vector<std::string> overrides;   // the fixed overrides, then "key=value" per axis
  std::string resolved_scene;           // the scene after the overrides (resolve_cases)
};

/// Most cases one sweep may have.
inline constexpr std::size_t max_cases = 1000000;

/// Read a sweep file. Throws SceneError naming the file, line and key.
SweepSpec load_sweep(const std::filesystem::path& file);
/// The same from text; `file` names it and anchors the base scene path.
SweepSpec parse_sweep(std::string_view text, const std::filesystem::path& file);

/// The cases of a sweep in order: groups as a Cartesian product, the first varying slowest.
/// `command_line_sets` ("key=value") apply to every case after the sweep's own `set` (they
/// are appended to spec.set, line 0).
std::vector<Case> expand_cases(SweepSpec& spec, const std::vector<std::string>& command_line_sets = {});

/// Load every case's scene (base scene + overrides), plan its stages and check the summaries
/// against it; fill each case's resolved_scene. Throws SceneError naming the sweep file and
/// line for what an override or summary made wrong, the base scene's file and line (and the
/// case) for the rest. Nothing runs before all cases pass.
void resolve_cases(const SweepSpec& spec, std::vector<Case>& cases);

/// "key=value" of axis `a` at value `v`.
std::string axis_override(const Axis& a, std::size_t v);

/// Where a summary figure comes from, in words ("monitor arch_1 column T, final").
std::string summary_source_text(const Summary& s);

}  // namespace htmsph::sweep
