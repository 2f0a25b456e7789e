// describe_result and read_dataset: read a result file, also one that a live or killed run
// left open (file locking is off for readers), and turn every failure into ResultFileError.
#include <hdf5.h>

#include <array>
#include <charconv>
#include <cstdint>
#include <new>
#include <optional>
#include <sstream>
#include <system_error>

#include "engine/io/h5_handle.hpp"
#include "kernels/link_failure.hpp"
#include "engine/io/result_file.hpp"
#include "engine/text.hpp"

namespace htmsph {
namespace fs = std::filesystem;

namespace {

/// An open result file and its name for messages.
struct Source {
  std::string file;
  h5::Handle id;

  [[noreturn]] void damaged(const std::string& what) const {
    throw h5::error(file, "damaged or truncated HDF5 file: " + what);
  }
  template <typename Status>
  Status check(Status status, const std::string& what) const {
    if (status < 0) damaged(what);
    return status;
  }
};

Source open_source(const fs::path& given) {
  h5::silence_errors();
  fs::path path = given;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw ResultFileError(path.string() + ": no such file");
  if (fs::is_directory(st)) {
    // A run directory stands for its run.h5.
    if (!fs::exists(path / "run.h5", ec)) {
      throw ResultFileError(path.string() + ": is a directory without run.h5, not a result file");
    }
    path /= "run.h5";
  }
  Source s;
  s.file = path.string();
  const htri_t is_hdf5 = H5Fis_hdf5(s.file.c_str());
  if (is_hdf5 == 0) throw ResultFileError(s.file + ": not an HDF5 file");
  if (is_hdf5 < 0) throw h5::error(s.file, "cannot read the file");

  h5::Handle fapl = h5::plist(H5Pcreate(H5P_FILE_ACCESS));
  if (!fapl) throw h5::error(s.file, "cannot open");
  // A running writer holds its lock for as long as the file is open; reading must not wait.
  H5Pset_file_locking(fapl.get(), 0, 1);
  s.id = h5::file(H5Fopen(s.file.c_str(), H5F_ACC_RDONLY, fapl.get()));
  // A file this process writes is shared with the writer and must be opened with its
  // (default) locking setting.
  if (!s.id) s.id = h5::file(H5Fopen(s.file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (!s.id) throw h5::error(s.file, "damaged or truncated HDF5 file: cannot open it");
  return s;
}

/// True when every link of the absolute `path` exists and ends at an object.
bool object_exists(const Source& s, const std::string& path) {
  if (path.empty() || path.front() != '/') return false;
  std::size_t at = 1;
  while (at <= path.size()) {
    std::size_t end = path.find('/', at);
    if (end == std::string::npos) end = path.size();
    const std::string prefix = path.substr(0, end);
    if (end > at) {
      if (s.check(H5Lexists(s.id.get(), prefix.c_str(), H5P_DEFAULT), "cannot look up " + prefix) <=
          0)
        return false;
      if (s.check(H5Oexists_by_name(s.id.get(), prefix.c_str(), H5P_DEFAULT),
                  "cannot look up " + prefix) <= 0)
        return false;
    }
    at = end + 1;
  }
  return true;
}

H5O_type_t object_type(const Source& s, hid_t loc, const std::string& name,
                       const std::string& path) {
  H5O_info_t info{};
  s.check(H5Oget_info_by_name2(loc, name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT),
          "cannot read object " + path);
  return info.type;
}

/// Link names of a group, in creation order where the file tracks it, else by name.
std::vector<std::string> children(const Source& s, hid_t group, const std::string& path) {
  H5_index_t index = H5_INDEX_NAME;
  {
    h5::Handle gcpl = h5::plist(s.check(H5Gget_create_plist(group), "cannot read group " + path));
    unsigned flags = 0;
    s.check(H5Pget_link_creation_order(gcpl.get(), &flags), "cannot read group " + path);
    if ((flags & H5P_CRT_ORDER_INDEXED) != 0) index = H5_INDEX_CRT_ORDER;
  }
  H5G_info_t info{};
  s.check(H5Gget_info(group, &info), "cannot read group " + path);
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t size =
        s.check(H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT),
                "cannot list group " + path);
    std::string name(static_cast<std::size_t>(size) + 1, '\0');
    s.check(H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, i, name.data(), name.size(),
                               H5P_DEFAULT),
            "cannot list group " + path);
    name.resize(static_cast<std::size_t>(size));
    names.push_back(std::move(name));
  }
  return names;
}

bool has_attribute(const Source& s, hid_t obj, const char* name, const std::string& path) {
  return s.check(H5Aexists(obj, name), "cannot read attributes of " + path) > 0;
}

/// Attribute names of an object, by name.
std::vector<std::string> attribute_names(const Source& s, hid_t obj, const std::string& path) {
  std::vector<std::string> names;
  auto collect = [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
    try {
      static_cast<std::vector<std::string>*>(data)->emplace_back(name);
      return 0;
    } catch (...) {  // no exception may cross the C library
      return -1;
    }
  };
  hsize_t at = 0;
  s.check(H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &at, collect, &names),
          "cannot read attributes of " + path);
  return names;
}

