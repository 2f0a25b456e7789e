// ResultWriter: DIR/run.h5 (HDF5 C API), DIR/run.xdmf for ParaView, DIR/monitors/*.csv;
// this file opens, resumes and closes them (the parts: engine/io/result_writer_impl.hpp).
// The layout is the contract of README.md and docs/ARCHITECTURE.md ("Data"); why the file
// is written as it is (format bounds for bitwise identical files that a killed run leaves
// readable, what such a run keeps, the resumed run's copies, the XDMF grids) is in
// docs/ARCHITECTURE.md, "Writing the result file".
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>

#include "engine/io/result_writer_impl.hpp"

namespace htmsph {
namespace fs = std::filesystem;

namespace {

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

/// DIR/monitors/*.csv: the tables of the run whose run.h5 is being replaced.
void remove_monitor_tables(const fs::path& monitor_dir) {
  std::error_code ec;
  for (fs::directory_iterator it(monitor_dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code ignored;
    if (it->is_regular_file(ignored) && it->path().extension() == ".csv") {
      fs::remove(it->path(), ignored);
    }
  }
}

}  // namespace

void ResultWriter::Impl::open_resume_source(const fs::path& old_h5, const ResumePoint& point) {
  final_h5 = old_h5;
  resume = std::make_unique<h5::ResumeSource>(final_h5);
  resume_rows = point.monitor_rows;
  const std::int64_t held = resume->frames();
  if (held < point.frames) {
    throw ResultFileError(resume->file() + ": holds " + std::to_string(held) +
                          " frames, the checkpoint counts " + std::to_string(point.frames) +
                          " (the result file is older than the checkpoint)");
  }
}

void ResultWriter::Impl::create_file() {
  h5::Handle fcpl = h5::plist(h5::check(H5Pcreate(H5P_FILE_CREATE), file, "cannot create"));
  h5::check(H5Pset_obj_track_times(fcpl.get(), 0), file, "cannot create");
  h5::Handle fapl = h5::plist(h5::check(H5Pcreate(H5P_FILE_ACCESS), file, "cannot create"));
  h5::check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST), file,
            "cannot create");
  h5file = h5::file(h5::check(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), file,
                              "cannot create"));
}

void ResultWriter::Impl::create_plists() {
  gcpl = h5::plist(h5::check(H5Pcreate(H5P_GROUP_CREATE), file, "cannot create"));
  h5::check(H5Pset_obj_track_times(gcpl.get(), 0), file, "cannot create");
  h5::check(H5Pset_link_creation_order(gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
            file, "cannot create");
  dcpl = h5::plist(h5::check(H5Pcreate(H5P_DATASET_CREATE), file, "cannot create"));
  h5::check(H5Pset_obj_track_times(dcpl.get(), 0), file, "cannot create");
}

void ResultWriter::Impl::create_top_groups() {
  // /frames keeps its links in dense storage from the start: the switch from compact
  // storage (at the ninth frame) would free and reallocate file space between two flushes.
  h5::Handle frames_gcpl = h5::plist(h5::check(H5Pcopy(gcpl.get()), file, "cannot create"));
  h5::check(H5Pset_link_phase_change(frames_gcpl.get(), 0, 0), file, "cannot create");
  frames_group = h5::group(
      h5::check(H5Gcreate2(h5file.get(), "frames", H5P_DEFAULT, frames_gcpl.get(), H5P_DEFAULT),
                file, "cannot create group /frames"));
  views_group = h5::group(
      h5::check(H5Gcreate2(h5file.get(), "views", H5P_DEFAULT, frames_gcpl.get(), H5P_DEFAULT),
                file, "cannot create group /views"));
  monitors_group = make_group(h5file.get(), "/monitors", "monitors");
}

void ResultWriter::Impl::close_all() {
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
  views_group.reset();
  monitors_group.reset();
  gcpl.reset();
  dcpl.reset();
  if (!h5file.reset() && failure.empty()) failure = h5::error(file, "cannot close").what();
  if (!failure.empty()) throw ResultFileError(failure);
}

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
  if (resume != nullptr) s.open_resume_source(dir / "run.h5", *resume);
  s.create_file();
  // The previous run's monitor tables go with its run.h5 (only now that it is replaced: a
  // live run's directory was refused above and keeps its tables). A resumed run replaces
  // them at finish_resume.
  if (!resume) remove_monitor_tables(monitor_dir);

  s.create_plists();
  s.write_meta(meta);
  s.write_particles(particles, groups);
  s.create_top_groups();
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
    if (std::fflush(m.csv.get()) != 0)
      throw ResultFileError(m.csv_path.string() + ": cannot write");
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
