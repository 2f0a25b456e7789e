// Checkpoint files: sections of named 1-D arrays in HDF5, each with an FNV-1a checksum,
// written to FILE.tmp, fsync'ed and renamed (engine/io/checkpoint_file.hpp holds the layout).
// HDF5 checksums its metadata (object headers with the V18 format bounds) but not raw data;
// the per-array hash covers the data, so a flipped byte anywhere is reported.
#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <array>
#include <cstring>
#include <system_error>

#include "engine/io/checkpoint_file.hpp"
#include "engine/io/h5_handle.hpp"

namespace htmsph {
namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "htmsph checkpoint";
constexpr int kFormatVersion = 1;

/// HDF5 file and memory types of each Array alternative, in variant order.
struct TypePair {
  hid_t file, memory;
};
TypePair types_of(std::size_t alternative) {
  switch (alternative) {
    case 0: return {H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE};
    case 1: return {H5T_STD_I64LE, H5T_NATIVE_INT64};
    case 2: return {H5T_STD_I32LE, H5T_NATIVE_INT32};
    case 3: return {H5T_STD_U64LE, H5T_NATIVE_UINT64};
    case 4: return {H5T_STD_U32LE, H5T_NATIVE_UINT32};
    case 5: return {H5T_STD_U16LE, H5T_NATIVE_UINT16};
    default: return {H5T_STD_U8LE, H5T_NATIVE_UINT8};
  }
}

/// The Array alternative of a stored dataset type, or -1 for one a checkpoint never holds.
int alternative_of(hid_t type) {
  const H5T_class_t c = H5Tget_class(type);
  const std::size_t size = H5Tget_size(type);
  if (c == H5T_FLOAT) return size == 8 ? 0 : -1;
  if (c != H5T_INTEGER) return -1;
  const bool is_signed = H5Tget_sign(type) == H5T_SGN_2;
  if (is_signed) return size == 8 ? 1 : size == 4 ? 2 : -1;
  switch (size) {
    case 8: return 3;
    case 4: return 4;
    case 2: return 5;
    case 1: return 6;
    default: return -1;
  }
}

template <std::size_t I = 0>
StateRecord::Array make_array(std::size_t alternative, std::size_t size) {
  if constexpr (I + 1 < std::variant_size_v<StateRecord::Array>) {
    if (alternative != I) return make_array<I + 1>(alternative, size);
  }
  return StateRecord::Array{std::in_place_index<I>,
                            std::variant_alternative_t<I, StateRecord::Array>(size)};
}

/// Flush `path` (a file or directory) to the disk.
void sync_path(const fs::path& path, bool directory) {
  const int fd = ::open(path.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDWR) | O_CLOEXEC);
  if (fd < 0) {
    throw ResultFileError(path.string() + ": cannot open to sync: " + std::strerror(errno));
  }
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw ResultFileError(path.string() + ": cannot sync: " + std::strerror(err));
}

/// FILE.tmp created, truncated, with the format bounds, no timestamps, links in creation order.
h5::Handle create_file(const std::string& name) {
  h5::Handle fcpl = h5::plist(h5::check(H5Pcreate(H5P_FILE_CREATE), name, "cannot create"));
  h5::check(H5Pset_obj_track_times(fcpl.get(), 0), name, "cannot create");
  h5::check(H5Pset_link_creation_order(fcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
            name, "cannot create");
  h5::Handle fapl = h5::plist(h5::check(H5Pcreate(H5P_FILE_ACCESS), name, "cannot create"));
  h5::check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST), name,
            "cannot create");
  return h5::file(h5::check(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), name,
                            "cannot create"));
}