/// True for an attribute holding one integer or floating-point number.
bool is_number_attr(const Source& s, hid_t obj, const std::string& name, const std::string& path) {
  const std::string what = "cannot read attribute " + path + "@" + name;
  h5::Handle a = h5::attribute(s.check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), what));
  h5::Handle t = h5::type(s.check(H5Aget_type(a.get()), what));
  const H5T_class_t type_class = H5Tget_class(t.get());
  if (type_class != H5T_INTEGER && type_class != H5T_FLOAT) return false;
  h5::Handle sp = h5::space(s.check(H5Aget_space(a.get()), what));
  return s.check(H5Sget_simple_extent_npoints(sp.get()), what) == 1;
}

/// A string attribute, variable-length or fixed-size.
std::string string_attr(const Source& s, hid_t obj, const char* name, const std::string& path) {
  const std::string what = "cannot read attribute " + path + "@" + name;
  h5::Handle a = h5::attribute(s.check(H5Aopen(obj, name, H5P_DEFAULT), what));
  h5::Handle t = h5::type(s.check(H5Aget_type(a.get()), what));
  if (H5Tget_class(t.get()) != H5T_STRING) return "(not a string)";
  h5::Handle sp = h5::space(s.check(H5Aget_space(a.get()), what));
  if (s.check(H5Sget_simple_extent_npoints(sp.get()), what) != 1) return "(not a single string)";
  h5::Handle mem = h5::type(s.check(H5Tcopy(H5T_C_S1), what));
  // HDF5 converts no character sets: read UTF-8 as UTF-8, ASCII as ASCII.
  s.check(H5Tset_cset(mem.get(), H5Tget_cset(t.get())), what);
  if (s.check(H5Tis_variable_str(t.get()), what) > 0) {
    s.check(H5Tset_size(mem.get(), H5T_VARIABLE), what);
    char* text = nullptr;
    s.check(H5Aread(a.get(), mem.get(), &text), what);
    std::string out = text != nullptr ? text : "";
    H5Dvlen_reclaim(mem.get(), sp.get(), H5P_DEFAULT, &text);
    return out;
  }
  const std::size_t size = H5Tget_size(t.get());
  if (size == 0) s.damaged(what);
  s.check(H5Tset_size(mem.get(), size), what);
  std::string out(size, '\0');
  s.check(H5Aread(a.get(), mem.get(), out.data()), what);
  out.resize(out.find('\0') == std::string::npos ? size : out.find('\0'));
  return out;
}

