// ResumeSource: the frames and monitor rows of a result file that a resumed run keeps.
#include "engine/io/resume_source.hpp"

#include <algorithm>
#include <array>
#include <cstdio>

namespace htmsph::h5 {
namespace fs = std::filesystem;

namespace {

std::string frame_path(std::int64_t k) {
  std::array<char, 40> buf{};
  std::snprintf(buf.data(), buf.size(), "/frames/%06lld", static_cast<long long>(k));
  return buf.data();
}

}  // namespace

ResumeSource::ResumeSource(const fs::path& file) : file_(file.string()) {
  silence_errors();
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    throw ResultFileError(file_ + ": no such file: the run to resume has no result file");
  }
  if (H5Fis_hdf5(file_.c_str()) <= 0) throw ResultFileError(file_ + ": not an HDF5 file");
  Handle fapl = plist(check(H5Pcreate(H5P_FILE_ACCESS), file_, "cannot open"));
  H5Pset_file_locking(fapl.get(), 0, 1);
  id_ = h5::file(H5Fopen(file_.c_str(), H5F_ACC_RDONLY, fapl.get()));
  if (!id_) throw error(file_, "damaged or truncated HDF5 file: cannot open it");
}

std::int64_t ResumeSource::frames() const {
  Handle g = group(check(H5Gopen2(id_.get(), "frames", H5P_DEFAULT), file_,
                         "not an htmsph result file: cannot open /frames"));
  H5G_info_t info{};
  check(H5Gget_info(g.get(), &info), file_, "cannot read /frames");
  return static_cast<std::int64_t>(info.nlinks);
}

StoredFrame ResumeSource::frame(std::int64_t k, std::size_t n) const {
  const std::string base = frame_path(k);
  const std::string what = "cannot read " + base;
  Handle g = group(check(H5Gopen2(id_.get(), base.c_str(), H5P_DEFAULT), file_, what));
  StoredFrame f;
  // Attributes: step, time, then the float64 frame scalars, by name.
  H5O_info_t info{};
  check(H5Oget_info2(g.get(), &info, H5O_INFO_NUM_ATTRS), file_, what);
  for (hsize_t a = 0; a < info.num_attrs; ++a) {
    Handle attr = attribute(check(
        H5Aopen_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, a, H5P_DEFAULT, H5P_DEFAULT),
        file_, what));
    const ssize_t size = check(H5Aget_name(attr.get(), 0, nullptr), file_, what);
    std::string name(static_cast<std::size_t>(size) + 1, '\0');
    check(H5Aget_name(attr.get(), name.size(), name.data()), file_, what);
    name.resize(static_cast<std::size_t>(size));
    if (name == "step") {
      check(H5Aread(attr.get(), H5T_NATIVE_INT64, &f.step), file_, what + "@step");
    } else if (name == "time") {
      check(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &f.time), file_, what + "@time");
    } else {
      FrameScalar s{name, 0.0};
      check(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &s.value), file_, what + "@" + name);
      f.scalars.push_back(std::move(s));
    }
  }
  H5G_info_t ginfo{};
  check(H5Gget_info(g.get(), &ginfo), file_, what);
  for (hsize_t i = 0; i < ginfo.nlinks; ++i) {
    const ssize_t size = check(H5Lget_name_by_idx(g.get(), ".", H5_INDEX_CRT_ORDER, H5_ITER_INC,
                                                  i, nullptr, 0, H5P_DEFAULT),
                               file_, what);
    std::string name(static_cast<std::size_t>(size) + 1, '\0');
    check(H5Lget_name_by_idx(g.get(), ".", H5_INDEX_CRT_ORDER, H5_ITER_INC, i, name.data(),
                             name.size(), H5P_DEFAULT),
          file_, what);
    name.resize(static_cast<std::size_t>(size));
    const std::string path = base + "/" + name;
    Handle d = dataset(check(H5Dopen2(g.get(), name.c_str(), H5P_DEFAULT), file_,
                             "cannot read " + path));
    Handle sp = space(check(H5Dget_space(d.get()), file_, "cannot read " + path));
    std::array<hsize_t, 2> dims{0, 1};
    const int rank = check(H5Sget_simple_extent_ndims(sp.get()), file_, "cannot read " + path);
    if (rank < 1 || rank > 2) throw ResultFileError(file_ + ": " + path + " is not n or n x c");
    check(H5Sget_simple_extent_dims(sp.get(), dims.data(), nullptr), file_, "cannot read " + path);
    if (dims[0] != n) {
      throw ResultFileError(file_ + ": " + path + " has " + std::to_string(dims[0]) +
                            " rows, the run has " + std::to_string(n) + " particles");
    }
    // A frame the writer wrote holds all its values; a declared size beyond the data
    // stored (a damaged or foreign file) is refused before anything is allocated for it.
    const hsize_t stored = H5Dget_storage_size(d.get()) / sizeof(double);
    if (dims[1] == 0 || dims[1] > stored / std::max<hsize_t>(n, 1)) {
      throw ResultFileError(file_ + ": " + path + " declares " + std::to_string(dims[0]) + " x " +
                            std::to_string(dims[1]) +
                            " values but stores fewer (damaged or not written by htmsph)");
    }
    std::vector<double> values(dims[0] * dims[1]);
    if (!values.empty()) {
      check(H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
            file_, "cannot read " + path);
    }
    f.names.push_back(name);
    f.columns.push_back(dims[1]);
    f.data.push_back(std::move(values));
  }
  return f;
}

