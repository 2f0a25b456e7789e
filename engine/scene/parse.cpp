// Scene loading: file -> TOML tree -> --set overrides -> typed Scene (parse_sections.cpp),
// and the checked reads of toml_reader.hpp that every section uses.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include "engine/scene/load.hpp"
#include "engine/scene/toml_reader.hpp"
#include "engine/text.hpp"

namespace htmsph {

namespace {

std::string compose_message(const std::string& file, int line, const std::string& key,
                            const std::string& found, const std::string& allowed) {
  std::string s = file;
  // a file that cannot be opened has no line; everything else has one (0: the command line)
  if (line > 0 || !key.empty() || file == "--set") s.append(":").append(std::to_string(line));
  s += ": ";
  if (!key.empty()) s.append("key '").append(key).append("': found ");
  s += found;
  if (!allowed.empty()) s.append("; allowed ").append(allowed);
  return s;
}

}  // namespace

SceneError::SceneError(std::string file, int line, std::string key, std::string found,
                       std::string allowed)
    : std::runtime_error(compose_message(file, line, key, found, allowed)),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)) {}

namespace scene_detail {

// ---------------------------------------------------------------- small helpers

bool Range::contains(double v) const {
  if (lo && (lo_open ? !(v > *lo) : !(v >= *lo))) return false;
  if (hi && (hi_open ? !(v < *hi) : !(v <= *hi))) return false;
  return true;
}

std::string Range::describe() const {
  if (lo && hi) {
    return std::string("in ") + (lo_open ? "(" : "[") + format_number(*lo) + ", " +
           format_number(*hi) + (hi_open ? ")" : "]");
  }
  if (lo) return (lo_open ? "> " : ">= ") + format_number(*lo);
  if (hi) return (hi_open ? "< " : "<= ") + format_number(*hi);
  return {};
}

std::string format_number(double v) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  if (ec != std::errc{}) return std::to_string(v);
  return std::string(buf, ptr);
}

std::string format_point(const Vec2& p) {
  std::string s = "(";
  s.append(format_number(p[0])).append(", ").append(format_number(p[1])).append(")");
  return s;
}

std::string closest(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c, LetterCase::ignore);
    if (d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

std::string join(const std::vector<std::string>& items, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += sep;
    out += items[i];
  }
  return out;
}

