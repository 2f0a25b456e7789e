// Sweep files: TOML -> SweepSpec (checked reads shared with the scene parser); the cases
// the axes make and their checks are in sweep_cases.cpp.
#include "engine/sweep/sweep_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <system_error>

#include "engine/scene/toml_reader.hpp"
#include "engine/sim/time_step.hpp"
#include "engine/text.hpp"

namespace htmsph::sweep {

namespace {

using scene_detail::Context;
using scene_detail::format_number;
using scene_detail::index_path;
using scene_detail::quote;
using scene_detail::TableReader;

// ---------------------------------------------------------------- values

/// A double as a TOML value that reads back to the same number (an integral value as a
/// TOML integer, which every quantity key accepts).
std::string toml_number(double v) { return format_number(v); }

/// A number or "number unit" from a sweep file: a TOML number, or a string that starts
/// with a number; the unit is the rest of the string (checked by the scene when it loads).
struct Scalar {
  double value = 0;
  std::string unit;
  bool integer = false;  // a TOML integer
};

Scalar read_scalar(const TableReader& t, std::string_view key, bool required) {
  const std::string allowed =
      "a number, or a string \"NUMBER UNIT\" (e.g. \"5 MPa\"; start and stop in one unit)";
  const toml::node* n = t.get(key);
  if (n == nullptr) {
    if (required) t.missing(key, allowed);
    return {};
  }
  Scalar s;
  if (const auto* i = n->as_integer()) {
    s.value = static_cast<double>(i->get());
    s.integer = true;
    return s;
  }
  if (const auto* f = n->as_floating_point()) {
    s.value = f->get();
    if (!std::isfinite(s.value)) t.fail(key, "the non-finite number " + format_number(s.value), allowed);
    return s;
  }
  const auto* str = n->as_string();
  if (str == nullptr) t.fail(key, Context::describe(*n), allowed);
  std::string_view text = str->get();
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (!text.empty() && text.front() == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, s.value);
  if (ec != std::errc{} || !std::isfinite(s.value)) {
    t.fail(key, "the string " + quote(std::string(text)) + ", which does not start with a number", allowed);
  }
  std::string_view unit(ptr, static_cast<std::size_t>(last - ptr));
  while (!unit.empty() && unit.front() == ' ') unit.remove_prefix(1);
  while (!unit.empty() && unit.back() == ' ') unit.remove_suffix(1);
  s.unit = std::string(unit);
  return s;
}

/// A computed value to 15 significant digits: 3.4, not 3.4000000000000004 (0.4 + 3).
double tidy(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  double out = v;
  std::from_chars(buf, buf + std::strlen(buf), out);
  return out;
}

AxisValue value_of(double v, const std::string& unit) {
  AxisValue out;
  out.number = v;
  out.toml = unit.empty() ? toml_number(v) : toml_string_literal(format_number(v) + " " + unit);
  return out;
}

/// The TOML text of any node (a value of a `values` list).
std::string toml_text(const toml::node& n) {
  if (const auto* s = n.as_string()) return toml_string_literal(s->get());
  if (const auto* i = n.as_integer()) return std::to_string(i->get());
  if (const auto* f = n.as_floating_point()) return toml_number(f->get());
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  std::ostringstream os;
  if (const auto* a = n.as_array()) {
    os << toml::toml_formatter(*a, toml::format_flags::none);
  } else if (const auto* t = n.as_table()) {
    toml::table copy = *t;
    copy.is_inline(true);
    os << toml::toml_formatter(copy, toml::format_flags::none);
  }
  return os.str();
}

// ---------------------------------------------------------------- axes

/// Random numbers that do not depend on the platform: splitmix64, 53-bit uniforms in [0, 1).
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  double uniform() {
    state_ += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t state_;
};

std::string common_unit(const TableReader& t, const Scalar& a, const Scalar& b,
                        std::string_view a_key, std::string_view b_key) {
  if (a.unit != b.unit) {
    t.fail(b_key, quote(b.unit) + " as the unit, " + quote(a.unit) + " for '" + std::string(a_key) + "'",
           "the same unit for " + std::string(a_key) + " and " + std::string(b_key) +
               " (write both in one unit, e.g. \"0 MPa\" and \"15 MPa\")");
  }
  return a.unit;
}

void read_range(const TableReader& ax, Axis& axis) {
  const toml::table* rt = ax.subtable("range");
  const TableReader r(ax.context(), *rt, ax.key_path("range"), {"start", "stop", "count", "spacing"});
  const Scalar start = read_scalar(r, "start", true);
  const Scalar stop = read_scalar(r, "stop", true);
  axis.unit = common_unit(r, start, stop, "start", "stop");
  const auto count = r.integer("count", 1);
  if (!count) r.missing("count", "an integer >= 1 (the number of values, ends included)");
  if (*count > static_cast<std::int64_t>(max_cases)) {
    r.fail("count", std::to_string(*count), "an integer from 1 to " + std::to_string(max_cases));
  }
  const bool log = r.choice("spacing", {"linear", "log"}).value_or(0) == 1;
  axis.kind = log ? AxisKind::log : AxisKind::linear;
  if (log && !(start.value > 0 && stop.value > 0)) {
    r.fail(start.value > 0 ? "stop" : "start",
           format_number(start.value > 0 ? stop.value : start.value),
           "start > 0 and stop > 0 for spacing = \"log\"");
  }
  const auto n = static_cast<std::size_t>(*count);
  if (n == 1 && start.value != stop.value) {
    r.fail("count", "1 with start != stop", "count >= 2, or start = stop for one value");
  }
  const bool integers = !log && start.integer && stop.integer && axis.unit.empty() &&
                        (n == 1 || std::fmod(stop.value - start.value, static_cast<double>(n - 1)) == 0);
  for (std::size_t i = 0; i < n; ++i) {
    double v = start.value;
    if (i + 1 == n) {
      v = stop.value;
    } else if (i > 0) {
      const double f = static_cast<double>(i) / static_cast<double>(n - 1);
      v = tidy(log ? start.value * std::pow(stop.value / start.value, f)
                   : start.value + (stop.value - start.value) * f);
    }
    if (integers) {
      const auto step = static_cast<std::int64_t>((stop.value - start.value) / static_cast<double>(n > 1 ? n - 1 : 1));
      v = start.value + static_cast<double>(static_cast<std::int64_t>(i) * step);
    }
    axis.values.push_back(value_of(v, axis.unit));
  }
}

void read_random(const TableReader& ax, Axis& axis) {
  const toml::table* rt = ax.subtable("random");
  const TableReader r(ax.context(), *rt, ax.key_path("random"),
                      {"min", "max", "count", "seed", "spacing", "integer"});
  const Scalar lo = read_scalar(r, "min", true);
  const Scalar hi = read_scalar(r, "max", true);
  axis.unit = common_unit(r, lo, hi, "min", "max");
  if (!(hi.value >= lo.value)) r.fail("max", format_number(hi.value), "max >= min = " + format_number(lo.value));
  const auto count = r.integer("count", 1);
  if (!count) r.missing("count", "an integer >= 1 (the number of samples)");
  if (*count > static_cast<std::int64_t>(max_cases)) {
    r.fail("count", std::to_string(*count), "an integer from 1 to " + std::to_string(max_cases));
  }
  const auto seed = static_cast<std::uint64_t>(r.integer("seed", 0).value_or(0));
  const bool log = r.choice("spacing", {"linear", "log"}).value_or(0) == 1;
  const bool integer = r.boolean("integer").value_or(false);
  if (log && !(lo.value > 0)) r.fail("min", format_number(lo.value), "min > 0 for spacing = \"log\"");
  if (integer && (log || !lo.integer || !hi.integer || !axis.unit.empty())) {
    r.fail("integer", "true with " + std::string(log ? "spacing = \"log\"" : "non-integer min or max"),
           "integer = true with integer min and max (TOML integers, no unit) and linear spacing");
  }
  axis.kind = AxisKind::random;
  Random rng(seed);
  for (std::int64_t i = 0; i < *count; ++i) {
    const double u = rng.uniform();
    double v = 0;
    if (integer) {
      const double span = hi.value - lo.value + 1;
      v = lo.value + std::min(std::floor(u * span), span - 1);
    } else if (log) {
      v = std::exp(std::log(lo.value) + u * (std::log(hi.value) - std::log(lo.value)));
    } else {
      v = lo.value + u * (hi.value - lo.value);
    }
    axis.values.push_back(value_of(integer ? v : tidy(v), axis.unit));
  }
}

void read_values(const TableReader& ax, Axis& axis) {
  const toml::node* n = ax.get("values");
  const std::string allowed = "a non-empty array of TOML values ([2, 5, 10] or [\"1 MPa\", \"2 MPa\"])";
  const auto* a = n->as_array();
  if (a == nullptr || a->empty()) ax.fail("values", Context::describe(*n), allowed);
  axis.kind = AxisKind::values;
  // a common unit: every element a number, or every element "number UNIT" with one UNIT
  std::optional<std::string> unit;
  bool numeric = true;
  std::vector<double> numbers;
  for (const auto& e : *a) {
    AxisValue v;
    v.toml = toml_text(e);
    if (e.is_integer() || e.is_floating_point()) {
      numbers.push_back(e.value<double>().value_or(0));
      if (unit && !unit->empty()) numeric = false;
      unit = unit.value_or("");
    } else if (const auto* s = e.as_string()) {
      double x = 0;
      std::string_view text = s->get();
      const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
      std::string_view rest(ptr, static_cast<std::size_t>(text.data() + text.size() - ptr));
      while (!rest.empty() && rest.front() == ' ') rest.remove_prefix(1);
      if (ec != std::errc{} || rest.empty() || (unit && *unit != rest)) {
        numeric = false;
      } else {
        unit = std::string(rest);
        numbers.push_back(x);
      }
    } else {
      numeric = false;
    }
    axis.values.push_back(std::move(v));
  }
  if (numeric && numbers.size() == axis.values.size()) {
    axis.unit = unit.value_or("");
    for (std::size_t i = 0; i < numbers.size(); ++i) axis.values[i].number = numbers[i];
  }
}

Axis read_axis(const Context& ctx, const toml::table& t, const std::string& path) {
  const TableReader ax(ctx, t, path, {"key", "values", "range", "random", "group"});
  Axis axis;
  axis.line = ax.where().line;
  axis.key = ax.required_string("key", "a scene key as --set writes it, e.g. \"materials.rock.cohesion\" or \"stage[2].steps\"");
  if (axis.key.empty() || axis.key.find('=') != std::string::npos) {
    ax.fail("key", quote(axis.key), "a scene key path without '=' (the values come from values, range or random)");
  }
  const int forms = int{ax.has("values")} + int{ax.has("range")} + int{ax.has("random")};
  if (forms != 1) {
    ax.fail(forms == 0 ? "key" : "values",
            forms == 0 ? "no values" : "more than one of values, range and random",
            "exactly one of values = [...], range = { start, stop, count, spacing } and "
            "random = { min, max, count, seed, spacing, integer }");
  }
  if (ax.has("values")) read_values(ax, axis);
  if (ax.has("range")) read_range(ax, axis);
  if (ax.has("random")) read_random(ax, axis);
  if (const auto g = ax.string("group")) {
    if (!scene_detail::is_identifier(*g)) {
      ax.fail("group", quote(*g), "a name of letters, digits and underscores (axes with one group are zipped)");
    }
    axis.group = *g;
  }
  return axis;
}

// ---------------------------------------------------------------- summaries

Summary read_summary(const Context& ctx, const toml::table& t, const std::string& path) {
  const TableReader s(ctx, t, path, {"name", "monitor", "column", "field", "component", "links", "stat"});
  Summary out;
  out.line = s.where().line;
  const std::string name_rule = "a name of letters, digits and underscores, unique among the summaries";
  out.name = s.required_string("name", name_rule);
  if (!scene_detail::is_identifier(out.name)) s.fail("name", quote(out.name), name_rule);
  for (const char* reserved : {"case", "status", "wall_s", "error"}) {
    if (out.name == reserved) s.fail("name", quote(out.name), name_rule + " other than case, status, wall_s, error");
  }
  const int forms = int{s.has("monitor")} + int{s.has("field")} + int{s.has("links")};
  if (forms != 1) {
    s.fail(forms == 0 ? "name" : "field", forms == 0 ? "no source" : "more than one source",
           "exactly one of monitor = \"NAME\" (with column), field = \"NAME\" and links = \"FIGURE\"");
  }
  const std::vector<std::string> all_stats{"final", "initial", "max", "min", "mean", "max_abs"};
  auto stat = [&](const std::vector<std::string>& allowed, std::size_t fallback) {
    const auto c = s.choice("stat", allowed);
    const std::string& name = allowed[c.value_or(fallback)];
    const auto it = std::find(all_stats.begin(), all_stats.end(), name);
    return static_cast<SummaryStat>(it - all_stats.begin());
  };
  if (s.has("monitor")) {
    out.source = SummarySource::monitor;
    out.monitor = *s.string("monitor");
    out.column = canonical_column(
        s.required_string("column", "a column of the monitor: one of its quantities (a line monitor's: \"q[k]\")"));
    out.stat = stat(all_stats, 0);
    if (s.has("component")) s.fail("component", "a key of field summaries", "for a monitor: name, monitor, column, stat");
  } else if (s.has("field")) {
    out.source = SummarySource::field;
    out.field = *s.string("field");
    const std::vector<std::string> fields = frame_field_names();
    if (!scene_detail::contains(fields, out.field)) {
      s.fail("field", scene_detail::unknown_name(out.field, fields), "a frame field: " + scene_detail::join(fields));
    }
    const bool tensor = out.field == "sigma";
    const bool vector = out.field == "u" || out.field == "v" || out.field == "vw";
    if (tensor) {
      const auto c = s.choice("component", {"xx", "yy", "xy", "zz"});
      if (!c) s.missing("component", "for sigma one of \"xx\", \"yy\", \"xy\", \"zz\"");
      out.component = static_cast<int>(*c);
    } else if (vector) {
      const auto c = s.choice("component", {"x", "y", "magnitude"});
      out.component = c && *c < 2 ? static_cast<int>(*c) : -1;
    } else if (s.has("component")) {
      s.fail("component", "a component of the scalar field " + quote(out.field),
             "component only for sigma (xx, yy, xy, zz) and u, v, vw (x, y, magnitude)");
    }
    out.stat = stat({"max", "min", "mean", "max_abs"}, 0);
  } else {
    out.source = SummarySource::links;
    const auto c = s.choice("links", {"damage_ratio", "broken", "tension", "shear", "crack_length"});
    out.links = static_cast<LinkFigure>(*c);
    if (s.has("stat")) s.fail("stat", "a stat for a links figure", "no stat: a links figure is the state at the end of the run");
    if (s.has("column") || s.has("component")) {
      s.fail(s.has("column") ? "column" : "component", "a key of another source", "for links: name, links");
    }
  }
  if (out.source != SummarySource::monitor && s.has("column")) {
    s.fail("column", "a key of monitor summaries", "for a field: name, field, component, stat");
  }
  return out;
}

/// set = ["KEY=VALUE", ...]: the overrides every case applies first.
void read_sets(const Context& ctx, const TableReader& top, SweepSpec& spec) {
  if (const auto sets = top.strings("set")) {
    for (std::size_t i = 0; i < sets->size(); ++i) {
      const std::string& s = (*sets)[i];
      const toml::node& node = top.element("set", i);
      const std::size_t eq = s.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == s.size()) {
        ctx.fail(node, index_path("set", i), quote(s),
                 "\"KEY.PATH=VALUE\" as --set writes it, e.g. \"stage[2].steps=100\"");
      }
      spec.set.push_back({s, ctx.where(node).line});
    }
  }
}

/// [[axis]]: each scene key on one axis; zipped axes (one group) of one length.
void read_axes(const Context& ctx, const TableReader& top, SweepSpec& spec) {
  const auto axes = top.table_array("axis");
  std::map<std::string, int> seen;
  for (std::size_t i = 0; i < axes.size(); ++i) {
    Axis a = read_axis(ctx, *axes[i], index_path("axis", i));
    if (const auto it = seen.find(a.key); it != seen.end()) {
      ctx.fail(*axes[i]->get("key"), index_path("axis", i) + ".key",
               quote(a.key) + ", which axis at line " + std::to_string(it->second) + " already sweeps",
               "each scene key on one axis (zip axes with group = \"NAME\")");
    }
    seen[a.key] = a.line;
    spec.axes.push_back(std::move(a));
  }
  // zipped axes: one length per group
  std::map<std::string, std::size_t> group_size;
  for (std::size_t i = 0; i < spec.axes.size(); ++i) {
    const Axis& a = spec.axes[i];
    if (a.group.empty()) continue;
    const auto [it, fresh] = group_size.emplace(a.group, a.values.size());
    if (!fresh && it->second != a.values.size()) {
      ctx.fail(*axes[i]->get("group"), index_path("axis", i) + ".group",
               quote(a.group) + " with " + std::to_string(a.values.size()) + " values",
               "the same number of values on every axis of a group: " + std::to_string(it->second) +
                   " for group " + quote(a.group));
    }
  }
}

/// [[summary]]: the figures of each case, names unique.
void read_summaries(const Context& ctx, const TableReader& top, SweepSpec& spec) {
  const auto summaries = top.table_array("summary");
  for (std::size_t i = 0; i < summaries.size(); ++i) {
    Summary s = read_summary(ctx, *summaries[i], index_path("summary", i));
    for (const Summary& other : spec.summaries) {
      if (other.name == s.name) {
        ctx.fail(*summaries[i]->get("name"), index_path("summary", i) + ".name", quote(s.name) + " again",
                 "a name unique among the summaries");
      }
    }
    spec.summaries.push_back(std::move(s));
  }
}

/// The number of cases, before anything is expanded: at most max_cases.
void check_case_count(const TableReader& top, const SweepSpec& spec) {
  double cases = 1;
  std::map<std::string, bool> counted;
  for (const Axis& a : spec.axes) {
    if (!a.group.empty() && counted[a.group]) continue;
    if (!a.group.empty()) counted[a.group] = true;
    cases *= static_cast<double>(a.values.size());
  }
  if (cases > static_cast<double>(max_cases)) {
    top.fail("axis", format_number(cases) + " cases", "at most " + std::to_string(max_cases) + " cases in one sweep");
  }
}

}  // namespace

