#pragma once
// Reading a scene: file -> TOML -> --set overrides -> typed Scene, with every check that
// can be made before particles exist, plus the geometry checks (a domain that leaves no
// particles, flaws and monitors outside the domain).
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "engine/scene/scene.hpp"

namespace htmsph {

/// A scene that cannot be used. what() reads
///   FILE:LINE: key 'section.key': found ...; allowed ...
/// (LINE is 0 and FILE "--set" for a value given on the command line).
class SceneError : public std::runtime_error {
 public:
  SceneError(std::string file, int line, std::string key, std::string found, std::string allowed);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
};

/// The text of an input file (`what`: "scene file", "sweep file"); a missing, unreadable or
/// directory path is a SceneError naming it.
std::string read_input_file(const std::filesystem::path& file, const std::string& what);

/// Load a scene file and apply `overrides` ("key.path=value", value in TOML syntax or a bare
/// string). Throws SceneError.
Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

/// The same from text in memory; `file_name` names it in messages.
Scene parse_scene(std::string_view text, const std::string& file_name,
                  const std::vector<std::string>& overrides = {});

}  // namespace htmsph