bool is_identifier(std::string_view s) {
  if (s.empty() || (s[0] >= '0' && s[0] <= '9')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

std::string quote(const std::string& s) { return "\"" + s + "\""; }

std::string index_path(std::string_view base, std::size_t i) {
  return std::string(base) + "[" + std::to_string(i) + "]";
}

std::string rectangle_text(const Domain& d) {
  return "x in [" + format_number(d.origin[0]) + ", " + format_number(d.origin[0] + d.width) +
         "], y in [" + format_number(d.origin[1]) + ", " + format_number(d.origin[1] + d.height) +
         "]";
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

std::string unknown_name(const std::string& name, const std::vector<std::string>& known) {
  std::string found = quote(name);
  const std::string hint = closest(name, known);
  if (!hint.empty()) found += " (did you mean " + quote(hint) + "?)";
  return found;
}

// ---------------------------------------------------------------- Context

namespace {

bool from_override(const toml::source_region& r) {
  return r.path && r.path->rfind(override_source_prefix, 0) == 0;
}

std::string quote_text(std::string_view s) {
  std::string out = "\"";
  if (s.size() > 80) {
    out += s.substr(0, 77);
    out += "...";
  } else {
    out += s;
  }
  return out + "\"";
}

}  // namespace

SourceRef Context::where(const toml::source_region& r) const {
  if (from_override(r)) return {"--set", 0};
  return {file_, static_cast<int>(r.begin.line)};
}

std::string Context::origin_note(const toml::source_region& r) {
  if (!from_override(r)) return {};
  return " (from --set '" + r.path->substr(override_source_prefix.size()) + "')";
}

void Context::fail(const toml::source_region& at, const std::string& key, const std::string& found,
                   const std::string& allowed) const {
  const SourceRef w = where(at);
  throw SceneError(w.file, w.line, key, found + origin_note(at), allowed);
}

std::string Context::describe(const toml::node& n) {
  if (const auto* s = n.as_string()) return "the string " + quote_text(s->get());
  if (const auto* i = n.as_integer()) return "the integer " + std::to_string(i->get());
  if (const auto* f = n.as_floating_point()) return "the number " + format_number(f->get());
  if (const auto* b = n.as_boolean()) return std::string("the boolean ") + (b->get() ? "true" : "false");
  if (const auto* a = n.as_array()) {
    if (!a->empty() && a->is_array_of_tables()) return "an array of " + std::to_string(a->size()) + " tables";
    return "an array of " + std::to_string(a->size()) + " values";
  }
  if (n.is_table()) return "a table";
  return "a date/time";
}

std::string Context::allowed_quantity(const Dimension& d, const Range& range) {
  std::string out = d == dim::temperature
                        ? std::string("a temperature level (degC, K; a bare number is degC)")
                        : dimension_description(d);
  const std::string r = range.describe();
  if (!r.empty()) {
    out += ", " + r;
    if (!(d == dim::none)) out += " " + si_unit_name(d);
  }
  return out;
}

double Context::quantity(const toml::node& n, const std::string& key, const Dimension& d,
                         const Range& range, const std::string& description) const {
  const std::string allowed = description.empty() ? allowed_quantity(d, range) : description;
  double v = 0;
  std::string found;
  if (const auto* i = n.as_integer()) {
    v = static_cast<double>(i->get());
    found = std::to_string(i->get());
  } else if (const auto* f = n.as_floating_point()) {
    v = f->get();
    found = format_number(v);
    if (!std::isfinite(v)) fail(n, key, "the non-finite number " + found, allowed);
  } else if (const auto* s = n.as_string()) {
    const QuantityParse q = parse_quantity(s->get(), d);
    if (!q.quantity) fail(n, key, quote_text(s->get()) + ": " + q.error, allowed);
    v = q.quantity->value;
    found = quote_text(s->get()) + " (= " + format_number(v) +
            (d == dim::none ? std::string() : " " + si_unit_name(d)) + ")";
  } else {
    fail(n, key, describe(n), allowed);
  }
  if (!range.contains(v)) fail(n, key, found, allowed);
  return v;
}

// ---------------------------------------------------------------- TableReader

TableReader::TableReader(const Context& ctx, const toml::table& table, std::string path,
                         std::initializer_list<std::string_view> keys)
    : ctx_(ctx), table_(table), path_(std::move(path)) {
  for (auto k : keys) keys_.emplace_back(k);
  check_keys();
}

TableReader::TableReader(const Context& ctx, const toml::table& table, std::string path,
                         const std::vector<std::string>& keys)
    : ctx_(ctx), table_(table), path_(std::move(path)), keys_(keys) {
  check_keys();
}

void TableReader::check_keys() const {
  // report the first unknown key in file order (overrides after the file)
  const toml::node* worst = nullptr;
  std::string worst_key;
  auto order = [](const toml::node& n) {
    return from_override(n.source()) ? std::uint64_t{1} << 40 : std::uint64_t{n.source().begin.line};
  };
  for (const auto& [k, v] : table_) {
    if (std::find(keys_.begin(), keys_.end(), k.str()) != keys_.end()) continue;
    if (worst == nullptr || order(v) < order(*worst)) {
      worst = &v;
      worst_key = std::string(k.str());
    }
  }
  if (worst == nullptr) return;
  std::string found = "an unknown key";
  const std::string hint = closest(worst_key, keys_);
  if (!hint.empty()) found += " (did you mean '" + hint + "'?)";
  const std::string where = path_.empty() ? std::string("at the top level") : "in [" + path_ + "]";
  ctx_.fail(*worst, key_path(worst_key), found, "the keys " + where + ": " + join(keys_));
}

std::string TableReader::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

const toml::node* TableReader::get(std::string_view key) const { return table_.get(key); }

void TableReader::fail(std::string_view key, const std::string& found,
                       const std::string& allowed) const {
  if (const toml::node* n = get(key)) ctx_.fail(*n, key_path(key), found, allowed);
  ctx_.fail(table_, key_path(key), found, allowed);
}

void TableReader::missing(std::string_view key, const std::string& allowed) const {
  ctx_.fail(table_, key_path(key), "no value (the key is required)", allowed);
}

std::optional<double> TableReader::quantity(std::string_view key, const Dimension& d,
                                            const Range& range,
                                            const std::string& description) const {
  const toml::node* n = get(key);
  if (n == nullptr) return std::nullopt;
  return ctx_.quantity(*n, key_path(key), d, range, description);
}

double TableReader::quantity_or(std::string_view key, const Dimension& d, const Range& range,
                                double fallback) const {
  return quantity(key, d, range).value_or(fallback);
}

double TableReader::required_quantity(std::string_view key, const Dimension& d,
                                      const Range& range) const {
  const auto v = quantity(key, d, range);
  if (!v) missing(key, Context::allowed_quantity(d, range));
  return *v;
}

std::optional<std::int64_t> TableReader::integer(std::string_view key, std::int64_t min) const {
  const toml::node* n = get(key);
  if (n == nullptr) return std::nullopt;
  const std::string allowed = "an integer >= " + std::to_string(min);
  const auto* i = n->as_integer();
  if (i == nullptr) fail(key, Context::describe(*n), allowed);
  if (i->get() < min) fail(key, std::to_string(i->get()), allowed);
  return i->get();
}

std::optional<bool> TableReader::boolean(std::string_view key) const {
  const toml::node* n = get(key);
  if (n == nullptr) return std::nullopt;
  const auto* b = n->as_boolean();
  if (b == nullptr) fail(key, Context::describe(*n), "true or false");
  return b->get();
}

std::optional<std::string> TableReader::string(std::string_view key) const {
  const toml::node* n = get(key);
  if (n == nullptr) return std::nullopt;
  const auto* s = n->as_string();
  if (s == nullptr) fail(key, Context::describe(*n), "a string");
  return s->get();
}

std::string TableReader::required_string(std::string_view key, const std::string& allowed) const {
  auto s = string(key);
  if (!s) missing(key, allowed);
  return *s;
}

std::optional<std::size_t> TableReader::choice(std::string_view key,
                                               const std::vector<std::string>& choices) const {
  const toml::node* n = get(key);
  if (n == nullptr) return std::nullopt;
  std::vector<std::string> quoted_choices;
  for (const auto& c : choices) quoted_choices.push_back("\"" + c + "\"");
  const std::string allowed = "one of " + join(quoted_choices);
  const auto* s = n->as_string();
  if (s == nullptr) fail(key, Context::describe(*n), allowed);
  const auto it = std::find(choices.begin(), choices.end(), s->get());
  if (it == choices.end()) {
    std::string found = quote_text(s->get());
    const std::string hint = closest(s->get(), choices);
    if (!hint.empty()) found += " (did you mean \"" + hint + "\"?)";
    fail(key, found, allowed);
  }
  return static_cast<std::size_t>(it - choices.begin());
}

std::optional<Vec2> TableReader::vec2(std::string_view key, const Dimension& d) const {
  const auto v = quantities(key, d, 2, "x, y");
  if (!v) return std::nullopt;
  return Vec2{(*v)[0], (*v)[1]};
}

Vec2 TableReader::required_vec2(std::string_view key, const Dimension& d) const {
  const auto v = vec2(key, d);
  if (!v) missing(key, "[x, y], each " + Context::allowed_quantity(d, {}));
  return *v;
}

std::optional<std::vector<double>> TableReader::quantities(std::string_view key,
                                                           const Dimension& d, std::size_t count,
                                                           const std::string& names) const {
  const toml::node* n = get(key);
  if (n == nullptr) return std::nullopt;
  const std::string allowed = "[" + names + "], each " + Context::allowed_quantity(d, {});
  const auto* a = n->as_array();
  if (a == nullptr || a->size() != count) fail(key, Context::describe(*n), allowed);
  std::vector<double> out;
  for (std::size_t i = 0; i < count; ++i) {
    out.push_back(ctx_.quantity(*a->get(i), key_path(key), d, {}, allowed));
  }
  return out;
}

std::optional<std::vector<std::string>> TableReader::strings(std::string_view key) const {
  const toml::node* n = get(key);
  if (n == nullptr) return std::nullopt;
  const auto* a = n->as_array();
  if (a == nullptr) fail(key, Context::describe(*n), "an array of strings");
  std::vector<std::string> out;
  for (const auto& e : *a) {
    const auto* s = e.as_string();
    if (s == nullptr) ctx_.fail(e, key_path(key), Context::describe(e), "an array of strings");
    out.push_back(s->get());
  }
  return out;
}

const toml::node& TableReader::element(std::string_view key, std::size_t i) const {
  return *get(key)->as_array()->get(i);
}

const toml::table* TableReader::subtable(std::string_view key) const {
  const toml::node* n = get(key);
  if (n == nullptr) return nullptr;
  const auto* t = n->as_table();
  if (t == nullptr) fail(key, Context::describe(*n), "a table ([" + key_path(key) + "] or { ... })");
  return t;
}

std::optional<TableReader> TableReader::section(std::string_view key,
                                                std::initializer_list<std::string_view> keys) const {
  const toml::table* t = subtable(key);
  if (t == nullptr) return std::nullopt;
  return TableReader(ctx_, *t, std::string(key), keys);
}

std::vector<const toml::table*> TableReader::table_array(std::string_view key) const {
  std::vector<const toml::table*> out;
  const toml::node* n = get(key);
  if (n == nullptr) return out;
  const std::string allowed = "an array of tables, each written [[" + key_path(key) + "]]";
  const auto* a = n->as_array();
  if (a == nullptr) {
    fail(key, Context::describe(*n) + (n->is_table() ? " ([" + key_path(key) + "])" : ""), allowed);
  }
  for (const auto& e : *a) {
    const auto* t = e.as_table();
    if (t == nullptr) ctx_.fail(e, key_path(key), Context::describe(e), allowed);
    out.push_back(t);
  }
  return out;
}

toml::table parse_toml(std::string_view text, const std::string& file_name) {
  try {
    return toml::parse(text, std::string_view(file_name));
  } catch (const toml::parse_error& e) {
    throw SceneError(file_name, static_cast<int>(e.source().begin.line), "",
                     "TOML syntax error: " + std::string(e.description()), "");
  }
}

}  // namespace scene_detail

namespace {

std::string serialise(const toml::table& root) {
  std::ostringstream os;
  os << toml::toml_formatter(root);
  os << '\n';
  return os.str();
}

}  // namespace

Scene parse_scene(std::string_view text, const std::string& file_name,
                  const std::vector<std::string>& overrides) {
  toml::table root = scene_detail::parse_toml(text, file_name);
  for (const auto& o : overrides) scene_detail::apply_override(root, o);

  const scene_detail::Context ctx(file_name);
  Scene scene = scene_detail::read_scene(ctx, root);
  scene.source_path = file_name;
  scene.source_text = std::string(text);
  scene.overrides = overrides;
  scene.resolved_text = serialise(root);
  return scene;
}

std::string read_input_file(const std::filesystem::path& file, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    // A run's or a sweep case's directory holds the scene it ran: name it.
    const std::filesystem::path stored = file / "scene.toml";
    throw SceneError(file.string(), 0, "", "a directory, not a " + what,
                     "a " + what + " (TOML)" +
                         (what == "scene file" && std::filesystem::is_regular_file(stored, ec)
                              ? ", e.g. " + stored.string() + ", the scene this run directory holds"
                              : std::string()));
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw SceneError(file.string(), 0, "", "cannot open " + what, "");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw SceneError(file.string(), 0, "", "cannot read " + what, "");
  return text.str();
}

Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  return parse_scene(read_input_file(file, "scene file"), file.string(), overrides);
}

}  // namespace htmsph