/// The attributes /@format and /@format_version.
void write_format(hid_t f, hid_t scalar, const std::string& name) {
  const std::string what = "cannot write attribute /@format";
  h5::Handle t = h5::type(h5::check(H5Tcopy(H5T_C_S1), name, what));
  h5::check(H5Tset_size(t.get(), std::strlen(kFormat) + 1), name, what);
  h5::Handle a = h5::attribute(h5::check(
      H5Acreate2(f, "format", t.get(), scalar, H5P_DEFAULT, H5P_DEFAULT), name, what));
  h5::check(H5Awrite(a.get(), t.get(), kFormat), name, what);
  h5::Handle v = h5::attribute(
      h5::check(H5Acreate2(f, "format_version", H5T_STD_I32LE, scalar, H5P_DEFAULT, H5P_DEFAULT),
                name, "cannot write attribute /@format_version"));
  h5::check(H5Awrite(v.get(), H5T_NATIVE_INT, &kFormatVersion), name,
            "cannot write attribute /@format_version");
}

/// One array as the dataset `path` (`key` in group `g`) with its checksum attribute fnv1a64.
void write_array(hid_t g, const std::string& key, const std::string& path,
                 const StateRecord::Array& array, hid_t dcpl, hid_t scalar,
                 const std::string& name) {
  const TypePair t = types_of(array.index());
  std::visit(
      [&](const auto& v) {
        const std::array<hsize_t, 1> dims{v.size()};
        h5::Handle sp = h5::space(h5::check(H5Screate_simple(1, dims.data(), nullptr), name,
                                            "cannot create dataset " + path));
        h5::Handle d = h5::dataset(
            h5::check(H5Dcreate2(g, key.c_str(), t.file, sp.get(), H5P_DEFAULT, dcpl, H5P_DEFAULT),
                      name, "cannot create dataset " + path));
        if (!v.empty()) {
          h5::check(H5Dwrite(d.get(), t.memory, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), name,
                    "cannot write dataset " + path);
        }
        const std::uint64_t sum = fnv1a64(v.data(), v.size() * sizeof(v[0]));
        h5::Handle a = h5::attribute(h5::check(
            H5Acreate2(d.get(), "fnv1a64", H5T_STD_U64LE, scalar, H5P_DEFAULT, H5P_DEFAULT), name,
            "cannot write attribute " + path + "@fnv1a64"));
        h5::check(H5Awrite(a.get(), H5T_NATIVE_UINT64, &sum), name,
                  "cannot write attribute " + path + "@fnv1a64");
      },
      array);
}

