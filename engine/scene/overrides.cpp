// --set overrides: KEY.PATH=VALUE applied to the scene's TOML tree before it is read, as if
// the file said so (docs/SCENE_FORMAT.md, "--set overrides").
#include <charconv>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "engine/scene/load.hpp"
#include "engine/scene/toml_reader.hpp"
#include "engine/text.hpp"

namespace htmsph::scene_detail {

namespace {

struct PathStep {
  std::string key;
  std::optional<std::size_t> index;
};

constexpr const char* override_syntax =
    "KEY.PATH=VALUE, e.g. stage[2].steps=100 or materials.rock.cohesion=\"5 MPa\"";

[[noreturn]] void override_error(const std::string& text, const std::string& key,
                                 const std::string& found, const std::string& allowed) {
  throw SceneError("--set", 0, key, found + " (in --set '" + text + "')", allowed);
}

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return std::string(s);
}

std::vector<PathStep> parse_path(const std::string& text, const std::string& path) {
  std::vector<PathStep> steps;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t dot = path.find('.', pos);
    const std::string segment = trim(path.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos));
    PathStep step;
    const std::size_t bracket = segment.find('[');
    step.key = trim(segment.substr(0, bracket));
    bool ok = !step.key.empty() && step.key.find(']') == std::string::npos;
    if (bracket != std::string::npos) {
      const std::size_t close = segment.find(']', bracket);
      const std::string digits = segment.substr(bracket + 1, close == std::string::npos ? 0 : close - bracket - 1);
      std::size_t index = 0;
      const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
      ok = ok && close == segment.size() - 1 && !digits.empty() && ec == std::errc{} &&
           ptr == digits.data() + digits.size();
      step.index = index;
    }
    if (!ok) {
      override_error(text, path, "the malformed key path segment '" + segment + "'",
                     std::string("NAME or NAME[INDEX] segments joined by '.' (") + override_syntax + ")");
    }
    steps.push_back(std::move(step));
    if (dot == std::string::npos) break;
    pos = dot + 1;
  }
  return steps;
}

/// The value of an override as a TOML node whose source names the override: TOML syntax
/// first ("100", "true", "[1, 2]", "\"5 MPa\""), else the text as a string ("5 MPa").
toml::table parse_override_value(const std::string& text, const std::string& value) {
  const std::string source = std::string(override_source_prefix) + text;
  try {
    toml::table doc = toml::parse(std::string_view("x = " + value), std::string_view(source));
    if (doc.size() == 1 && doc.contains("x")) return doc;
  } catch (const toml::parse_error&) {
    // not TOML: a bare string
  }
  return toml::parse(std::string_view("x = " + toml_string_literal(value)), std::string_view(source));
}

std::string step_text(const std::vector<PathStep>& steps, std::size_t upto) {
  std::string out;
  for (std::size_t i = 0; i <= upto; ++i) {
    if (i > 0) out += '.';
    out += steps[i].key;
    if (steps[i].index) {  // appended piecewise: GCC 12 at -O3 -fPIC warns (-Wrestrict) on "[" + s
      out += '[';
      out += std::to_string(*steps[i].index);
      out += ']';
    }
  }
  return out;
}

}  // namespace

void apply_override(toml::table& root, const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) {
    override_error(text, "", "'" + text + "', which is not of the form key=value", override_syntax);
  }
  const std::string path = trim(std::string_view(text).substr(0, eq));
  const std::string value = trim(std::string_view(text).substr(eq + 1));
  if (path.empty()) override_error(text, "", "no key before '='", override_syntax);
  const std::vector<PathStep> steps = parse_path(text, path);
  if (value.empty()) override_error(text, path, "no value after '='", override_syntax);
  toml::table value_doc = parse_override_value(text, value);
  toml::node& new_value = *value_doc.get("x");

  toml::table* table = &root;
  for (std::size_t s = 0; s < steps.size(); ++s) {
    const PathStep& step = steps[s];
    const bool last = s + 1 == steps.size();
    const std::string here = step_text(steps, s);
    toml::node* node = table->get(step.key);
    if (step.index) {
      const std::string array_path = here.substr(0, here.rfind('['));
      if (node == nullptr || !node->is_array()) {
        override_error(text, here,
                       node == nullptr ? "no array '" + array_path + "' in the scene"
                                       : "'" + array_path + "' is " + Context::describe(*node) + ", not an array",
                       "an index into an existing array");
      }
      toml::array& array = *node->as_array();
      if (*step.index >= array.size()) {
        override_error(text, here,
                       "no element " + std::to_string(*step.index) + " ('" + array_path + "' has " +
                           std::to_string(array.size()) + " elements)",
                       array.empty() ? std::string("no index: the array is empty")
                                     : "an index from 0 to " + std::to_string(array.size() - 1));
      }
      const auto at = array.cbegin() + static_cast<std::ptrdiff_t>(*step.index);
      if (last) {
        array.replace(at, std::move(new_value));
        return;
      }
      node = array.get(*step.index);
      if (!node->is_table()) {
        override_error(text, here, Context::describe(*node) + ", not a table",
                       "a path through tables");
      }
      table = node->as_table();
      continue;
    }
    if (last) {
      table->insert_or_assign(step.key, std::move(new_value));
      return;
    }
    if (node == nullptr) {
      // a new intermediate table; its source names the override
      toml::table doc = toml::parse(std::string_view("x = {}"),
                                    std::string_view(std::string(override_source_prefix) + text));
      doc.get("x")->as_table()->is_inline(false);
      table->insert_or_assign(step.key, std::move(*doc.get("x")));
      node = table->get(step.key);
    }
    if (!node->is_table()) {
      override_error(text, here, Context::describe(*node) + ", not a table",
                     "a path through tables");
    }
    table = node->as_table();
  }
}

}  // namespace htmsph::scene_detail
