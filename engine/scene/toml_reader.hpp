#pragma once
// Private to the scene parser (parse.cpp, parse_*.cpp) and the sweep-file reader
// (engine/sweep/sweep_file.cpp, sweep_cases.cpp, which share the checked reads and the
// error form): typed, checked reads from a toml++ tree, each failure a SceneError naming
// file, line, key and what is allowed. Nothing else may include it.
#include <toml++/toml.h>

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/scene/load.hpp"
#include "engine/scene/scene.hpp"
#include "engine/units.hpp"

namespace htmsph::scene_detail {

/// Source paths of nodes made from a --set override start with this, followed by the
/// override text ("--set:stage[2].steps=100"), so that any node knows where it came from.
inline constexpr std::string_view override_source_prefix = "--set:";

/// An allowed interval of a scalar, with its description for messages.
struct Range {
  std::optional<double> lo, hi;
  bool lo_open = false, hi_open = false;

  [[nodiscard]] bool contains(double v) const;
  /// "> 0", ">= 0", "in (-1, 0.5)", "" for no bounds.
  [[nodiscard]] std::string describe() const;
};
inline Range any_value() { return {}; }
inline Range positive() { return {0.0, std::nullopt, true, false}; }
inline Range non_negative() { return {0.0, std::nullopt, false, false}; }
inline Range at_least(double lo) { return {lo, std::nullopt, false, false}; }
inline Range interval(double lo, double hi, bool lo_open, bool hi_open) {
  return {lo, hi, lo_open, hi_open};
}

/// A double as short text that reads back to the same value ("0.2", "3.6e+09").
std::string format_number(double v);
/// "(x, y)"
std::string format_point(const Vec2& p);
/// The closest of `candidates` to `word` (case-insensitive edit distance, small), or "".
std::string closest(std::string_view word, const std::vector<std::string>& candidates);
/// "a, b, c"
std::string join(const std::vector<std::string>& items, std::string_view sep = ", ");
/// Letters, digits and underscore, not starting with a digit, not empty.
bool is_identifier(std::string_view s);
/// "\"s\""
std::string quote(const std::string& s);
/// "stage[2]"
std::string index_path(std::string_view base, std::size_t i);
/// "x in [x0, x1], y in [y0, y1]" of the domain rectangle.
std::string rectangle_text(const Domain& d);
bool contains(const std::vector<std::string>& v, const std::string& s);
/// "\"nmae\" (did you mean \"name\"?)" for a name not among `known`.
std::string unknown_name(const std::string& name, const std::vector<std::string>& known);

/// The file being read and where nodes came from.
class Context {
 public:
  explicit Context(std::string file) : file_(std::move(file)) {}
  [[nodiscard]] const std::string& file() const { return file_; }

  /// File and line of a node or key; {"--set", 0} for what an override made.
  [[nodiscard]] SourceRef where(const toml::source_region& r) const;
  [[nodiscard]] SourceRef where(const toml::node& n) const { return where(n.source()); }
  /// " (from --set 'a.b=c')" for a node an override made, else "".
  [[nodiscard]] static std::string origin_note(const toml::source_region& r);

  [[noreturn]] void fail(const toml::source_region& at, const std::string& key,
                         const std::string& found, const std::string& allowed) const;
  [[noreturn]] void fail(const toml::node& at, const std::string& key, const std::string& found,
                         const std::string& allowed) const {
    fail(at.source(), key, found, allowed);
  }

  /// What a node holds, for "found ...": "the string \"abc\"", "the integer 5", "a table".
  [[nodiscard]] static std::string describe(const toml::node& n);

  /// A quantity: a TOML number (SI; a temperature level in degC) or a "value unit" string.
  /// `description` replaces the generated allowed text when not empty.
  [[nodiscard]] double quantity(const toml::node& n, const std::string& key, const Dimension& d,
                                const Range& range, const std::string& description = {}) const;
  /// The allowed text for a quantity: "a pressure (Pa, kPa, MPa, GPa, bar), > 0".
  [[nodiscard]] static std::string allowed_quantity(const Dimension& d, const Range& range);

 private:
  std::string file_;
};

/// One TOML table under a key path ("discretisation", "stage[1]"): rejects unknown keys on
/// construction (suggesting the closest known one) and reads typed values from it.
class TableReader {
 public:
  TableReader(const Context& ctx, const toml::table& table, std::string path,
              std::initializer_list<std::string_view> keys);
  TableReader(const Context& ctx, const toml::table& table, std::string path,
              const std::vector<std::string>& keys);