/// Every section of `data` as a group of datasets in FILE.tmp, closed.
void write_sections(const std::string& name, const CheckpointData& data) {
  h5::Handle f = create_file(name);
  h5::Handle gcpl = h5::plist(h5::check(H5Pcreate(H5P_GROUP_CREATE), name, "cannot create"));
  h5::check(H5Pset_obj_track_times(gcpl.get(), 0), name, "cannot create");
  h5::check(H5Pset_link_creation_order(gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
            name, "cannot create");
  h5::Handle dcpl = h5::plist(h5::check(H5Pcreate(H5P_DATASET_CREATE), name, "cannot create"));
  h5::check(H5Pset_obj_track_times(dcpl.get(), 0), name, "cannot create");
  h5::Handle scalar = h5::space(h5::check(H5Screate(H5S_SCALAR), name, "cannot create"));
  write_format(f.get(), scalar.get(), name);
  for (const StateRecord& s : data.sections) {
    const std::string gpath = "/" + s.name;
    h5::Handle g = h5::group(
        h5::check(H5Gcreate2(f.get(), s.name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), name,
                  "cannot create group " + gpath));
    for (const auto& [key, array] : s.arrays) {
      write_array(g.get(), key, gpath + "/" + key, array, dcpl.get(), scalar.get(), name);
    }
  }
  if (!f.reset()) throw h5::error(name, "cannot close");
}

/// A damaged checkpoint's error: `what` and HDF5's innermost reason.
CheckpointError damaged(const std::string& name, const std::string& what) {
  std::string m = name + ": damaged checkpoint: " + what;
  if (const std::string detail = h5::innermost_error(); !detail.empty()) m += " (" + detail + ")";
  return {m, true};
}

/// The format attributes: an htmsph checkpoint of the version this engine reads.
void check_format(hid_t f, const std::string& name) {
  if (H5Aexists(f, "format") <= 0) {
    throw CheckpointError(name + ": not an htmsph checkpoint (no format attribute; a result "
                                 "file or another HDF5 file?)",
                          true);
  }
  h5::Handle a = h5::attribute(H5Aopen(f, "format", H5P_DEFAULT));
  h5::Handle t = h5::type(H5Aget_type(a.get()));
  if (!a || !t || H5Tget_class(t.get()) != H5T_STRING) throw damaged(name, "bad format attribute");
  std::string text(H5Tget_size(t.get()), '\0');
  h5::Handle mt = h5::type(H5Tcopy(H5T_C_S1));
  H5Tset_size(mt.get(), text.size());
  if (H5Aread(a.get(), mt.get(), text.data()) < 0) throw damaged(name, "cannot read /@format");
  text.resize(std::strlen(text.c_str()));
  if (text != kFormat) {
    throw CheckpointError(name + ": not an htmsph checkpoint (format '" + text + "')", true);
  }
  int version = 0;
  h5::Handle v = h5::attribute(H5Aopen(f, "format_version", H5P_DEFAULT));
  if (!v || H5Aread(v.get(), H5T_NATIVE_INT, &version) < 0) {
    throw damaged(name, "cannot read /@format_version");
  }
  if (version != kFormatVersion) {
    throw CheckpointError(name + ": checkpoint format version " + std::to_string(version) +
                              ", this engine reads version " + std::to_string(kFormatVersion),
                          false);
  }
}

/// The names of a group's links, in creation order.
std::vector<std::string> list_group(hid_t group, const std::string& path, const std::string& name) {
  H5G_info_t info{};
  if (H5Gget_info(group, &info) < 0) throw damaged(name, "cannot read group " + path);
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t size = H5Lget_name_by_idx(group, ".", H5_INDEX_CRT_ORDER, H5_ITER_INC, i,
                                            nullptr, 0, H5P_DEFAULT);
    if (size < 0) throw damaged(name, "cannot list group " + path);
    std::string n(static_cast<std::size_t>(size) + 1, '\0');
    if (H5Lget_name_by_idx(group, ".", H5_INDEX_CRT_ORDER, H5_ITER_INC, i, n.data(), n.size(),
                           H5P_DEFAULT) < 0) {
      throw damaged(name, "cannot list group " + path);
    }
    n.resize(static_cast<std::size_t>(size));
    names.push_back(std::move(n));
  }
  return names;
}

/// The dataset `path` (`key` in group `g`): a 1-D array of a checkpoint's types whose data
/// matches its checksum.
StateRecord::Array read_array(hid_t g, const std::string& key, const std::string& path,
                              const std::string& name) {
  h5::Handle d = h5::dataset(H5Dopen2(g, key.c_str(), H5P_DEFAULT));
  if (!d) throw damaged(name, "cannot open dataset " + path);
  h5::Handle t = h5::type(H5Dget_type(d.get()));
  h5::Handle sp = h5::space(H5Dget_space(d.get()));
  if (!t || !sp || H5Sget_simple_extent_ndims(sp.get()) != 1) {
    throw damaged(name, "dataset " + path + " is not a 1-D array");
  }
  const int alt = alternative_of(t.get());
  if (alt < 0) throw damaged(name, "dataset " + path + " has a type no checkpoint holds");
  hsize_t size = 0;
  H5Sget_simple_extent_dims(sp.get(), &size, nullptr);
  // write_checkpoint stores every value; a declared size beyond the data stored is
  // damage, refused before anything is allocated for it.
  if (size > H5Dget_storage_size(d.get()) / H5Tget_size(t.get())) {
    throw damaged(name, "dataset " + path + " declares " + std::to_string(size) +
                            " values but stores fewer");
  }
  StateRecord::Array array = make_array(static_cast<std::size_t>(alt), size);
  const TypePair tp = types_of(static_cast<std::size_t>(alt));
  std::uint64_t stored = 0;
  h5::Handle a = h5::attribute(H5Aopen(d.get(), "fnv1a64", H5P_DEFAULT));
  if (!a || H5Aread(a.get(), H5T_NATIVE_UINT64, &stored) < 0) {
    throw damaged(name, "no checksum on " + path);
  }
  std::visit(
      [&](auto& v) {
        if (!v.empty() &&
            H5Dread(d.get(), tp.memory, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) {
          throw damaged(name, "cannot read dataset " + path);
        }
        if (fnv1a64(v.data(), v.size() * sizeof(v[0])) != stored) {
          throw damaged(name, "checksum of " + path + " does not match its data");
        }
      },
      array);
  return array;
}

}  // namespace