/// A numeric scalar attribute converted to T by HDF5.
template <typename T>
T number_attr(const Source& s, hid_t obj, const char* name, hid_t mem_type,
              const std::string& path) {
  const std::string what = "cannot read attribute " + path + "@" + name;
  h5::Handle a = h5::attribute(s.check(H5Aopen(obj, name, H5P_DEFAULT), what));
  h5::Handle sp = h5::space(s.check(H5Aget_space(a.get()), what));
  if (s.check(H5Sget_simple_extent_npoints(sp.get()), what) != 1) s.damaged(what);
  T value{};
  s.check(H5Aread(a.get(), mem_type, &value), what);
  return value;
}

struct Shape {
  std::vector<hsize_t> dims;
  std::string type;  // float64, uint64, ...
};

std::string type_name(hid_t t) {
  const std::size_t bytes = H5Tget_size(t);
  switch (H5Tget_class(t)) {
    case H5T_FLOAT:
      return "float" + std::to_string(8 * bytes);
    case H5T_INTEGER:
      return std::string(H5Tget_sign(t) == H5T_SGN_NONE ? "uint" : "int") +
             std::to_string(8 * bytes);
    case H5T_STRING:
      return "string";
    default:
      return "other";
  }
}

Shape dataset_shape(const Source& s, hid_t loc, const std::string& name, const std::string& path) {
  const std::string what = "cannot read dataset " + path;
  h5::Handle d = h5::dataset(s.check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), what));
  h5::Handle sp = h5::space(s.check(H5Dget_space(d.get()), what));
  const int rank = s.check(H5Sget_simple_extent_ndims(sp.get()), what);
  Shape shape;
  shape.dims.resize(static_cast<std::size_t>(rank));
  if (rank > 0) s.check(H5Sget_simple_extent_dims(sp.get(), shape.dims.data(), nullptr), what);
  h5::Handle t = h5::type(s.check(H5Dget_type(d.get()), what));
  shape.type = type_name(t.get());
  return shape;
}

std::string shape_text(const Shape& shape) {
  if (shape.dims.empty()) return "scalar";
  std::string out;
  for (std::size_t i = 0; i < shape.dims.size(); ++i) {
    if (i > 0) out += " x ";
    out += std::to_string(shape.dims[i]);
  }
  return out;
}

std::string pad(std::string text, std::size_t width) {
  if (text.size() < width) text.append(width - text.size(), ' ');
  return text;
}

std::string one_line(const std::string& text) {
  std::string out;
  for (const char c : text) out += c == '\n' ? std::string("; ") : std::string(1, c);
  return out;
}

/// The shortest text that reads back as `value`.
std::string number(double value) {
  std::array<char, 32> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return {buf.data(), result.ptr};
}

void describe_meta(const Source& s, std::ostringstream& out) {
  if (s.check(H5Lexists(s.id.get(), "meta", H5P_DEFAULT), "cannot read /") <= 0 ||
      object_type(s, s.id.get(), "meta", "/meta") != H5O_TYPE_GROUP) {
    throw ResultFileError(s.file + ": not an htmsph result file: no /meta");
  }
  h5::Handle meta =
      h5::group(s.check(H5Gopen2(s.id.get(), "meta", H5P_DEFAULT), "cannot open /meta"));
  const hid_t m = meta.get();
  auto text = [&](const char* label, const char* name) {
    out << pad(std::string(label) + ":", 17);
    if (has_attribute(s, m, name, "/meta")) {
      const std::string value = string_attr(s, m, name, "/meta");
      out << (value.empty() ? "(none)" : one_line(value)) << '\n';
    } else {
      out << "(missing)\n";
    }
  };
  auto integer = [&](const char* label, const char* name, bool is_unsigned) {
    out << pad(std::string(label) + ":", 17);
    if (!has_attribute(s, m, name, "/meta")) {
      out << "(missing)\n";
    } else if (is_unsigned) {
      out << number_attr<std::uint64_t>(s, m, name, H5T_NATIVE_UINT64, "/meta") << '\n';
    } else {
      out << number_attr<std::int64_t>(s, m, name, H5T_NATIVE_INT64, "/meta") << '\n';
    }
  };
  text("engine version", "version");
  text("git revision", "git_revision");
  integer("seed", "seed", true);
  integer("threads", "threads", false);
  text("precision", "precision");
  text("simd", "simd");
  text("units", "units");
  out << pad("finished:", 17);
  if (has_attribute(s, m, "finished_step", "/meta")) {
    out << "at step " << number_attr<std::int64_t>(s, m, "finished_step", H5T_NATIVE_INT64, "/meta")
        << '\n';
  } else {
    out << "no (running, stopped, failed or killed)\n";
  }
  text("scene path", "scene_path");
  text("overrides", "overrides");
  if (has_attribute(s, m, "scene_text", "/meta")) {
    out << pad("scene text:", 17) << string_attr(s, m, "scene_text", "/meta").size() << " bytes\n";
  }
}

