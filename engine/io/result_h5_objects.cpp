// ResultWriter's HDF5 objects: attributes, groups and datasets that name the file and the
// object in their errors; /meta and /particles; the room on the disk a frame claims before
// HDF5 writes it (docs/ARCHITECTURE.md, "Writing the result file").
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

#include "engine/io/result_writer_impl.hpp"
#include "engine/quantities.hpp"
#include "engine/version.hpp"

namespace htmsph {

namespace {

constexpr int format_version = 1;

}  // namespace

h5::Handle ResultWriter::Impl::scalar_space() const {
  return h5::space(h5::check(H5Screate(H5S_SCALAR), file, "cannot create a dataspace"));
}

void ResultWriter::Impl::string_attr(hid_t obj, const std::string& obj_path, const char* name,
                                     const std::string& value) const {
  const std::string what = "cannot write attribute " + obj_path + "@" + name;
  h5::Handle t = h5::type(h5::check(H5Tcopy(H5T_C_S1), file, what));
  h5::check(H5Tset_size(t.get(), value.size() + 1), file, what);
  h5::check(H5Tset_strpad(t.get(), H5T_STR_NULLTERM), file, what);
  h5::check(H5Tset_cset(t.get(), H5T_CSET_UTF8), file, what);
  h5::Handle s = scalar_space();
  h5::Handle a = h5::attribute(
      h5::check(H5Acreate2(obj, name, t.get(), s.get(), H5P_DEFAULT, H5P_DEFAULT), file, what));
  h5::check(H5Awrite(a.get(), t.get(), value.c_str()), file, what);
}

void ResultWriter::Impl::number_attr(hid_t obj, const std::string& obj_path, const char* name,
                                     hid_t file_type, hid_t mem_type, const void* value) const {
  const std::string what = "cannot write attribute " + obj_path + "@" + name;
  h5::Handle s = scalar_space();
  h5::Handle a = h5::attribute(
      h5::check(H5Acreate2(obj, name, file_type, s.get(), H5P_DEFAULT, H5P_DEFAULT), file, what));
  h5::check(H5Awrite(a.get(), mem_type, value), file, what);
}

h5::Handle ResultWriter::Impl::make_group(hid_t parent, const std::string& path,
                                          const std::string& name) const {
  return h5::group(h5::check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT),
                             file, "cannot create group " + path));
}

h5::Handle ResultWriter::Impl::write_array(hid_t parent, const std::string& path,
                                           const std::string& name, std::size_t rows,
                                           std::size_t columns, hid_t file_type, hid_t mem_type,
                                           const void* data) const {
  const std::string what = "cannot create dataset " + path;
  const std::array<hsize_t, 2> dims{rows, columns};
  h5::Handle s = h5::space(
      h5::check(H5Screate_simple(columns == 0 ? 1 : 2, dims.data(), nullptr), file, what));
  h5::Handle d = h5::dataset(h5::check(
      H5Dcreate2(parent, name.c_str(), file_type, s.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
      file, what));
  if (rows * std::max<std::size_t>(columns, 1) > 0) {
    h5::check(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), file,
              "cannot write dataset " + path);
  }
  return d;
}

void ResultWriter::Impl::write_dataset(hid_t parent, const std::string& path,
                                       const std::string& name, std::size_t columns,
                                       hid_t file_type, hid_t mem_type, const void* data) const {
  h5::Handle d =
      write_array(parent, path, name, n, columns == 1 ? 0 : columns, file_type, mem_type, data);
  if (columns > 1) {
    string_attr(d.get(), path, "components",
                result_names::join(result_names::component_names(name, columns), ','));
  }
  if (const std::string units = frame_field_units(name);
      !units.empty() && path.starts_with("/frames/")) {
    string_attr(d.get(), path, "units", units);
  }
}

void ResultWriter::Impl::write_meta(const RunMeta& meta) const {
  h5::Handle g = make_group(h5file.get(), "/meta", "meta");
  const hid_t id = g.get();
  string_attr(id, "/meta", "scene_path", meta.scene_path);
  string_attr(id, "/meta", "scene_text", meta.scene_text);
  string_attr(id, "/meta", "resolved_scene", meta.resolved_scene);
  string_attr(id, "/meta", "overrides", result_names::join(meta.overrides, '\n'));
  string_attr(id, "/meta", "version", meta.version.empty() ? std::string(version()) : meta.version);
  string_attr(id, "/meta", "git_revision",
              meta.git_revision.empty() ? std::string(git_revision()) : meta.git_revision);
  number_attr(id, "/meta", "seed", H5T_STD_U64LE, H5T_NATIVE_UINT64, &meta.seed);
  number_attr(id, "/meta", "threads", H5T_STD_I32LE, H5T_NATIVE_INT, &meta.threads);
  string_attr(id, "/meta", "precision", meta.precision);
  string_attr(id, "/meta", "simd", meta.simd);
  string_attr(id, "/meta", "units", "SI");
  number_attr(id, "/meta", "format_version", H5T_STD_I32LE, H5T_NATIVE_INT, &format_version);
}

