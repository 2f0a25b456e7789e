#pragma once
// Checkpoint files (docs/CHECKPOINT.md): the complete state of a run at a step boundary, as
// named sections of named arrays, written atomically (a temporary file, fsync, rename, fsync
// of the directory) and read back with every array checked against its checksum.
//   DIR/checkpoints/ckpt_<step>.h5   step zero-padded to 12 digits
//   /                 attributes format = "htmsph checkpoint" (string), format_version (int32)
//   /<section>/<name> one 1-D dataset per array: float64, int64, int32, uint64, uint32, uint16
//                     or uint8 (text is stored as uint8); attribute fnv1a64 (uint64), the
//                     FNV-1a hash of the array's little-endian bytes
// Sections are what the engine saves: scene, run, particles, links and one per model
// (engine/sim/checkpointing.cpp); this file knows none of them.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "engine/io/result_file.hpp"

namespace htmsph {

/// A checkpoint that cannot be used. `damaged` (unreadable, truncated, a checksum that does
/// not match, not a checkpoint at all) lets a resume fall back to an older checkpoint; the
/// others (a different scene, arrays of other sizes) refuse the resume. what() names the file.
class CheckpointError : public std::runtime_error {
 public:
  CheckpointError(const std::string& message, bool damaged)
      : std::runtime_error(message), damaged_(damaged) {}
  [[nodiscard]] bool damaged() const { return damaged_; }

 private:
  bool damaged_;
};

/// Named arrays of one part of the state (the particles, the links, a model). Scalars are
/// arrays of one value, text an array of bytes.
class StateRecord {
 public:
  using Array = std::variant<std::vector<double>, std::vector<std::int64_t>,
                             std::vector<std::int32_t>, std::vector<std::uint64_t>,
                             std::vector<std::uint32_t>, std::vector<std::uint16_t>,
                             std::vector<std::uint8_t>>;
  /// The section's name, for messages ("mechanics").
  std::string name;
  std::vector<std::pair<std::string, Array>> arrays;

  template <typename T>
  void put(std::string key, const std::vector<T>& values) {
    arrays.emplace_back(std::move(key), Array{values});
  }
  void put(std::string key, std::span<const double> values) {
    arrays.emplace_back(std::move(key), Array{std::vector<double>(values.begin(), values.end())});
  }
  void put(std::string key, double value) { put(std::move(key), std::vector<double>{value}); }
  void put(std::string key, std::int64_t value) {
    put(std::move(key), std::vector<std::int64_t>{value});
  }
  void put(std::string key, bool value) {
    put(std::move(key), std::vector<std::uint8_t>{static_cast<std::uint8_t>(value ? 1 : 0)});
  }
  void put_text(std::string key, const std::string& text) {
    put(std::move(key), std::vector<std::uint8_t>(text.begin(), text.end()));
  }

  [[nodiscard]] bool has(std::string_view key) const { return find(key) != nullptr; }
  /// The array `key` of type T; throws CheckpointError (not damaged) when it is missing or
  /// of another type.
  template <typename T>
  [[nodiscard]] const std::vector<T>& get(std::string_view key) const {
    const Array* a = find(key);
    if (a == nullptr) missing(key);
    const auto* v = std::get_if<std::vector<T>>(a);
    if (v == nullptr) wrong_type(key);
    return *v;
  }
  /// Copy `key` into `out`, which must already hold `expected` values (its size); throws
  /// CheckpointError naming the array and both sizes otherwise.
  template <typename T>
  void get_into(std::string_view key, std::vector<T>& out) const {
    const std::vector<T>& v = get<T>(key);
    if (v.size() != out.size()) wrong_size(key, v.size(), out.size(), false);
    out = v;
  }
  void get_into(std::string_view key, std::span<double> out) const {
    const std::vector<double>& v = get<double>(key);
    if (v.size() != out.size()) wrong_size(key, v.size(), out.size(), false);
    std::copy(v.begin(), v.end(), out.begin());
  }
  /// The array `key` of type T holding exactly n values (a record of fixed length, such as a
  /// model's counters); throws CheckpointError (damaged) naming the array and both sizes
  /// otherwise.
  template <typename T>
  [[nodiscard]] const std::vector<T>& get_sized(std::string_view key, std::size_t n) const {
    const std::vector<T>& v = get<T>(key);
    if (v.size() != n) wrong_size(key, v.size(), n, true);
    return v;
  }
  [[nodiscard]] double get_double(std::string_view key) const { return one(get<double>(key), key); }
  [[nodiscard]] std::int64_t get_int(std::string_view key) const {
    return one(get<std::int64_t>(key), key);
  }
  [[nodiscard]] bool get_bool(std::string_view key) const {
    return one(get<std::uint8_t>(key), key) != 0;
  }
  [[nodiscard]] std::string get_text(std::string_view key) const {
    const auto& v = get<std::uint8_t>(key);
    return {v.begin(), v.end()};
  }

 private:
  [[nodiscard]] const Array* find(std::string_view key) const {
    for (const auto& [k, a] : arrays) {
      if (k == key) return &a;
    }
    return nullptr;
  }
  template <typename T>
  T one(const std::vector<T>& v, std::string_view key) const {
    if (v.size() != 1) wrong_size(key, v.size(), 1, false);
    return v[0];
  }
  [[noreturn]] void missing(std::string_view key) const;
  [[noreturn]] void wrong_type(std::string_view key) const;
  /// damaged: a record of fixed length of another length (get_sized); otherwise an array
  /// sized by the scene (another scene or discretisation).
  [[noreturn]] void wrong_size(std::string_view key, std::size_t found, std::size_t expected,
                               bool damaged) const;
};

/// A whole checkpoint: its sections in order.
struct CheckpointData {
  std::vector<StateRecord> sections;
  /// The section `name`; throws CheckpointError (not damaged) when absent.
  [[nodiscard]] const StateRecord& section(std::string_view name) const;
  [[nodiscard]] bool has(std::string_view name) const;
  StateRecord& add(std::string name) {
    sections.emplace_back();
    sections.back().name = std::move(name);
    return sections.back();
  }
};

/// Write `data` to `file` atomically: FILE.tmp, flushed and fsync'ed, renamed to FILE, the
/// directory fsync'ed. A failure throws ResultFileError naming the file and leaves no
/// FILE.tmp behind (and any previous FILE as it was).
void write_checkpoint(const std::filesystem::path& file, const CheckpointData& data);

/// Read and verify a checkpoint: every array's checksum. Throws CheckpointError(damaged) for
/// a missing, unreadable, truncated or foreign file or a checksum that does not match.
CheckpointData read_checkpoint(const std::filesystem::path& file);

/// The FNV-1a 64-bit hash of `bytes` (the checksum of each array).
std::uint64_t fnv1a64(const void* bytes, std::size_t size);

}  // namespace htmsph
