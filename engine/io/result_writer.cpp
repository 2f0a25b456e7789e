// ResultWriter: DIR/run.h5 (HDF5 C API), DIR/run.xdmf for ParaView, DIR/monitors/*.csv.
// The layout is the contract of README.md and docs/ARCHITECTURE.md ("Data"); why the file
// is written as it is (format bounds for bitwise identical files that a killed run leaves
// readable, what such a run keeps, the resumed run's copies, the XDMF grids) is in
// docs/ARCHITECTURE.md, "Writing the result file".
#include <fcntl.h>
#include <hdf5.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <system_error>

#include "engine/io/h5_handle.hpp"
#include "engine/io/result_file.hpp"
#include "engine/io/resume_source.hpp"
#include "engine/version.hpp"
#include "kernels/link_failure.hpp"

namespace htmsph {
namespace fs = std::filesystem;

namespace {

constexpr int format_version = 1;

std::string frame_name(std::int64_t k) {
  std::array<char, 32> buf{};
  std::snprintf(buf.data(), buf.size(), "%06lld", static_cast<long long>(k));
  return buf.data();
}

std::string number(double value) {
  std::array<char, 32> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return {buf.data(), result.ptr};
}

std::string join(const std::vector<std::string>& parts, char separator) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += separator;
    out += parts[i];
  }
  return out;
}

/// Names of the columns of a multi-column field: x, y for two, xx yy xy zz for sigma.
std::vector<std::string> component_names(const std::string& field, std::size_t columns) {
  if (columns == 4 && field == "sigma") return {"xx", "yy", "xy", "zz"};
  if (columns == 2) return {"x", "y"};
  if (columns == 3) return {"x", "y", "z"};
  std::vector<std::string> names;
  for (std::size_t c = 0; c < columns; ++c) names.push_back(std::to_string(c));
  return names;
}

/// SI units of the contract's frame fields ("" for dimensionless or unknown).
std::string field_units(const std::string& field) {
  if (field == "u") return "m";
  if (field == "v" || field == "vw" || field == "kappa") return "m/s";
  if (field == "sigma" || field == "p") return "Pa";
  if (field == "T") return "degC";
  return "";
}

/// Letters, digits, '_', '-' and '.', not starting with '.': safe as an HDF5 link name, a
/// file name and XML text.
bool valid_name(const std::string& name) {
  if (name.empty() || name.front() == '.') return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

/// Throw when another process holds `path` locked, as HDF5 does for a file it has open.
/// H5Fcreate with H5F_ACC_TRUNC truncates the file before it finds the lock, so a second run
/// into the same directory would wipe a live run's file without this check.
void refuse_if_in_use(const fs::path& path, const std::string& file) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;  // missing (the usual case) or unreadable: H5Fcreate reports the latter
  const bool in_use = ::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);  // and with it our lock
  if (in_use) {
    throw ResultFileError(file +
                          ": in use by another process (a running writer or an open reader); "
                          "not replaced");
  }
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using CFile = std::unique_ptr<std::FILE, FileCloser>;

struct FieldShape {
  std::string name;
  std::size_t columns = 1;
};

}  // namespace

struct ResultWriter::Impl {
  fs::path dir;
  fs::path h5_path;
  fs::path xdmf_path;
  std::string file;  // h5_path as text, for messages
  std::size_t n = 0;
  h5::Handle h5file;
  h5::Handle gcpl;  // groups: no timestamps, links in creation order
  h5::Handle dcpl;  // fixed-size datasets: contiguous, no timestamps
  h5::Handle frames_group;
  h5::Handle monitors_group;
  std::int64_t frame_count = 0;
  std::string xdmf_text;        // run.xdmf up to the closing tags: header and one <Grid> per frame
  std::vector<double> scratch;  // row-major n x c staging for multi-column fields

  struct Monitor {
    std::string name;
    std::size_t columns = 0;  // including time and step
    h5::Handle dataset;
    hsize_t rows = 0;
    fs::path csv_path;
    fs::path final_csv;  // resuming: the CSV that csv_path replaces at finish_resume
    CFile csv;
  };
  std::vector<Monitor> monitors;
  std::string line;  // CSV line staging
  bool closed = false;
  // resuming: the old run.h5, the rows to keep per monitor, and the file h5_path replaces
  std::unique_ptr<h5::ResumeSource> resume;
  std::vector<std::pair<std::string, std::int64_t>> resume_rows;
  fs::path final_h5;

  // --- HDF5 helpers naming this file and the object in their errors ---------------------

  h5::Handle scalar_space() const {
    return h5::space(h5::check(H5Screate(H5S_SCALAR), file, "cannot create a dataspace"));
  }

