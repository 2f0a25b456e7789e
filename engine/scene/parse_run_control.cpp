// [checkpoint] and [guards]: how a run saves its state and which checks stop it.
#include <string>

#include "engine/scene/toml_reader.hpp"

namespace htmsph::scene_detail {

CheckpointOptions read_checkpoint_options(const TableReader& top) {
  CheckpointOptions c;
  const std::optional<TableReader> section = top.section("checkpoint",
      {"every_steps", "every_wall", "keep"});
  c.where = section ? section->where() : top.where();
  if (!section) return c;
  const TableReader& r = *section;
  c.every_steps = r.integer("every_steps", 1).value_or(0);
  if (const auto wall = r.quantity("every_wall", dim::time, non_negative())) {
    c.wall_defaulted = false;
    c.every_wall = *wall > 0 ? wall : std::nullopt;  // 0: never by wall-clock time
  }
  c.keep = r.integer("keep", 1).value_or(2);
  return c;
}

namespace {

/// [lo, hi] with lo < hi, or absent.
std::optional<std::array<double, 2>> read_range(const TableReader& r, std::string_view key,
                                                const Dimension& d) {
  const auto v = r.quantities(key, d, 2, "lower, upper");
  if (!v) return std::nullopt;
  if (!((*v)[0] < (*v)[1])) {
    r.fail(key, "[" + format_number((*v)[0]) + ", " + format_number((*v)[1]) + "]",
           "[lower, upper] with lower < upper");
  }
  return std::array<double, 2>{(*v)[0], (*v)[1]};
}

}  // namespace

GuardOptions read_guards(const TableReader& top) {
  GuardOptions g;
  const std::optional<TableReader> section = top.section("guards",
      {"every", "temperature", "pore_pressure", "energy_factor", "energy_balance"});
  g.where = section ? section->where() : top.where();
  if (!section) return g;
  const TableReader& r = *section;
  g.every = r.integer("every", 1).value_or(100);
  g.temperature = read_range(r, "temperature", dim::temperature);
  g.pore_pressure = read_range(r, "pore_pressure", dim::pressure);
  g.energy_factor = r.quantity_or("energy_factor", dim::none, Range{1.0, std::nullopt, true, false}, 10);
  g.energy_balance = r.quantity_or("energy_balance", dim::none, Range{0.0, std::nullopt, true, false}, 0.25);
  return g;
}

}  // namespace htmsph::scene_detail