void describe_particles(const Source& s, std::ostringstream& out) {
  if (!object_exists(s, "/particles")) {
    out << pad("particles:", 17) << "(no /particles)\n";
    return;
  }
  h5::Handle g =
      h5::group(s.check(H5Gopen2(s.id.get(), "particles", H5P_DEFAULT), "cannot open /particles"));
  std::string count = "(no /particles/X)";
  std::ostringstream rows;
  for (const std::string& name : children(s, g.get(), "/particles")) {
    const std::string path = "/particles/" + name;
    if (object_type(s, g.get(), name, path) != H5O_TYPE_DATASET) continue;
    const Shape shape = dataset_shape(s, g.get(), name, path);
    if (name == "X" && !shape.dims.empty()) count = std::to_string(shape.dims[0]);
    rows << "  " << pad(path, 22) << pad(shape_text(shape), 12) << shape.type;
    if (name == "group") {
      h5::Handle d = h5::dataset(
          s.check(H5Dopen2(g.get(), "group", H5P_DEFAULT), "cannot read dataset " + path));
      if (has_attribute(s, d.get(), "group_names", path)) {
        std::string names = string_attr(s, d.get(), "group_names", path);
        for (char& c : names) c = c == '\n' ? ',' : c;
        rows << "  groups: " << names;
      }
    }
    rows << '\n';
  }
  out << pad("particles:", 17) << count << '\n' << rows.str();
}

std::string describe_frame(const Source& s, hid_t frames, const std::string& name) {
  const std::string path = "/frames/" + name;
  h5::Handle g =
      h5::group(s.check(H5Gopen2(frames, name.c_str(), H5P_DEFAULT), "cannot open " + path));
  std::ostringstream line;
  line << "  " << name;
  if (has_attribute(s, g.get(), "step", path)) {
    line << "  step " << number_attr<std::int64_t>(s, g.get(), "step", H5T_NATIVE_INT64, path);
  }
  if (has_attribute(s, g.get(), "time", path)) {
    line << "  time " << number(number_attr<double>(s, g.get(), "time", H5T_NATIVE_DOUBLE, path))
         << " s";
  }
  // The frame scalars (broken_links=12 ...): every other numeric attribute.
  bool first_scalar = true;
  for (const std::string& attr : attribute_names(s, g.get(), path)) {
    if (attr == "step" || attr == "time" || !is_number_attr(s, g.get(), attr, path)) continue;
    line << (first_scalar ? "  " : " ") << attr << '='
         << number(number_attr<double>(s, g.get(), attr.c_str(), H5T_NATIVE_DOUBLE, path));
    first_scalar = false;
  }
  line << " ";
  bool first = true;
  for (const std::string& field : children(s, g.get(), path)) {
    const std::string field_path = path + "/" + field;
    if (object_type(s, g.get(), field, field_path) != H5O_TYPE_DATASET) continue;
    line << (first ? " " : ", ") << field << " ("
         << shape_text(dataset_shape(s, g.get(), field, field_path)) << ")";
    first = false;
  }
  line << '\n';
  return line.str();
}