  [[nodiscard]] const Context& context() const { return ctx_; }
  [[nodiscard]] const toml::table& table() const { return table_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] std::string key_path(std::string_view key) const;
  [[nodiscard]] SourceRef where() const { return ctx_.where(table_); }
  [[nodiscard]] const toml::node* get(std::string_view key) const;
  [[nodiscard]] bool has(std::string_view key) const { return get(key) != nullptr; }

  /// Fail at the key's value (or at the table when the key is absent).
  [[noreturn]] void fail(std::string_view key, const std::string& found,
                         const std::string& allowed) const;
  /// Fail for a required key that is absent.
  [[noreturn]] void missing(std::string_view key, const std::string& allowed) const;

  [[nodiscard]] std::optional<double> quantity(std::string_view key, const Dimension& d,
                                               const Range& range = {},
                                               const std::string& description = {}) const;
  [[nodiscard]] double quantity_or(std::string_view key, const Dimension& d, const Range& range,
                                   double fallback) const;
  [[nodiscard]] double required_quantity(std::string_view key, const Dimension& d,
                                         const Range& range = {}) const;
  [[nodiscard]] std::optional<std::int64_t> integer(std::string_view key, std::int64_t min) const;
  [[nodiscard]] std::optional<bool> boolean(std::string_view key) const;
  [[nodiscard]] std::optional<std::string> string(std::string_view key) const;
  [[nodiscard]] std::string required_string(std::string_view key, const std::string& allowed) const;
  /// A string from a fixed set; returns its index in `choices`.
  [[nodiscard]] std::optional<std::size_t> choice(std::string_view key,
                                                  const std::vector<std::string>& choices) const;
  [[nodiscard]] std::optional<Vec2> vec2(std::string_view key, const Dimension& d = dim::length) const;
  [[nodiscard]] Vec2 required_vec2(std::string_view key, const Dimension& d = dim::length) const;
  /// A fixed-size array of quantities.
  [[nodiscard]] std::optional<std::vector<double>> quantities(std::string_view key, const Dimension& d,
                                                              std::size_t count,
                                                              const std::string& names) const;
  [[nodiscard]] std::optional<std::vector<std::string>> strings(std::string_view key) const;
  /// A sub-table (a [table] or an inline { } table).
  [[nodiscard]] const toml::table* subtable(std::string_view key) const;
  /// The reader of an optional section [key] with its allowed keys; empty when absent.
  [[nodiscard]] std::optional<TableReader> section(std::string_view key,
                                                   std::initializer_list<std::string_view> keys) const;
  /// An array of tables ([[key]]); empty when absent.
  [[nodiscard]] std::vector<const toml::table*> table_array(std::string_view key) const;
  /// The string node of a strings() element, for messages.
  [[nodiscard]] const toml::node& element(std::string_view key, std::size_t i) const;

 private:
  void check_keys() const;

  const Context& ctx_;
  const toml::table& table_;
  std::string path_;
  std::vector<std::string> keys_;
};

/// TOML text as a tree; a syntax error is a SceneError at its line in `file_name`.
/// Apply one --set KEY.PATH=VALUE to the tree (engine/scene/overrides.cpp); SceneError
/// naming the override when the path or value is bad.
void apply_override(toml::table& root, const std::string& text);

toml::table parse_toml(std::string_view text, const std::string& file_name);

/// Type the whole tree (after overrides) into a Scene: every section and cross-check.
Scene read_scene(const Context& ctx, const toml::table& root);

// [materials.NAME], read in parse_materials.cpp: the base first, the others inheriting from it.
std::vector<Material> read_materials(const TableReader& top, const std::vector<std::string>& regions,
                                     const Physics& physics);

// Sections read in parse_conditions.cpp (boundary and initial conditions, flaws, monitors,
// output); read_scene (parse_sections.cpp) calls them in this order.
std::vector<Boundary> read_boundaries(const TableReader& top, const std::vector<std::string>& regions,
                                      const std::vector<Stage>& stages, const Physics& physics,
                                      const Domain& domain);
std::vector<Flaw> read_flaws(const TableReader& top, const Domain& domain);
Heterogeneity read_heterogeneity(const TableReader& top, const Physics& physics,
                                 std::uint64_t seed);
Initial read_initial(const TableReader& top);
FractureOptions read_fracture(const TableReader& top, const Physics& physics);
HeatOptions read_heat(const TableReader& top, const Physics& physics);
SeepageOptions read_seepage(const TableReader& top, const Physics& physics,
                            const std::vector<Material>& materials);
std::vector<Monitor> read_monitors(const TableReader& top, const Domain& domain,
                                   const Physics& physics);
Output read_output(const TableReader& top, const Physics& physics);
// [checkpoint] and [guards], read in parse_run_control.cpp.
CheckpointOptions read_checkpoint_options(const TableReader& top);
GuardOptions read_guards(const TableReader& top);

}  // namespace htmsph::scene_detail