std::vector<double> ResumeSource::monitor_rows(const std::string& name, std::int64_t rows,
                                               std::size_t columns,
                                               const std::string& columns_text) const {
  const std::string path = "/monitors/" + name;
  const std::string what = "cannot read " + path;
  Handle d = dataset(check(H5Dopen2(id_.get(), path.c_str(), H5P_DEFAULT), file_, what));
  {
    Handle a = attribute(check(H5Aopen(d.get(), "columns", H5P_DEFAULT), file_, what));
    Handle t = type(check(H5Aget_type(a.get()), file_, what));
    std::string text(H5Tget_size(t.get()), '\0');
    Handle mem = type(check(H5Tcopy(H5T_C_S1), file_, what));
    check(H5Tset_size(mem.get(), text.size()), file_, what);
    check(H5Tset_cset(mem.get(), H5Tget_cset(t.get())), file_, what);
    check(H5Aread(a.get(), mem.get(), text.data()), file_, what);
    text.resize(text.find('\0') == std::string::npos ? text.size() : text.find('\0'));
    if (text != columns_text) {
      throw ResultFileError(file_ + ": " + path + " has columns '" + text + "', the run '" +
                            columns_text + "'");
    }
  }
  Handle sp = space(check(H5Dget_space(d.get()), file_, what));
  std::array<hsize_t, 2> dims{0, 0};
  if (check(H5Sget_simple_extent_ndims(sp.get()), file_, what) != 2) {
    throw ResultFileError(file_ + ": " + path + " is not a table of rows (rows x columns)");
  }
  check(H5Sget_simple_extent_dims(sp.get(), dims.data(), nullptr), file_, what);
  if (dims[1] != columns || dims[0] < static_cast<hsize_t>(rows)) {
    throw ResultFileError(file_ + ": " + path + " holds " + std::to_string(dims[0]) +
                          " rows, the checkpoint needs " + std::to_string(rows) +
                          " (the result file is older than the checkpoint)");
  }
  std::vector<double> values(static_cast<std::size_t>(rows) * columns);
  if (values.empty()) return values;
  const std::array<hsize_t, 2> start{0, 0};
  const std::array<hsize_t, 2> count{static_cast<hsize_t>(rows), columns};
  check(H5Sselect_hyperslab(sp.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
        file_, what);
  Handle mem = space(check(H5Screate_simple(2, count.data(), nullptr), file_, what));
  check(H5Dread(d.get(), H5T_NATIVE_DOUBLE, mem.get(), sp.get(), H5P_DEFAULT, values.data()), file_,
        what);
  return values;
}

}  // namespace htmsph::h5
