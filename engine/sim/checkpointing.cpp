// Checkpoints: the state of a Simulation as sections of named arrays (engine/io/
// checkpoint_file.hpp), and the run directory's checkpoint files.
//   scene      text, path, overrides, resolved (the scene it was written with), version
//   run        step, time and the time loop's position (RunPosition)
//   particles  every allocated Particles array, by particle_arrays() (state/particles.hpp)
//   links      every Links array
//   mechanics, fracture, seepage, heat   each model's save()
#include <algorithm>
#include <cstdio>
#include <sstream>
#include <system_error>

#include "engine/scene/load.hpp"
#include "engine/sim/checkpointing.hpp"
#include "engine/sim/fracture.hpp"
#include "engine/sim/mechanics/mechanics_model.hpp"
#include "engine/sim/seepage.hpp"
#include "engine/sim/simulation.hpp"
#include "engine/sim/thermal.hpp"
#include "engine/version.hpp"

namespace htmsph {
namespace fs = std::filesystem;

namespace {

constexpr const char* kPrefix = "ckpt_";
constexpr const char* kSuffix = ".h5";

// Links: 13 arrays and one count, and the 3 float copies (derived: rounded again from the
// loaded doubles, not saved). A new array is saved below too.
static_assert(sizeof(Links) == 16 * sizeof(std::vector<double>) + sizeof(std::size_t),
              "a Links array was added or removed: save and load it in checkpointing.cpp "
              "(links_arrays) and update the count here");

template <typename LinksT>
auto links_arrays(LinksT& l) {
  return std::tuple{std::pair{"offsets", &l.offsets},     std::pair{"neighbour", &l.neighbour},
                    std::pair{"twin", &l.twin},           std::pair{"W", &l.W},
                    std::pair{"dWx", &l.dWx},             std::pair{"dWy", &l.dWy},
                    std::pair{"intact", &l.intact},       std::pair{"mode", &l.mode},
                    std::pair{"broken_step", &l.broken_step}, std::pair{"Bxx", &l.Bxx},
                    std::pair{"Bxy", &l.Bxy},             std::pair{"Byx", &l.Byx},
                    std::pair{"Byy", &l.Byy}};
}

/// The step of a checkpoint file name, or -1 for another name.
std::int64_t step_of(const fs::path& p) {
  const std::string name = p.filename().string();
  const std::string pre = kPrefix, suf = kSuffix;
  if (name.size() <= pre.size() + suf.size() || name.rfind(pre, 0) != 0 ||
      name.compare(name.size() - suf.size(), suf.size(), suf) != 0) {
    return -1;
  }
  const std::string digits = name.substr(pre.size(), name.size() - pre.size() - suf.size());
  if (digits.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stoll(digits);
}

std::string join_lines(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += s + "\n";
  return out;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

/// The resolved scene without its [checkpoint] table: what must agree for a resume.
std::vector<std::string> identity_lines(const std::string& resolved) {
  std::vector<std::string> out;
  bool skipping = false, in_table = false;
  for (const std::string& line : split_lines(resolved)) {
    if (!line.empty() && line.front() == '[') {
      in_table = true;
      skipping = line == "[checkpoint]";
    }
    if (skipping) continue;
    if (!in_table && line.rfind("checkpoint", 0) == 0 &&
        line.find_first_not_of(' ', 10) != std::string::npos &&
        line[line.find_first_not_of(' ', 10)] == '=') {
      continue;  // checkpoint = { ... } at the top
    }
    out.push_back(line);
  }
  return out;
}

}  // namespace

fs::path checkpoint_path(const fs::path& run_dir, std::int64_t step) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%s%012lld%s", kPrefix, static_cast<long long>(step), kSuffix);
  return run_dir / "checkpoints" / buf;
}

std::vector<fs::path> list_checkpoints(const fs::path& run_dir) {
  std::vector<std::pair<std::int64_t, fs::path>> found;
  std::error_code ec;
  for (fs::directory_iterator it(run_dir / "checkpoints", ec), end; !ec && it != end;
       it.increment(ec)) {
    if (const std::int64_t step = step_of(it->path()); step >= 0) found.emplace_back(step, it->path());
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<fs::path> out;
  for (auto& [step, path] : found) out.push_back(std::move(path));
  return out;
}

FoundCheckpoint find_checkpoint(const fs::path& run_dir) {
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) {
    throw CheckpointError(run_dir.string() + ": no such run directory", false);
  }
  const std::vector<fs::path> files = list_checkpoints(run_dir);
  if (files.empty()) {
    throw CheckpointError((run_dir / "checkpoints").string() +
                              ": no checkpoint to resume from (ckpt_<step>.h5; a run writes them "
                              "with [checkpoint] every_steps or every_wall, and when stopped by "
                              "SIGINT or SIGTERM)",
                          false);
  }
  FoundCheckpoint found;
  for (const fs::path& f : files) {
    try {
      found.data = read_checkpoint(f);
      for (const char* section : {"scene", "run", "particles", "links"}) {
        if (!found.data.has(section)) {
          throw CheckpointError(f.string() + ": damaged checkpoint: no section " + section, true);
        }
      }
      found.file = f;
      return found;
    } catch (const CheckpointError& e) {
      if (!e.damaged()) throw;
      found.warnings.push_back(std::string(e.what()) + "; skipped");
    }
  }
  std::string message = (run_dir / "checkpoints").string() + ": no checkpoint reads back whole:";
  for (const std::string& w : found.warnings) message += "\n  " + w;
  throw CheckpointError(message, false);
}

Scene stored_scene_again(const std::string& text, const std::string& path,
                         const std::string& overrides,
                         const std::vector<std::string>& more_overrides) {
  std::vector<std::string> all;
  for (std::string& line : split_lines(overrides)) {
    if (!line.empty()) all.push_back(std::move(line));
  }
  all.insert(all.end(), more_overrides.begin(), more_overrides.end());
  Scene scene = parse_scene(text, path, all);
  scene.source_path = path;
  return scene;
}

Scene checkpoint_scene(const CheckpointData& data,
                       const std::vector<std::string>& more_overrides) {
  const StateRecord& s = data.section("scene");
  return stored_scene_again(s.get_text("text"), s.get_text("path"), s.get_text("overrides"),
                            more_overrides);
}

void require_same_scene(const Scene& scene, const CheckpointData& data, const fs::path& file) {
  const StateRecord& s = data.section("scene");
  const std::vector<std::string> mine = identity_lines(scene.resolved_text);
  const std::vector<std::string> theirs = identity_lines(s.get_text("resolved"));
  if (mine == theirs) return;
  std::size_t k = 0;
  while (k < mine.size() && k < theirs.size() && mine[k] == theirs[k]) ++k;
  auto show = [](const std::vector<std::string>& v, std::size_t i) {
    return i < v.size() ? "'" + v[i] + "'" : std::string("(end)");
  };
  throw CheckpointError(
      file.string() + ": the scene differs from the one this checkpoint was written with "
                      "(resolved scene line " + std::to_string(k + 1) + ": the checkpoint has " +
          show(theirs, k) + ", this run " + show(mine, k) +
          "); only [checkpoint] may change on resume. Resume with the original scene and --set "
          "overrides, or with --resume DIR alone to use the checkpoint's own scene",
      false);
}

void prune_checkpoints(const fs::path& run_dir, std::int64_t keep) {
  const std::vector<fs::path> files = list_checkpoints(run_dir);
  std::error_code ec;
  for (std::size_t k = static_cast<std::size_t>(std::max<std::int64_t>(keep, 1)); k < files.size();
       ++k) {
    fs::remove(files[k], ec);
  }
  for (fs::directory_iterator it(run_dir / "checkpoints", ec), end; !ec && it != end;
       it.increment(ec)) {
    if (it->path().extension() == ".tmp") {
      std::error_code ignored;
      fs::remove(it->path(), ignored);
    }
  }
}

void remove_checkpoints(const fs::path& run_dir) {
  std::error_code ec;
  for (const fs::path& f : list_checkpoints(run_dir)) fs::remove(f, ec);
  prune_checkpoints(run_dir, 1);  // and temporary files
}

CheckpointData Simulation::capture(const RunPosition& pos) {
  CheckpointData data;
  {
    StateRecord& s = data.add("scene");
    s.put_text("text", scene_.source_text);
    s.put_text("path", scene_.source_path);
    s.put_text("overrides", join_lines(scene_.overrides));
    s.put_text("resolved", scene_.resolved_text);
    s.put_text("version", std::string(version()) + " (" + std::string(git_revision()) + ")");
  }
  {
    StateRecord& r = data.add("run");
    r.put("step", state_.step);
    r.put("time", state_.time);
    r.put("stage", static_cast<std::int64_t>(pos.stage));
    r.put("stage_step", pos.stage_step);
    r.put("last_frame_step", pos.last_frame_step);
    r.put("last_sampled", pos.last_sampled);
    r.put("stage_steps", pos.stage_steps);
    r.put("frames", pos.result.frames);
    std::vector<std::string> names;
    std::vector<std::int64_t> rows;
    for (const auto& [name, count] : pos.result.monitor_rows) {
      names.push_back(name);
      rows.push_back(count);
    }
    r.put_text("monitor_names", join_lines(names));
    r.put("monitor_rows", rows);
    r.put("guard", pos.guard);
  }
  {
    StateRecord& p = data.add("particles");
    for (const ParticleArray& a : particle_arrays(state_.particles)) {
      std::visit([&](const auto* v) { if (!v->empty()) p.put(std::string(a.name), *v); }, a.array);
    }
  }
  {
    StateRecord& l = data.add("links");
    std::apply([&](const auto&... e) { (l.put(e.first, *e.second), ...); },
               links_arrays(state_.links));
    l.put("singular_corrections", static_cast<std::int64_t>(state_.links.singular_corrections));
  }
  if (mechanics_) mechanics_->save(data.add("mechanics"));
  if (fracture_) fracture_->save(data.add("fracture"));
  if (seepage_) seepage_->save(data.add("seepage"));
  if (thermal_) thermal_->save(data.add("heat"));
  return data;
}

RunPosition Simulation::restore(const CheckpointData& data) {
  {
    const StateRecord& p = data.section("particles");
    std::vector<ParticleArray> arrays = particle_arrays(state_.particles);
    for (const auto& entry : p.arrays) {
      const auto& key = entry.first;  // not a structured binding: clang 14 cannot capture one
      const bool known = std::any_of(arrays.begin(), arrays.end(),
                                     [&](const ParticleArray& a) { return a.name == key; });
      bool allocated = false;
      for (const ParticleArray& a : arrays) {
        if (a.name == key) std::visit([&](auto* v) { allocated = !v->empty(); }, a.array);
      }
      if (!known || !allocated) {
        throw CheckpointError("checkpoint holds particle array '" + key +
                                  "', which this run does not have (another scene or version?)",
                              false);
      }
    }
    for (const ParticleArray& a : arrays) {
      std::visit(
          [&](auto* v) {
            if (!v->empty()) p.get_into(a.name, *v);
          },
          a.array);
    }
  }
  {
    const StateRecord& l = data.section("links");
    std::apply([&](const auto&... e) { (l.get_into(e.first, *e.second), ...); },
               links_arrays(state_.links));
    state_.links.singular_corrections =
        static_cast<std::size_t>(l.get_int("singular_corrections"));
    set_float_copies(state_.links, !state_.links.dWxf.empty());
  }
  auto model = [&](auto* m, const char* name) {
    if (m == nullptr && data.has(name)) {
      throw CheckpointError(std::string("checkpoint holds a ") + name +
                                " model, which this run does not have",
                            false);
    }
    if (m != nullptr) m->load(data.section(name));
  };
  model(mechanics_.get(), "mechanics");
  model(fracture_.get(), "fracture");
  model(seepage_.get(), "seepage");
  model(thermal_.get(), "heat");

  const StateRecord& r = data.section("run");
  state_.step = r.get_int("step");
  state_.time = r.get_double("time");
  RunPosition pos;
  pos.stage = static_cast<std::size_t>(r.get_int("stage"));
  pos.stage_step = r.get_int("stage_step");
  pos.last_frame_step = r.get_int("last_frame_step");
  pos.last_sampled = r.get<std::int64_t>("last_sampled");
  pos.stage_steps = r.get<std::int64_t>("stage_steps");
  pos.result.frames = r.get_int("frames");
  const std::vector<std::string> names = split_lines(r.get_text("monitor_names"));
  const std::vector<std::int64_t>& rows = r.get<std::int64_t>("monitor_rows");
  if (names.size() != rows.size() || names.size() != scene_.monitors.size() ||
      pos.last_sampled.size() != names.size() || pos.stage >= scene_.stages.size() ||
      pos.stage_steps.size() != pos.stage) {
    throw CheckpointError("checkpoint's run position does not fit this scene (" +
                              std::to_string(names.size()) + " monitors, stage " +
                              std::to_string(pos.stage) + ")",
                          false);
  }
  for (std::size_t m = 0; m < names.size(); ++m) pos.result.monitor_rows.emplace_back(names[m], rows[m]);
  pos.guard = r.get<double>("guard");
  return pos;
}

}  // namespace htmsph
