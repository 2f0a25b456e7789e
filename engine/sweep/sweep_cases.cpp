// Sweep cases: the axes' values -> one case a combination (overrides in order: the sweep's
// sets, then one a axis), and every case's scene loaded and checked before anything runs,
// its errors restated to point at the sweep file's line that made them.
#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include "engine/scene/toml_reader.hpp"
#include "engine/sim/time_step.hpp"
#include "engine/sweep/sweep_file.hpp"

namespace htmsph::sweep {

namespace {

using scene_detail::index_path;
using scene_detail::quote;

/// A case's id: its index, zero-padded to four digits (more when the sweep has more cases).
std::string id_of(std::size_t index, std::size_t count) {
  std::size_t width = 4;
  for (std::size_t c = count > 0 ? count - 1 : 0; c >= 10000; c /= 10) ++width;
  std::string digits = std::to_string(index);
  return std::string(width > digits.size() ? width - digits.size() : 0, '0') + digits;
}

// ---------------------------------------------------------------- case errors

/// The found and allowed parts of a SceneError with a key: "FILE:LINE: key 'K': found F; allowed A".
std::pair<std::string, std::string> parts_of(const SceneError& e) {
  const std::string what = e.what();
  const std::string head = "key '" + e.key() + "': found ";
  const std::size_t h = what.find(head);
  if (h == std::string::npos) return {what, ""};
  std::string rest = what.substr(h + head.size());
  const std::size_t a = rest.rfind("; allowed ");
  if (a == std::string::npos) return {rest, ""};
  return {rest.substr(0, a), rest.substr(a + 10)};
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) {
    s.replace(p, from.size(), to);
  }
  return s;
}

/// A case's SceneError restated for the sweep: an error an override made points at the
/// sweep file's line for it; one in the base scene keeps its file and line. Both name the case.
[[noreturn]] void case_error(const SweepSpec& spec, const Case& c, const SceneError& e) {
  const std::string sweep_file = spec.file.string();
  const std::string case_note = " [sweep case " + c.id + "]";
  auto [found, allowed] = parts_of(e);
  // which override, if any: the error's key is one an override set
  auto source_of = [&](std::size_t k, int& line, std::string& label) {
    if (k < spec.set.size()) {
      line = spec.set[k].line;
      label = line > 0 ? "set" : "--set";
    } else {
      line = spec.axes[k - spec.set.size()].line;
      label = index_path("axis", k - spec.set.size());
    }
  };
  if (e.file() != "--set" && !e.key().empty()) {
    for (std::size_t k = c.overrides.size(); k-- > 0;) {  // the last override of a key wins
      const std::string& o = c.overrides[k];
      const std::size_t eq = o.find('=');
      std::string key = o.substr(0, eq);
      while (!key.empty() && key.back() == ' ') key.pop_back();
      if (key != e.key()) continue;
      int line = 0;
      std::string label;
      source_of(k, line, label);
      if (line == 0) break;
      throw SceneError(sweep_file, line, e.key(),
                       found + " (set by " + label + " '" + o + "'; the scene's line " + std::to_string(e.line()) +
                           " in " + e.file() + ")" + case_note,
                       allowed);
    }
  }
  if (e.file() != "--set") {
    if (e.key().empty()) {  // "FILE[:LINE]: WHAT"
      const std::string what = e.what();
      const std::size_t colon = what.find(": ", e.file().size());
      throw SceneError(e.file(), e.line(), "", what.substr(colon == std::string::npos ? 0 : colon + 2) + case_note, "");
    }
    throw SceneError(e.file(), e.line(), e.key(), found + case_note, allowed);
  }
  // which override: the message quotes it as --set 'TEXT'
  const std::string what = e.what();
  int line = 0;
  std::string label = "--set";
  for (std::size_t k = 0; k < c.overrides.size(); ++k) {
    if (what.find("--set '" + c.overrides[k] + "'") == std::string::npos) continue;
    source_of(k, line, label);
    break;
  }
  if (line == 0) throw SceneError("--set", 0, e.key(), found + case_note, allowed);
  found = replace_all(found, "--set '", label + " '");
  throw SceneError(sweep_file, line, e.key(), found + case_note, allowed);
}

/// The columns a summary may read of a monitor: its quantities (a line's: "q[k]" for each
/// point, and "q[*]", the mean over the points).
std::vector<std::string> monitor_columns(const Monitor& m) {
  std::vector<std::string> out;
  if (m.kind == MonitorKind::point) return m.quantities;
  for (const auto& q : m.quantities) out.push_back(q + "[*]");
  for (int k = 0; k < m.points; ++k) {
    for (const auto& q : m.quantities) out.push_back(q + "[" + std::to_string(k) + "]");
  }
  return out;
}

void check_summary(const SweepSpec& spec, const Case& c, const Scene& scene, const Summary& s) {
  const std::string file = spec.file.string();
  const std::string key = "summary." + s.name;
  const std::string in_case = " in the scene of case " + c.id;
  if (s.source == SummarySource::monitor) {
    std::vector<std::string> names;
    for (const Monitor& m : scene.monitors) {
      names.push_back(m.name);
      if (m.name != s.monitor) continue;
      const auto columns = monitor_columns(m);
      if (!scene_detail::contains(columns, s.column)) {
        throw SceneError(file, s.line, key + ".column",
                         scene_detail::unknown_name(s.column, columns) + in_case,
                         "a column of monitor '" + s.monitor + "': " +
                             scene_detail::join(std::vector<std::string>(
                                 columns.begin(), columns.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(columns.size(), 12)))) +
                             (columns.size() > 12 ? ", ..." : ""));
      }
      return;
    }
    throw SceneError(file, s.line, key + ".monitor", "no monitor " + scene_detail::unknown_name(s.monitor, names) + in_case,
                     names.empty() ? std::string("a monitor of the scene (it has none)")
                                   : "a monitor of the scene: " + scene_detail::join(names));
  }
  if (s.source == SummarySource::field) {
    std::vector<std::string> written = scene.output.fields;
    if (!scene_detail::contains(written, s.field)) {
      throw SceneError(file, s.line, key + ".field", quote(s.field) + ", which the scene's frames do not hold" + in_case,
                       "a field of [output] fields: " + scene_detail::join(written));
    }
    return;
  }
  if (!scene.physics.fracture) {
    throw SceneError(file, s.line, key + ".links", "a links figure" + in_case + ", which has no fracture",
                     "links figures only for scenes with physics.fracture = true");
  }
}

}  // namespace