std::uint64_t fnv1a64(const void* bytes, std::size_t size) {
  std::uint64_t h = 14695981039346656037ULL;
  const auto* b = static_cast<const unsigned char*>(bytes);
  for (std::size_t i = 0; i < size; ++i) {
    h ^= b[i];
    h *= 1099511628211ULL;
  }
  return h;
}

void StateRecord::missing(std::string_view key) const {
  throw CheckpointError("checkpoint section '" + name + "' has no array '" + std::string(key) +
                            "' (written by another version of the engine?)",
                        false);
}

void StateRecord::wrong_type(std::string_view key) const {
  throw CheckpointError("checkpoint array " + name + "/" + std::string(key) +
                            " is of another type than this engine stores",
                        false);
}

void StateRecord::wrong_size(std::string_view key, std::size_t found, std::size_t expected,
                             bool damaged) const {
  const std::string where = "checkpoint array " + name + "/" + std::string(key) + " holds " +
                            std::to_string(found) + " values, ";
  if (damaged) {
    throw CheckpointError(where + "this engine writes " + std::to_string(expected), true);
  }
  throw CheckpointError(where + "this run has " + std::to_string(expected) +
                            " (another scene or discretisation?)",
                        false);
}

const StateRecord& CheckpointData::section(std::string_view name) const {
  for (const StateRecord& s : sections) {
    if (s.name == name) return s;
  }
  throw CheckpointError("checkpoint has no section '" + std::string(name) + "'", false);
}

bool CheckpointData::has(std::string_view name) const {
  for (const StateRecord& s : sections) {
    if (s.name == name) return true;
  }
  return false;
}

void write_checkpoint(const fs::path& file, const CheckpointData& data) {
  h5::silence_errors();
  const fs::path tmp = fs::path(file.string() + ".tmp");
  const std::string name = tmp.string();
  try {
    write_sections(name, data);
    sync_path(tmp, false);
    std::error_code ec;
    fs::rename(tmp, file, ec);
    if (ec) throw ResultFileError(file.string() + ": cannot rename from " + name + ": " + ec.message());
    sync_path(file.parent_path().empty() ? fs::path(".") : file.parent_path(), true);
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

CheckpointData read_checkpoint(const fs::path& file) {
  h5::silence_errors();
  const std::string name = file.string();
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw CheckpointError(name + ": no such file", true);
  const htri_t is_hdf5 = H5Fis_hdf5(name.c_str());
  if (is_hdf5 <= 0) throw CheckpointError(name + ": not an HDF5 file (damaged checkpoint?)", true);
  h5::Handle fapl = h5::plist(H5Pcreate(H5P_FILE_ACCESS));
  if (!fapl) throw damaged(name, "cannot open");
  H5Pset_file_locking(fapl.get(), 0, 1);
  h5::Handle f = h5::file(H5Fopen(name.c_str(), H5F_ACC_RDONLY, fapl.get()));
  if (!f) throw damaged(name, "cannot open it");
  // The format attribute tells a checkpoint from any other HDF5 file (a result file).
  check_format(f.get(), name);

  CheckpointData data;
  for (const std::string& section : list_group(f.get(), "/", name)) {
    const std::string gpath = "/" + section;
    h5::Handle g = h5::group(H5Gopen2(f.get(), section.c_str(), H5P_DEFAULT));
    if (!g) throw damaged(name, "cannot open group " + gpath);
    StateRecord& rec = data.add(section);
    for (const std::string& key : list_group(g.get(), gpath, name)) {
      rec.arrays.emplace_back(key, read_array(g.get(), key, gpath + "/" + key, name));
    }
  }
  return data;
}

}  // namespace htmsph