void describe_frames(const Source& s, std::ostringstream& out) {
  if (!object_exists(s, "/frames")) {
    out << pad("frames:", 17) << "0 (no /frames)\n";
    return;
  }
  h5::Handle g =
      h5::group(s.check(H5Gopen2(s.id.get(), "frames", H5P_DEFAULT), "cannot open /frames"));
  const std::vector<std::string> names = children(s, g.get(), "/frames");
  out << pad("frames:", 17) << names.size() << '\n';
  constexpr std::size_t all_up_to = 20;
  constexpr std::size_t ends = 5;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names.size() > all_up_to && i == ends) {
      out << "  ... (" << names.size() - 2 * ends << " more)\n";
      i = names.size() - ends - 1;
      continue;
    }
    out << describe_frame(s, g.get(), names[i]);
  }
}

void describe_monitors(const Source& s, std::ostringstream& out) {
  if (!object_exists(s, "/monitors")) {
    out << pad("monitors:", 17) << "0 (no /monitors)\n";
    return;
  }
  h5::Handle g =
      h5::group(s.check(H5Gopen2(s.id.get(), "monitors", H5P_DEFAULT), "cannot open /monitors"));
  const std::vector<std::string> names = children(s, g.get(), "/monitors");
  out << pad("monitors:", 17) << names.size() << '\n';
  for (const std::string& name : names) {
    const std::string path = "/monitors/" + name;
    if (object_type(s, g.get(), name, path) != H5O_TYPE_DATASET) continue;
    const Shape shape = dataset_shape(s, g.get(), name, path);
    out << "  " << pad(name, 20);
    if (shape.dims.size() == 2) {
      out << shape.dims[0] << " rows x " << shape.dims[1] << " columns";
    } else {
      out << shape_text(shape);
    }
    h5::Handle d = h5::dataset(
        s.check(H5Dopen2(g.get(), name.c_str(), H5P_DEFAULT), "cannot read dataset " + path));
    if (has_attribute(s, d.get(), "columns", path)) {
      // A line monitor has a column per quantity and sample: show the first dozen.
      std::string cols = string_attr(s, d.get(), "columns", path);
      if (has_attribute(s, d.get(), "units", path)) {  // "u_y [m]", as in the CSV header
        const std::vector<std::string> heads = split(cols, ','),
                                       units = split(string_attr(s, d.get(), "units", path), ',');
        if (heads.size() == units.size()) {
          cols.clear();
          for (std::size_t c = 0; c < heads.size(); ++c) {
            cols += (c > 0 ? "," : "") + monitor_header_cell(heads[c], units[c]);
          }
        }
      }
      std::size_t cut = 0;
      for (int k = 0; k < 12 && cut != std::string::npos; ++k) cut = cols.find(',', cut + 1);
      out << ": " << (cut == std::string::npos ? cols : cols.substr(0, cut) + ",...");
    }
    out << '\n';
  }
}

/// Every value of the numeric dataset at `path` (row-major), converted by HDF5 to T.
template <typename T>
std::vector<T> read_values(const Source& s, const std::string& path, hid_t mem_type) {
  if (!object_exists(s, path) || object_type(s, s.id.get(), path, path) != H5O_TYPE_DATASET) {
    throw ResultFileError(s.file + ": no dataset " + path);
  }
  const std::string what = "cannot read dataset " + path;
  h5::Handle d = h5::dataset(s.check(H5Dopen2(s.id.get(), path.c_str(), H5P_DEFAULT), what));
  h5::Handle t = h5::type(s.check(H5Dget_type(d.get()), what));
  const H5T_class_t type_class = H5Tget_class(t.get());
  if (type_class != H5T_INTEGER && type_class != H5T_FLOAT) {
    throw ResultFileError(s.file + ": dataset " + path + " is not numeric");
  }
  h5::Handle sp = h5::space(s.check(H5Dget_space(d.get()), what));
  const hssize_t count = s.check(H5Sget_simple_extent_npoints(sp.get()), what);
  std::vector<T> values(static_cast<std::size_t>(count));
  if (count > 0) {
    s.check(H5Dread(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), what);
  }
  return values;
}