std::string axis_override(const Axis& a, std::size_t v) { return a.key + "=" + a.values[v].toml; }

std::vector<Case> expand_cases(SweepSpec& spec, const std::vector<std::string>& command_line_sets) {
  for (const auto& s : command_line_sets) spec.set.push_back({s, 0});
  // groups in order of first appearance; each group's axes share one value index
  std::vector<std::vector<std::size_t>> groups;
  std::map<std::string, std::size_t> group_of;
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    const std::string& g = spec.axes[a].group;
    if (!g.empty() && group_of.count(g)) {
      groups[group_of[g]].push_back(a);
      continue;
    }
    if (!g.empty()) group_of[g] = groups.size();
    groups.push_back({a});
  }
  std::size_t count = 1;
  for (const auto& g : groups) count *= spec.axes[g.front()].values.size();
  std::vector<Case> cases(count);
  for (std::size_t i = 0; i < count; ++i) {
    Case& c = cases[i];
    c.index = i;
    c.id = id_of(i, count);
    c.value.assign(spec.axes.size(), 0);
    std::size_t rest = i;
    for (std::size_t g = groups.size(); g-- > 0;) {  // the last group varies fastest
      const std::size_t n = spec.axes[groups[g].front()].values.size();
      for (std::size_t a : groups[g]) c.value[a] = rest % n;
      rest /= n;
    }
    for (const auto& s : spec.set) c.overrides.push_back(s.text);
    for (std::size_t a = 0; a < spec.axes.size(); ++a) c.overrides.push_back(axis_override(spec.axes[a], c.value[a]));
  }
  return cases;
}

void resolve_cases(const SweepSpec& spec, std::vector<Case>& cases) {
  std::ifstream in(spec.scene, std::ios::binary);
  if (!in) {
    throw SceneError(spec.file.string(), spec.scene_line, "scene", quote(spec.scene.string()) + ": cannot open",
                     "a readable scene file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  const std::string base = text.str();
  const std::string base_name = spec.scene.string();
  for (Case& c : cases) {
    try {
      const Scene scene = parse_scene(base, base_name, c.overrides);
      for (std::size_t s = 0; s < scene.stages.size(); ++s) (void)plan_stage(scene, s);
      for (const Summary& s : spec.summaries) check_summary(spec, c, scene, s);
      c.resolved_scene = scene.resolved_text;
    } catch (const SceneError& e) {
      if (e.file() == spec.file.string()) throw;  // a summary's own message
      case_error(spec, c, e);
    }
  }
}

}  // namespace htmsph::sweep