void ResultWriter::Impl::write_particles(const Particles& particles, const GroupTable& groups) {
  auto require = [&](std::size_t size, const char* array) {
    if (size != n) {
      throw ResultFileError(file + ": cannot write /particles: Particles::" + array + " has " +
                            std::to_string(size) + " values, n is " + std::to_string(n));
    }
  };
  require(particles.X.size(), "X");
  require(particles.Y.size(), "Y");
  require(particles.volume.size(), "volume");
  require(particles.groups.size(), "groups");
  require(particles.material.size(), "material");

  h5::Handle g = make_group(h5file.get(), "/particles", "particles");
  scratch.resize(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    scratch[2 * i] = particles.X[i];
    scratch[2 * i + 1] = particles.Y[i];
  }
  write_dataset(g.get(), "/particles/X", "X", 2, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, scratch.data());
  write_dataset(g.get(), "/particles/group", "group", 1, H5T_STD_U64LE, H5T_NATIVE_UINT64,
                particles.groups.data());
  {
    h5::Handle d = h5::dataset(h5::check(H5Dopen2(g.get(), "group", H5P_DEFAULT), file,
                                         "cannot open dataset /particles/group"));
    string_attr(d.get(), "/particles/group", "group_names", result_names::join(groups.names, '\n'));
  }
  write_dataset(g.get(), "/particles/volume", "volume", 1, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                particles.volume.data());
  write_dataset(g.get(), "/particles/material", "material", 1, H5T_STD_U16LE, H5T_NATIVE_UINT16,
                particles.material.data());

  // For the XDMF readers: the vertex cells' connectivity (0 .. n-1; a Polyvertex topology
  // without it opens with no cells in Xdmf3) and one 0/1 mask a region.
  {
    std::vector<std::uint32_t> vertex(n);
    for (std::size_t i = 0; i < n; ++i) vertex[i] = static_cast<std::uint32_t>(i);
    write_dataset(g.get(), "/particles/vertex", "vertex", 1, H5T_STD_U32LE, H5T_NATIVE_UINT32,
                  vertex.data());
  }
  h5::Handle rg = make_group(g.get(), "/particles/regions", "regions");
  std::vector<std::uint8_t> mask(n);
  region_masks.clear();
  for (std::size_t b = 0; b < groups.names.size() && b < 64; ++b) {
    const std::string name = result_names::safe_name(groups.names[b]);
    for (std::size_t i = 0; i < n; ++i) mask[i] = (particles.groups[i] >> b & 1U) != 0 ? 1 : 0;
    write_dataset(rg.get(), "/particles/regions/" + name, name, 1, H5T_STD_U8LE, H5T_NATIVE_UINT8,
                  mask.data());
    region_masks.push_back(name);
  }
}

void ResultWriter::Impl::write_view(hid_t parent, const std::string& path, const std::string& name,
                                    const std::string& source, std::size_t source_columns,
                                    std::span<const std::size_t> columns, bool vector) const {
  const std::string what = "cannot create dataset " + path;
  h5::Handle vdcpl = h5::plist(h5::check(H5Pcopy(dcpl.get()), file, what));
  const double zero = 0;
  h5::check(H5Pset_fill_value(vdcpl.get(), H5T_NATIVE_DOUBLE, &zero), file, what);
  const std::array<hsize_t, 2> vdims{n, 3};
  const std::array<hsize_t, 2> sdims{n, source_columns};
  h5::Handle vspace =
      h5::space(h5::check(H5Screate_simple(vector ? 2 : 1, vdims.data(), nullptr), file, what));
  h5::Handle sspace = h5::space(h5::check(H5Screate_simple(2, sdims.data(), nullptr), file, what));
  for (std::size_t k = 0; k < columns.size(); ++k) {
    const std::array<hsize_t, 2> vstart{0, k}, sstart{0, columns[k]}, count{n, 1};
    if (vector) {
      h5::check(H5Sselect_hyperslab(vspace.get(), H5S_SELECT_SET, vstart.data(), nullptr,
                                    count.data(), nullptr),
                file, what);
    }
    h5::check(H5Sselect_hyperslab(sspace.get(), H5S_SELECT_SET, sstart.data(), nullptr,
                                  count.data(), nullptr),
              file, what);
    h5::check(H5Pset_virtual(vdcpl.get(), vspace.get(), ".", source.c_str(), sspace.get()), file,
              what);
  }
  h5::check(H5Sselect_all(vspace.get()), file, what);
  h5::Handle d = h5::dataset(h5::check(H5Dcreate2(parent, name.c_str(), H5T_IEEE_F64LE,
                                                  vspace.get(), H5P_DEFAULT, vdcpl.get(),
                                                  H5P_DEFAULT),
                                       file, what));
}

// --- room on the disk ---------------------------------------------------------------------

bool ResultWriter::Impl::file_end(int& fd, hsize_t& end) const {
  void* handle = nullptr;
  if (!h5file || H5Fget_vfd_handle(h5file.get(), H5P_DEFAULT, &handle) < 0 || handle == nullptr ||
      H5Fget_filesize(h5file.get(), &end) < 0) {
    H5Eclear2(H5E_DEFAULT);
    return false;
  }
  fd = *static_cast<int*>(handle);
  return true;
}

void ResultWriter::Impl::claim_room(hsize_t bytes, const std::string& what) {
  int fd = -1;
  hsize_t end = 0;
  if (!file_end(fd, end)) return;
  const hsize_t want = bytes + close_reserve();
  const int rc = ::posix_fallocate(fd, static_cast<off_t>(end), static_cast<off_t>(want));
  if (rc == 0 || rc == EINVAL || rc == EOPNOTSUPP) return;  // claimed, or no such call here
  trim_room();
  throw ResultFileError(file + ": cannot write " + what + ": " + std::strerror(rc) + " (" +
                        std::to_string(want) + " bytes wanted); the file keeps the " +
                        std::to_string(frame_count) + " frame(s) written before");
}

void ResultWriter::Impl::trim_room(hsize_t keep) const {
  int fd = -1;
  hsize_t end = 0;
  if (!file_end(fd, end)) return;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && static_cast<hsize_t>(st.st_size) > end + keep) {
    (void)::ftruncate(fd, static_cast<off_t>(end + keep));
  }
}

}  // namespace htmsph
