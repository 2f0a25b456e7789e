// [checkpoint] and [guards]: how a run saves its state and which checks stop it.
#include <string>

#include "engine/scene/toml_reader.hpp"

namespace htmsph::scene_detail {

CheckpointOptions read_checkpoint_options(const TableReader& top) {
  CheckpointOptions c;
  c.where = top.where();
  const toml::table* t = top.subtable("checkpoint");
  if (t == nullptr) return c;
  const TableReader r(top.context(), *t, "checkpoint", {"every_steps", "every_wall", "keep"});
  c.where = r.where();
  c.every_steps = r.integer("every_steps", 1).value_or(0);
  c.every_wall = r.quantity("every_wall", dim::time, positive());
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
  g.where = top.where();
  const toml::table* t = top.subtable("guards");
  if (t == nullptr) return g;
  const TableReader r(top.context(), *t, "guards",
                      {"every", "temperature", "pore_pressure", "energy_factor", "energy_balance"});
  g.where = r.where();
  g.every = r.integer("every", 1).value_or(100);
  g.temperature = read_range(r, "temperature", dim::temperature);
  g.pore_pressure = read_range(r, "pore_pressure", dim::pressure);
  g.energy_factor = r.quantity_or("energy_factor", dim::none, Range{1.0, std::nullopt, true, false}, 10);
  g.energy_balance = r.quantity_or("energy_balance", dim::none, Range{0.0, std::nullopt, true, false}, 0.25);
  return g;
}

}  // namespace htmsph::scene_detail