  /// A fixed-size string attribute (UTF-8, null-terminated). Fixed rather than
  /// variable-length: a variable-length string lives in the global heap, which carries no
  /// checksum, and HDF5 1.10 reads a damaged one out of bounds; a fixed string lives in the
  /// checksummed object header (h5py reads it as bytes: .decode()).
  void string_attr(hid_t obj, const std::string& obj_path, const char* name,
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

  void number_attr(hid_t obj, const std::string& obj_path, const char* name, hid_t file_type,
                   hid_t mem_type, const void* value) const {
    const std::string what = "cannot write attribute " + obj_path + "@" + name;
    h5::Handle s = scalar_space();
    h5::Handle a = h5::attribute(
        h5::check(H5Acreate2(obj, name, file_type, s.get(), H5P_DEFAULT, H5P_DEFAULT), file, what));
    h5::check(H5Awrite(a.get(), mem_type, value), file, what);
  }

  h5::Handle make_group(hid_t parent, const std::string& path, const std::string& name) const {
    return h5::group(
        h5::check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), file,
                  "cannot create group " + path));
  }

  /// A contiguous dataset of `rows` values (`columns` == 0) or `rows` x `columns` written
  /// from `data` (row-major; unread when empty).
  h5::Handle write_array(hid_t parent, const std::string& path, const std::string& name,
                         std::size_t rows, std::size_t columns, hid_t file_type, hid_t mem_type,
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

  /// A particle dataset: n x `columns` (n when columns == 1), with its components and units.
  void write_dataset(hid_t parent, const std::string& path, const std::string& name,
                     std::size_t columns, hid_t file_type, hid_t mem_type, const void* data) const {
    h5::Handle d = write_array(parent, path, name, n, columns == 1 ? 0 : columns, file_type,
                               mem_type, data);
    if (columns > 1) {
      string_attr(d.get(), path, "components", join(component_names(name, columns), ','));
    }
    if (const std::string units = field_units(name);
        !units.empty() && path.starts_with("/frames/")) {
      string_attr(d.get(), path, "units", units);
    }
  }

  void write_meta(const RunMeta& meta) const {
    h5::Handle g = make_group(h5file.get(), "/meta", "meta");
    const hid_t id = g.get();
    string_attr(id, "/meta", "scene_path", meta.scene_path);
    string_attr(id, "/meta", "scene_text", meta.scene_text);
    string_attr(id, "/meta", "resolved_scene", meta.resolved_scene);
    string_attr(id, "/meta", "overrides", join(meta.overrides, '\n'));
    string_attr(id, "/meta", "version",
                meta.version.empty() ? std::string(version()) : meta.version);
    string_attr(id, "/meta", "git_revision",
                meta.git_revision.empty() ? std::string(git_revision()) : meta.git_revision);
    number_attr(id, "/meta", "seed", H5T_STD_U64LE, H5T_NATIVE_UINT64, &meta.seed);
    number_attr(id, "/meta", "threads", H5T_STD_I32LE, H5T_NATIVE_INT, &meta.threads);
    string_attr(id, "/meta", "precision", meta.precision);
    string_attr(id, "/meta", "simd", meta.simd);
    string_attr(id, "/meta", "units", "SI");
    number_attr(id, "/meta", "format_version", H5T_STD_I32LE, H5T_NATIVE_INT, &format_version);
  }

  void write_particles(const Particles& particles, const GroupTable& groups) {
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
    write_dataset(g.get(), "/particles/X", "X", 2, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                  scratch.data());
    write_dataset(g.get(), "/particles/group", "group", 1, H5T_STD_U64LE, H5T_NATIVE_UINT64,
                  particles.groups.data());
    {
      h5::Handle d = h5::dataset(h5::check(H5Dopen2(g.get(), "group", H5P_DEFAULT), file,
                                           "cannot open dataset /particles/group"));
      string_attr(d.get(), "/particles/group", "group_names", join(groups.names, '\n'));
    }
    write_dataset(g.get(), "/particles/volume", "volume", 1, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                  particles.volume.data());
    write_dataset(g.get(), "/particles/material", "material", 1, H5T_STD_U16LE, H5T_NATIVE_UINT16,
                  particles.material.data());
  }

  // --- XDMF ---------------------------------------------------------------------------

  std::string xdmf_data_item(const std::string& path, const std::string& dims,
                             const char* number_type, int precision) const {
    return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"" + number_type + "\" Precision=\"" +
           std::to_string(precision) + "\" Format=\"HDF\">run.h5:" + path + "</DataItem>";
  }

  std::string xdmf_grid(const std::string& name, double time,
                        const std::vector<FieldShape>& fields) const {
    const std::string ns = std::to_string(n);
    std::string x;
    x += "      <Grid Name=\"" + name + "\" GridType=\"Uniform\">\n";
    x += "        <Time Value=\"" + number(time) + "\"/>\n";
    x += "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + ns +
         "\" NodesPerElement=\"1\"/>\n";
    x += "        <Geometry GeometryType=\"XY\">\n          " +
         xdmf_data_item("/particles/X", ns + " 2", "Float", 8) + "\n        </Geometry>\n";
    auto scalar = [&](const std::string& attr, const std::string& item) {
      x += "        <Attribute Name=\"" + attr + "\" AttributeType=\"Scalar\" Center=\"Node\">\n";
      x += "          " + item + "\n        </Attribute>\n";
    };
    scalar("group", xdmf_data_item("/particles/group", ns, "Int", 8));
    scalar("material", xdmf_data_item("/particles/material", ns, "UInt", 2));
    scalar("volume", xdmf_data_item("/particles/volume", ns, "Float", 8));
    for (const FieldShape& f : fields) {
      const std::string path = "/frames/" + name + "/" + f.name;
      if (f.columns == 1) {
        scalar(f.name, xdmf_data_item(path, ns, "Float", 8));
        continue;
      }
      const std::string cs = std::to_string(f.columns);
      const std::vector<std::string> parts = component_names(f.name, f.columns);
      for (std::size_t c = 0; c < f.columns; ++c) {
        const std::string slab =
            "<DataItem ItemType=\"HyperSlab\" Type=\"HyperSlab\" Dimensions=\"" + ns +
            " 1\">\n            <DataItem Dimensions=\"3 2\" NumberType=\"Int\" Format=\"XML\">0 " +
            std::to_string(c) + " 1 1 " + ns + " 1</DataItem>\n            " +
            xdmf_data_item(path, ns + " " + cs, "Float", 8) + "\n          </DataItem>";
        scalar(f.name + "_" + parts[c], slab);
      }
    }
    x += "      </Grid>\n";
    return x;
  }

  static constexpr const char* xdmf_header =
      "<?xml version=\"1.0\" ?>\n"
      "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      "<Xdmf Version=\"3.0\">\n"
      "  <Domain>\n"
      "    <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  static constexpr std::string_view xdmf_footer = "    </Grid>\n  </Domain>\n</Xdmf>\n";

  /// Rewrite run.xdmf through run.xdmf.tmp and a rename, so a reader never sees half a file.
  /// The text grows by one grid per frame and is written as it stands (no copy per frame).
  void write_xdmf() const {
    fs::path tmp = xdmf_path;
    tmp += ".tmp";
    CFile out(std::fopen(tmp.c_str(), "wb"));
    if (!out) {
      throw ResultFileError(tmp.string() + ": cannot create the XDMF file: " + std::strerror(errno));
    }
    bool written =
        std::fwrite(xdmf_text.data(), 1, xdmf_text.size(), out.get()) == xdmf_text.size() &&
        std::fwrite(xdmf_footer.data(), 1, xdmf_footer.size(), out.get()) == xdmf_footer.size();
    int err = written ? 0 : errno;
    if (std::fclose(out.release()) != 0 && written) {
      written = false;
      err = errno;
    }
    std::error_code ec;
    if (!written) {
      fs::remove(tmp, ec);  // the previous run.xdmf stays
      throw ResultFileError(tmp.string() + ": cannot write the XDMF file: " + std::strerror(err));
    }
    fs::rename(tmp, xdmf_path, ec);
    if (ec) throw ResultFileError(xdmf_path.string() + ": cannot replace: " + ec.message());
  }

  void require_open() const {
    if (closed) throw ResultFileError(file + ": the result file is closed");
  }

  // --- room on the disk ------------------------------------------------------------------
  // A full disk inside an HDF5 flush leaves the file's metadata half updated: the frames
  // already written become unreadable. So the room a frame needs is claimed first
  // (posix_fallocate past the end HDF5 knows), and a disk that cannot give it stops the
  // write before HDF5 touches the file. After each flush the file is cut back to HDF5's end
  // plus `close_reserve()`, allocated room that the monitor rows appended until the next
  // flush and the final flush at close write into.

  /// The run.h5 descriptor and the end of the file as HDF5 knows it (its allocated end or
  /// the end of its writes); false where the driver gives neither.
  bool file_end(int& fd, hsize_t& end) const {
    void* handle = nullptr;
    if (!h5file || H5Fget_vfd_handle(h5file.get(), H5P_DEFAULT, &handle) < 0 || handle == nullptr ||
        H5Fget_filesize(h5file.get(), &end) < 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    fd = *static_cast<int*>(handle);
    return true;
  }

  [[nodiscard]] hsize_t close_reserve() const { return hsize_t{65536} * (1 + monitors.size()); }

  /// Claim `bytes` (plus the close reserve) past HDF5's end of run.h5; throws
  /// ResultFileError naming `what` and the system's reason when the disk refuses.
  void claim_room(hsize_t bytes, const std::string& what) {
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

  /// Cut run.h5 back to HDF5's end plus `keep` bytes of the room claimed.
  void trim_room(hsize_t keep = 0) const {
    int fd = -1;
    hsize_t end = 0;
    if (!file_end(fd, end)) return;
    struct stat st {};
    if (::fstat(fd, &st) == 0 && static_cast<hsize_t>(st.st_size) > end + keep) {
      (void)::ftruncate(fd, static_cast<off_t>(end + keep));
    }
  }

  Monitor& monitor(const std::string& name) {
    for (Monitor& m : monitors) {
      if (m.name == name) return m;
    }
    throw ResultFileError(file + ": no monitor /monitors/" + name + " (add_monitor first)");
  }

  /// Close everything; the first failure is reported after all handles were released.
  void close_all() {
    if (closed) return;
    closed = true;
    std::string failure;
    for (Monitor& m : monitors) {
      if (m.csv && std::fflush(m.csv.get()) != 0 && failure.empty()) {
        failure = m.csv_path.string() + ": cannot write";
      }
      m.csv.reset();
      m.dataset.reset();
    }
    if (h5file && H5Fflush(h5file.get(), H5F_SCOPE_GLOBAL) < 0 && failure.empty()) {
      failure = h5::error(file, "cannot flush").what();
    }
    if (failure.empty()) trim_room();
    frames_group.reset();
    monitors_group.reset();
    gcpl.reset();
    dcpl.reset();
    if (!h5file.reset() && failure.empty()) failure = h5::error(file, "cannot close").what();
    if (!failure.empty()) throw ResultFileError(failure);
  }
};

ResultWriter::ResultWriter(const fs::path& dir, const RunMeta& meta, const Particles& particles,
                           const GroupTable& groups, const ResumePoint* resume)
    : impl_(std::make_unique<Impl>()) {
  h5::silence_errors();
  Impl& s = *impl_;
  s.dir = dir;
  s.h5_path = dir / (resume != nullptr ? "run.h5.resume" : "run.h5");
  s.xdmf_path = dir / "run.xdmf";
  s.file = s.h5_path.string();
  s.n = particles.n;

  const fs::path monitor_dir = dir / "monitors";
  std::error_code ec;
  fs::create_directories(monitor_dir, ec);
  if (ec)
    throw ResultFileError(monitor_dir.string() + ": cannot create directory: " + ec.message());
  refuse_if_in_use(dir / "run.h5", (dir / "run.h5").string());
  if (resume != nullptr) {
    s.final_h5 = dir / "run.h5";
    s.resume = std::make_unique<h5::ResumeSource>(s.final_h5);
    s.resume_rows = resume->monitor_rows;
    const std::int64_t held = s.resume->frames();
    if (held < resume->frames) {
      throw ResultFileError(s.resume->file() + ": holds " + std::to_string(held) +
                            " frames, the checkpoint counts " + std::to_string(resume->frames) +
                            " (the result file is older than the checkpoint)");
    }
  }
  h5::Handle fcpl = h5::plist(h5::check(H5Pcreate(H5P_FILE_CREATE), s.file, "cannot create"));
  h5::check(H5Pset_obj_track_times(fcpl.get(), 0), s.file, "cannot create");
  h5::Handle fapl = h5::plist(h5::check(H5Pcreate(H5P_FILE_ACCESS), s.file, "cannot create"));
  h5::check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST), s.file,
            "cannot create");
  s.h5file = h5::file(h5::check(H5Fcreate(s.file.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()),
                                s.file, "cannot create"));
  // The previous run's monitor tables go with its run.h5 (only now that it is replaced: a
  // live run's directory was refused above and keeps its tables). A resumed run replaces
  // them at finish_resume.
  for (fs::directory_iterator it(monitor_dir, ec), end; !resume && !ec && it != end;
       it.increment(ec)) {
    std::error_code ignored;
    if (it->is_regular_file(ignored) && it->path().extension() == ".csv") {
      fs::remove(it->path(), ignored);
    }
  }

  s.gcpl = h5::plist(h5::check(H5Pcreate(H5P_GROUP_CREATE), s.file, "cannot create"));
  h5::check(H5Pset_obj_track_times(s.gcpl.get(), 0), s.file, "cannot create");
  h5::check(H5Pset_link_creation_order(s.gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
            s.file, "cannot create");
  s.dcpl = h5::plist(h5::check(H5Pcreate(H5P_DATASET_CREATE), s.file, "cannot create"));
  h5::check(H5Pset_obj_track_times(s.dcpl.get(), 0), s.file, "cannot create");

  s.write_meta(meta);
  s.write_particles(particles, groups);
  {
    // /frames keeps its links in dense storage from the start: the switch from compact
    // storage (at the ninth frame) would free and reallocate file space between two flushes.
    h5::Handle frames_gcpl = h5::plist(h5::check(H5Pcopy(s.gcpl.get()), s.file, "cannot create"));
    h5::check(H5Pset_link_phase_change(frames_gcpl.get(), 0, 0), s.file, "cannot create");
    s.frames_group = h5::group(
        h5::check(H5Gcreate2(s.h5file.get(), "frames", H5P_DEFAULT, frames_gcpl.get(), H5P_DEFAULT),
                  s.file, "cannot create group /frames"));
  }
  s.monitors_group = s.make_group(s.h5file.get(), "/monitors", "monitors");
  h5::check(H5Fflush(s.h5file.get(), H5F_SCOPE_GLOBAL), s.file, "cannot flush");
  s.xdmf_text = Impl::xdmf_header;
  if (!resume) {
    s.write_xdmf();
    return;
  }
  // The frames the checkpoint counts, exactly as stored (run.xdmf follows at finish_resume).
  try {
    copy_frames(resume->frames);
  } catch (...) {
    close();  // drops run.h5.resume
    throw;
  }
}

void ResultWriter::copy_frames(std::int64_t frames) {
  Impl& s = *impl_;
  for (std::int64_t k = 0; k < frames; ++k) {
    const h5::StoredFrame f = s.resume->frame(k, s.n);
    std::vector<std::vector<double>> cols;
    std::vector<FrameColumns> fields;
    for (std::size_t d = 0; d < f.names.size(); ++d) {
      const std::size_t c = f.columns[d];
      FrameColumns fc{f.names[d], {}};
      for (std::size_t j = 0; j < c; ++j) {
        std::vector<double>& col = cols.emplace_back(s.n);
        for (std::size_t i = 0; i < s.n; ++i) col[i] = f.data[d][i * c + j];
      }
      fields.push_back(std::move(fc));
    }
    std::size_t at = 0;
    for (std::size_t d = 0; d < fields.size(); ++d) {
      for (std::size_t j = 0; j < f.columns[d]; ++j) {
        fields[d].columns.emplace_back(cols[at].data(), cols[at].size());
        ++at;
      }
    }
    append_frame(f.step, f.time, fields, f.scalars, /*publish=*/false);
  }
}

void ResultWriter::finish_resume() {
  h5::silence_errors();
  Impl& s = *impl_;
  s.require_open();
  if (!s.resume) return;
  for (const auto& [name, rows] : s.resume_rows) {
    bool declared = false;
    for (const auto& m : s.monitors) declared = declared || m.name == name;
    if (!declared) {
      throw ResultFileError(s.file + ": the checkpoint counts rows of monitor " + name +
                            ", which this run does not declare");
    }
  }
  s.resume.reset();
  h5::check(H5Fflush(s.h5file.get(), H5F_SCOPE_GLOBAL), s.file, "cannot flush");
  std::error_code ec;
  for (Impl::Monitor& m : s.monitors) {
    if (std::fflush(m.csv.get()) != 0) throw ResultFileError(m.csv_path.string() + ": cannot write");
    fs::rename(m.csv_path, m.final_csv, ec);
    if (ec) throw ResultFileError(m.final_csv.string() + ": cannot replace: " + ec.message());
    m.csv_path = m.final_csv;
  }
  fs::rename(s.h5_path, s.final_h5, ec);
  if (ec) throw ResultFileError(s.final_h5.string() + ": cannot replace: " + ec.message());
  s.h5_path = s.final_h5;
  s.file = s.h5_path.string();
  s.write_xdmf();
}

void ResultWriter::flush() {
  h5::silence_errors();
  Impl& s = *impl_;
  s.require_open();
  h5::check(H5Fflush(s.h5file.get(), H5F_SCOPE_GLOBAL), s.file, "cannot flush");
}

std::int64_t ResultWriter::monitor_rows(const std::string& name) const {
  return static_cast<std::int64_t>(impl_->monitor(name).rows);
}

ResultWriter::~ResultWriter() {
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor reports nothing
  }
}