// ---------------------------------------------------------------- public

SweepSpec parse_sweep(std::string_view text, const std::filesystem::path& file) {
  const std::string file_name = file.string();
  const toml::table root = scene_detail::parse_toml(text, file_name);
  const Context ctx(file_name);
  const TableReader top(ctx, root, "", {"title", "scene", "set", "timeout", "axis", "summary"});
  SweepSpec spec;
  spec.file = file;
  spec.text = std::string(text);
  spec.title = top.string("title").value_or("");
  const std::string scene_rule = "the base scene's path, relative to the sweep file's folder";
  const std::string scene = top.required_string("scene", scene_rule);
  spec.scene_line = top.get("scene") ? ctx.where(*top.get("scene")).line : 0;
  spec.scene = std::filesystem::path(scene).is_absolute() ? std::filesystem::path(scene)
                                                          : file.parent_path() / scene;
  std::error_code ec;  // a path the system refuses (too long, ...) is no file either
  if (!std::filesystem::is_regular_file(spec.scene, ec)) {
    const std::string why = ec ? ec.message() : "no such file";
    top.fail("scene", quote(scene) + " (" + spec.scene.string() + ": " + why + ")", scene_rule);
  }
  read_sets(ctx, top, spec);
  spec.timeout = top.quantity("timeout", dim::time, scene_detail::positive());
  read_axes(ctx, top, spec);
  read_summaries(ctx, top, spec);
  check_case_count(top, spec);
  return spec;
}

SweepSpec load_sweep(const std::filesystem::path& file) {
  return parse_sweep(read_input_file(file, "sweep file"), file);
}

std::string summary_source_text(const Summary& s) {
  static const char* stats[] = {"final", "initial", "max", "min", "mean", "max_abs"};
  static const char* links[] = {"damage_ratio", "broken", "tension", "shear", "crack_length"};
  const char* stat = stats[static_cast<int>(s.stat)];
  switch (s.source) {
    case SummarySource::monitor:
      return "monitor " + s.monitor + " column " + s.column + ", " + stat;
    case SummarySource::field: {
      std::string comp;
      if (s.field == "sigma") {
        static const char* c[] = {"xx", "yy", "xy", "zz"};
        comp = std::string(".") + c[s.component];
      } else if (s.field == "u" || s.field == "v" || s.field == "vw") {
        comp = s.component == 0 ? ".x" : s.component == 1 ? ".y" : " magnitude";
      }
      return "field " + s.field + comp + " of the last frame, " + stat;
    }
    case SummarySource::links:
      return std::string("links ") + links[static_cast<int>(s.links)];
  }
  return {};
}

}  // namespace htmsph::sweep