/// A number attribute of /links (`id`), absent where it is missing or not a number.
template <typename T>
std::optional<T> links_attr(const Source& s, hid_t id, const char* name, hid_t mem_type) {
  if (!has_attribute(s, id, name, "/links") || !is_number_attr(s, id, name, "/links")) {
    return std::nullopt;
  }
  return number_attr<T>(s, id, name, mem_type, "/links");
}

/// The pairs and how they broke, counted from /links/mode (checked against the attributes).
void describe_link_modes(const Source& s, hid_t id, std::ostringstream& out) {
  if (!object_exists(s, "/links/mode")) {
    out << "(no /links/mode)\n";
    return;
  }
  const std::vector<std::uint8_t> mode = read_values<std::uint8_t>(s, "/links/mode",
                                                                   H5T_NATIVE_UINT8);
  std::array<std::int64_t, kLinkFailureModeNames.size()> by_mode{};
  std::int64_t other = 0;
  for (const std::uint8_t m : mode) {
    if (m < by_mode.size()) {
      ++by_mode[m];
    } else {
      ++other;
    }
  }
  const auto count = [&](LinkFailureMode m) { return by_mode[static_cast<std::size_t>(m)]; };
  out << mode.size() << " pairs, "
      << mode.size() - static_cast<std::size_t>(count(LinkFailureMode::intact))
      << " broken: " << count(LinkFailureMode::tension) << " tension, "
      << count(LinkFailureMode::shear) << " shear, " << count(LinkFailureMode::excavated)
      << " excavated";
  if (count(LinkFailureMode::flaw) > 0) {
    out << ", " << count(LinkFailureMode::flaw) << " across flaws";
  }
  if (count(LinkFailureMode::released) > 0) {
    out << ", " << count(LinkFailureMode::released) << " released";
  }
  if (other > 0) out << ", " << other << " of unknown mode";
  const auto tension = links_attr<std::int64_t>(s, id, "tension", H5T_NATIVE_INT64);
  const auto shear = links_attr<std::int64_t>(s, id, "shear", H5T_NATIVE_INT64);
  if ((tension && *tension != count(LinkFailureMode::tension)) ||
      (shear && *shear != count(LinkFailureMode::shear))) {
    out << " (attributes: tension " << (tension ? std::to_string(*tension) : "-") << ", shear "
        << (shear ? std::to_string(*shear) : "-") << ")";
  }
  out << '\n';
}

/// The crack length and the crack faces.
void describe_cracks(const Source& s, hid_t id, std::ostringstream& out) {
  out << "  " << pad("crack length:", 15);
  const auto crack = links_attr<double>(s, id, "crack_length", H5T_NATIVE_DOUBLE);
  out << (crack ? number(*crack) + " m" : std::string("(missing)"));
  if (object_exists(s, "/links/segments")) {
    const Shape shape = dataset_shape(s, id, "segments", "/links/segments");
    if (!shape.dims.empty()) out << ", " << shape.dims[0] << " crack faces";
  }
  if (const auto face = links_attr<double>(s, id, "face_length", H5T_NATIVE_DOUBLE)) {
    out << " of " << number(*face) << " m";
  }
  out << '\n';
}