void ResultWriter::write_frame(std::int64_t step, double time, std::span<const FrameColumns> fields,
                               std::span<const FrameScalar> scalars) {
  append_frame(step, time, fields, scalars, /*publish=*/true);
}

void ResultWriter::append_frame(std::int64_t step, double time,
                                std::span<const FrameColumns> fields,
                                std::span<const FrameScalar> scalars, bool publish) {
  h5::silence_errors();
  Impl& s = *impl_;
  s.require_open();
  const std::string name = frame_name(s.frame_count);
  const std::string base = "/frames/" + name;

  // Check everything before anything is written, so a bad call leaves the file as it was.
  std::vector<FieldShape> shapes;
  for (const FrameColumns& f : fields) {
    const std::string path = base + "/" + f.name;
    if (!valid_name(f.name)) {
      throw ResultFileError(s.file + ": cannot create dataset " + path +
                            ": a field name uses letters, digits, '_', '-', '.'");
    }
    for (const FieldShape& seen : shapes) {
      if (seen.name == f.name) throw ResultFileError(s.file + ": field " + path + " given twice");
    }
    if (f.columns.empty()) throw ResultFileError(s.file + ": field " + path + " has no columns");
    for (std::size_t c = 0; c < f.columns.size(); ++c) {
      if (f.columns[c].size() != s.n) {
        throw ResultFileError(s.file + ": field " + path + ": column " + std::to_string(c) +
                              " has " + std::to_string(f.columns[c].size()) + " values, n is " +
                              std::to_string(s.n));
      }
    }
    shapes.push_back({f.name, f.columns.size()});
  }
  for (std::size_t a = 0; a < scalars.size(); ++a) {
    const std::string& scalar = scalars[a].name;
    const std::string attr = base + "@" + scalar;
    if (!valid_name(scalar)) {
      throw ResultFileError(s.file + ": cannot write attribute " + attr +
                            ": a frame scalar name uses letters, digits, '_', '-', '.'");
    }
    if (scalar == "step" || scalar == "time") {
      throw ResultFileError(s.file + ": cannot write attribute " + attr +
                            ": the name is the frame's own attribute");
    }
    for (std::size_t b = 0; b < a; ++b) {
      if (scalars[b].name == scalar) {
        throw ResultFileError(s.file + ": frame scalar " + attr + " given twice");
      }
    }
  }

  if (publish) {
    hsize_t bytes = 65536;
    for (const FieldShape& f : shapes) bytes += 8 * s.n * f.columns + 4096;
    s.claim_room(bytes, base);
  }
  try {
    h5::Handle g = s.make_group(s.frames_group.get(), base, name);
    s.number_attr(g.get(), base, "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &step);
    s.number_attr(g.get(), base, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &time);
    for (const FrameScalar& scalar : scalars) {
      s.number_attr(g.get(), base, scalar.name.c_str(), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                    &scalar.value);
    }
    for (const FrameColumns& f : fields) {
      const std::size_t c = f.columns.size();
      const double* data = f.columns[0].data();
      if (c > 1) {
        s.scratch.resize(s.n * c);
        for (std::size_t j = 0; j < c; ++j) {
          const double* col = f.columns[j].data();
          for (std::size_t i = 0; i < s.n; ++i) s.scratch[i * c + j] = col[i];
        }
        data = s.scratch.data();
      }
      s.write_dataset(g.get(), base + "/" + f.name, f.name, c, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                      data);
    }
  } catch (...) {
    // Drop the half-written frame so that the next try reuses its name.
    H5Ldelete(s.frames_group.get(), name.c_str(), H5P_DEFAULT);
    H5Eclear2(H5E_DEFAULT);
    throw;
  }
  if (publish) {
    h5::check(H5Fflush(s.h5file.get(), H5F_SCOPE_GLOBAL), s.file, "cannot flush after " + base);
    s.trim_room(s.close_reserve());
  }
  ++s.frame_count;
  s.xdmf_text += s.xdmf_grid(name, time, shapes);
  if (publish) s.write_xdmf();
}

void ResultWriter::write_links(const LinkTable& links) {
  h5::silence_errors();
  Impl& s = *impl_;
  s.require_open();
  const std::size_t pairs = links.i.size();
  auto require = [&](std::size_t size, const char* array) {
    if (size != pairs) {
      throw ResultFileError(s.file + ": cannot write /links: LinkTable::" + array + " has " +
                            std::to_string(size) + " values, LinkTable::i has " +
                            std::to_string(pairs));
    }
  };
  require(links.j.size(), "j");
  require(links.broken_step.size(), "broken_step");
  require(links.mode.size(), "mode");
  if (links.segments.size() % 4 != 0) {
    throw ResultFileError(s.file + ": cannot write /links/segments: LinkTable::segments has " +
                          std::to_string(links.segments.size()) +
                          " values, not 4 (x0, y0, x1, y1) per segment");
  }

  // The new table goes to a staging group that replaces /links once it is complete: a call
  // that throws leaves the previous /links (or none) as it was and no staging group behind,
  // and the file's last flush holds either the old or the new table, whole.
  const hid_t root = s.h5file.get();
  constexpr const char* staging = "links.new";
  try {
    h5::Handle g = h5::group(
        h5::check(H5Gcreate2(root, staging, H5P_DEFAULT, s.gcpl.get(), H5P_DEFAULT), s.file,
                  "cannot create group /links"));
    const hid_t id = g.get();
    s.write_array(id, "/links/i", "i", pairs, 0, H5T_STD_U32LE, H5T_NATIVE_UINT32,
                  links.i.data());
    s.write_array(id, "/links/j", "j", pairs, 0, H5T_STD_U32LE, H5T_NATIVE_UINT32,
                  links.j.data());
    s.write_array(id, "/links/broken_step", "broken_step", pairs, 0, H5T_STD_I32LE,
                  H5T_NATIVE_INT32, links.broken_step.data());
    {
      h5::Handle d = s.write_array(id, "/links/mode", "mode", pairs, 0, H5T_STD_U8LE,
                                   H5T_NATIVE_UINT8, links.mode.data());
      const std::vector<std::string> names(kLinkFailureModeNames.begin(),
                                           kLinkFailureModeNames.end());
      s.string_attr(d.get(), "/links/mode", "mode_names", join(names, '\n'));
    }
    {
      h5::Handle d = s.write_array(id, "/links/segments", "segments", links.segments.size() / 4,
                                   4, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, links.segments.data());
      s.string_attr(d.get(), "/links/segments", "components", "x0,y0,x1,y1");
      s.string_attr(d.get(), "/links/segments", "units", "m");
    }
    s.write_array(id, "/links/orientation", "orientation", links.orientation.size(), 0,
                  H5T_STD_I64LE, H5T_NATIVE_INT64, links.orientation.data());
    s.number_attr(id, "/links", "face_length", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                  &links.face_length);
    s.number_attr(id, "/links", "crack_length", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                  &links.crack_length);
    s.number_attr(id, "/links", "tension", H5T_STD_I64LE, H5T_NATIVE_INT64, &links.tension);
    s.number_attr(id, "/links", "shear", H5T_STD_I64LE, H5T_NATIVE_INT64, &links.shear);
  } catch (...) {
    H5Ldelete(root, staging, H5P_DEFAULT);
    H5Eclear2(H5E_DEFAULT);
    throw;
  }
  const std::string what = "cannot replace group /links";
  if (h5::check(H5Lexists(root, "links", H5P_DEFAULT), s.file, what) > 0) {
    h5::check(H5Ldelete(root, "links", H5P_DEFAULT), s.file, what);
  }
  h5::check(H5Lmove(root, staging, root, "links", H5P_DEFAULT, H5P_DEFAULT), s.file, what);
  h5::check(H5Fflush(root, H5F_SCOPE_GLOBAL), s.file, "cannot flush after /links");
}

void ResultWriter::add_monitor(const std::string& name, const std::vector<std::string>& columns) {
  h5::silence_errors();
  Impl& s = *impl_;
  s.require_open();
  const std::string path = "/monitors/" + name;
  if (!valid_name(name)) {
    throw ResultFileError(s.file + ": cannot create dataset " + path +
                          ": a monitor name uses letters, digits, '_', '-', '.'");
  }
  for (const auto& m : s.monitors) {
    if (m.name == name) throw ResultFileError(s.file + ": monitor " + path + " declared twice");
  }
  std::vector<std::string> all{"time", "step"};
  for (const std::string& c : columns) {
    if (c.empty() || c.find_first_of(",\n\r\"") != std::string::npos) {
      throw ResultFileError(s.file + ": monitor " + path + ": column name '" + c +
                            "' is empty or holds a comma, quote or line break");
    }
    all.push_back(c);
  }

  Impl::Monitor m;
  m.name = name;
  m.columns = all.size();
  const std::string what = "cannot create dataset " + path;
  const std::array<hsize_t, 2> dims{0, m.columns};
  const std::array<hsize_t, 2> max{H5S_UNLIMITED, m.columns};
  // About 32 KiB a chunk: few chunks for long tables, little waste for short ones.
  const std::array<hsize_t, 2> chunk{std::max<hsize_t>(16, 4096 / m.columns), m.columns};
  h5::Handle sp = h5::space(h5::check(H5Screate_simple(2, dims.data(), max.data()), s.file, what));
  h5::Handle dcpl = h5::plist(h5::check(H5Pcreate(H5P_DATASET_CREATE), s.file, what));
  h5::check(H5Pset_chunk(dcpl.get(), 2, chunk.data()), s.file, what);
  h5::check(H5Pset_obj_track_times(dcpl.get(), 0), s.file, what);
  m.dataset = h5::dataset(h5::check(H5Dcreate2(s.monitors_group.get(), name.c_str(), H5T_IEEE_F64LE,
                                               sp.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                                    s.file, what));
  const std::string header = join(all, ',');
  s.string_attr(m.dataset.get(), path, "columns", header);

  m.csv_path = s.dir / "monitors" / (name + ".csv");
  m.final_csv = m.csv_path;
  if (s.resume) m.csv_path += ".resume";
  m.csv.reset(std::fopen(m.csv_path.c_str(), "w"));
  if (!m.csv) throw ResultFileError(m.csv_path.string() + ": cannot create");
  if (std::fputs((header + "\n").c_str(), m.csv.get()) < 0 || std::fflush(m.csv.get()) != 0) {
    throw ResultFileError(m.csv_path.string() + ": cannot write");
  }
  const std::size_t width = m.columns;
  s.monitors.push_back(std::move(m));
  if (!s.resume) return;
  // Resuming: the rows the checkpoint counts, as stored (CSV text from the same numbers).
  std::int64_t keep = -1;
  for (const auto& [monitor, rows] : s.resume_rows) {
    if (monitor == name) keep = rows;
  }
  if (keep < 0) {
    throw ResultFileError(s.file + ": monitor " + path + " is not in the checkpoint");
  }
  const std::vector<double> rows = s.resume->monitor_rows(name, keep, width, header);
  for (std::int64_t r = 0; r < keep; ++r) {
    const double* row = rows.data() + static_cast<std::size_t>(r) * width;
    append_monitor(name, row[0], static_cast<std::int64_t>(row[1]), {row + 2, width - 2});
  }
}

void ResultWriter::append_monitor(const std::string& name, double time, std::int64_t step,
                                  std::span<const double> values) {
  h5::silence_errors();
  Impl& s = *impl_;
  s.require_open();
  Impl::Monitor& m = s.monitor(name);
  const std::string path = "/monitors/" + name;
  if (values.size() + 2 != m.columns) {
    throw ResultFileError(s.file + ": monitor " + path + " has " + std::to_string(m.columns - 2) +
                          " quantities, a row gave " + std::to_string(values.size()));
  }
  std::vector<double> row;
  row.reserve(m.columns);
  row.push_back(time);
  row.push_back(static_cast<double>(step));
  row.insert(row.end(), values.begin(), values.end());

  const std::string what = "cannot append to dataset " + path;
  const std::array<hsize_t, 2> extent{m.rows + 1, m.columns};
  h5::check(H5Dset_extent(m.dataset.get(), extent.data()), s.file, what);
  h5::Handle fspace = h5::space(h5::check(H5Dget_space(m.dataset.get()), s.file, what));
  const std::array<hsize_t, 2> start{m.rows, 0};
  const std::array<hsize_t, 2> count{1, m.columns};
  h5::check(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                                nullptr),
            s.file, what);
  h5::Handle mspace =
      h5::space(h5::check(H5Screate_simple(2, count.data(), nullptr), s.file, what));
  h5::check(H5Dwrite(m.dataset.get(), H5T_NATIVE_DOUBLE, mspace.get(), fspace.get(), H5P_DEFAULT,
                     row.data()),
            s.file, what);
  ++m.rows;

  s.line.clear();
  s.line += number(time);
  s.line += ',';
  s.line += std::to_string(step);
  for (const double v : values) {
    s.line += ',';
    s.line += number(v);
  }
  s.line += '\n';
  if (std::fputs(s.line.c_str(), m.csv.get()) < 0 || std::fflush(m.csv.get()) != 0) {
    throw ResultFileError(m.csv_path.string() + ": cannot write");
  }
}

std::int64_t ResultWriter::frames() const { return impl_->frame_count; }

void ResultWriter::close() {
  if (!impl_) return;
  h5::silence_errors();
  Impl& s = *impl_;
  if (s.resume && !s.closed) {
    // A resume that never finished: its staged files go, the old ones stay as they were.
    s.resume.reset();
    std::vector<fs::path> staged{s.h5_path};
    for (const Impl::Monitor& m : s.monitors) staged.push_back(m.csv_path);
    try {
      s.close_all();
    } catch (const ResultFileError&) {  // NOLINT(bugprone-empty-catch): the files are dropped
    }
    for (const fs::path& p : staged) {
      std::error_code ignored;
      fs::remove(p, ignored);
    }
    return;
  }
  s.close_all();
}

}  // namespace htmsph