/// The orientation histogram's bins and its fullest bin.
void describe_orientation(const Source& s, std::ostringstream& out) {
  if (object_exists(s, "/links/orientation")) {
    const std::vector<std::int64_t> bins =
        read_values<std::int64_t>(s, "/links/orientation", H5T_NATIVE_INT64);
    out << "  " << pad("orientation:", 15) << bins.size() << " bins over [0, 180) deg";
    if (!bins.empty()) {
      const double width = 180.0 / static_cast<double>(bins.size());
      std::size_t top = 0;
      for (std::size_t b = 1; b < bins.size(); ++b) top = bins[b] > bins[top] ? b : top;
      if (bins[top] > 0) {
        out << ", most in " << number(width * static_cast<double>(top)) << "-"
            << number(width * static_cast<double>(top + 1)) << " deg (" << bins[top] << ")";
      }
    }
    out << '\n';
  }
}

/// The /links summary: pairs and how they broke (counted from /links/mode), the crack length
/// and faces, the orientation histogram's bins and its fullest bin, and the datasets.
void describe_links(const Source& s, std::ostringstream& out) {
  if (!object_exists(s, "/links")) return;  // a run without fracture, or an older file
  if (object_type(s, s.id.get(), "links", "/links") != H5O_TYPE_GROUP) {
    out << pad("links:", 17) << "(/links is not a group)\n";
    return;
  }
  h5::Handle g =
      h5::group(s.check(H5Gopen2(s.id.get(), "links", H5P_DEFAULT), "cannot open /links"));
  const hid_t id = g.get();
  out << pad("links:", 17);
  describe_link_modes(s, id, out);
  describe_cracks(s, id, out);
  describe_orientation(s, out);
  for (const std::string& name : children(s, id, "/links")) {
    const std::string path = "/links/" + name;
    if (object_type(s, id, name, path) != H5O_TYPE_DATASET) continue;
    const Shape shape = dataset_shape(s, id, name, path);
    out << "  " << pad(path, 22) << pad(shape_text(shape), 12) << shape.type << '\n';
  }
}

/// Run `body`, turning allocation failures (sizes read from a damaged file) into errors.
template <typename Body>
auto guarded(const std::string& file, Body body) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    throw ResultFileError(file + ": damaged or truncated HDF5 file (a size is out of range)");
  } catch (const std::length_error&) {
    throw ResultFileError(file + ": damaged or truncated HDF5 file (a size is out of range)");
  }
}

}  // namespace

std::string describe_result(const fs::path& file) {
  return guarded(file.string(), [&] {
    const Source s = open_source(file);
    std::ostringstream out;
    out << pad("file:", 17) << s.file << '\n';
    describe_meta(s, out);
    describe_particles(s, out);
    describe_frames(s, out);
    describe_links(s, out);
    describe_monitors(s, out);
    return out.str();
  });
}

StoredScene stored_scene(const fs::path& file) {
  return guarded(file.string(), [&] {
    const Source s = open_source(file);
    if (!object_exists(s, "/meta")) throw ResultFileError(s.file + ": not an htmsph result file: no /meta");
    h5::Handle meta =
        h5::group(s.check(H5Gopen2(s.id.get(), "meta", H5P_DEFAULT), "cannot open /meta"));
    const hid_t m = meta.get();
    if (!has_attribute(s, m, "scene_text", "/meta")) {
      throw ResultFileError(s.file + ": /meta holds no scene_text (the scene it was run with)");
    }
    StoredScene out;
    out.text = string_attr(s, m, "scene_text", "/meta");
    if (has_attribute(s, m, "scene_path", "/meta")) out.path = string_attr(s, m, "scene_path", "/meta");
    if (has_attribute(s, m, "overrides", "/meta")) out.overrides = string_attr(s, m, "overrides", "/meta");
    if (has_attribute(s, m, "finished_step", "/meta")) {
      out.finished_step = number_attr<std::int64_t>(s, m, "finished_step", H5T_NATIVE_INT64, "/meta");
    }
    return out;
  });
}

std::vector<double> read_dataset(const fs::path& file, const std::string& path) {
  return guarded(file.string(), [&] {
    const Source s = open_source(file);
    return read_values<double>(s, path, H5T_NATIVE_DOUBLE);
  });
}

}  // namespace htmsph
