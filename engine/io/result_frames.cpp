// ResultWriter's frames (/frames/<k>: step, time and scalars as attributes, one dataset a
// field; flushed, then named in run.xdmf), the resumed run's copies of stored frames, and
// /links, written whole under /links.new and swapped in (docs/ARCHITECTURE.md, "Writing the
// result file").
#include "engine/io/result_writer_impl.hpp"
#include "kernels/link_failure.hpp"

namespace htmsph {

using result_names::valid_name;

std::vector<FieldShape> ResultWriter::Impl::check_frame(
    const std::string& base, std::span<const FrameColumns> fields,
    std::span<const FrameScalar> scalars) const {
  std::vector<FieldShape> shapes;
  for (const FrameColumns& f : fields) {
    const std::string path = base + "/" + f.name;
    if (!valid_name(f.name)) {
      throw ResultFileError(file + ": cannot create dataset " + path +
                            ": a field name uses letters, digits, '_', '-', '.'");
    }
    for (const FieldShape& seen : shapes) {
      if (seen.name == f.name) throw ResultFileError(file + ": field " + path + " given twice");
    }
    if (f.columns.empty()) throw ResultFileError(file + ": field " + path + " has no columns");
    for (std::size_t c = 0; c < f.columns.size(); ++c) {
      if (f.columns[c].size() != n) {
        throw ResultFileError(file + ": field " + path + ": column " + std::to_string(c) + " has " +
                              std::to_string(f.columns[c].size()) + " values, n is " +
                              std::to_string(n));
      }
    }
    shapes.push_back({f.name, f.columns.size()});
  }
  for (std::size_t a = 0; a < scalars.size(); ++a) {
    const std::string& scalar = scalars[a].name;
    const std::string attr = base + "@" + scalar;
    if (!valid_name(scalar)) {
      throw ResultFileError(file + ": cannot write attribute " + attr +
                            ": a frame scalar name uses letters, digits, '_', '-', '.'");
    }
    if (scalar == "step" || scalar == "time") {
      throw ResultFileError(file + ": cannot write attribute " + attr +
                            ": the name is the frame's own attribute");
    }
    for (std::size_t b = 0; b < a; ++b) {
      if (scalars[b].name == scalar) {
        throw ResultFileError(file + ": frame scalar " + attr + " given twice");
      }
    }
  }
  return shapes;
}

void ResultWriter::Impl::write_frame_group(const std::string& name, std::int64_t step, double time,
                                           std::span<const FrameColumns> fields,
                                           std::span<const FrameScalar> scalars) {
  const std::string base = "/frames/" + name;
  try {
    h5::Handle g = make_group(frames_group.get(), base, name);
    number_attr(g.get(), base, "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &step);
    number_attr(g.get(), base, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &time);
    for (const FrameScalar& scalar : scalars) {
      number_attr(g.get(), base, scalar.name.c_str(), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                  &scalar.value);
    }
    for (const FrameColumns& f : fields) {
      const std::size_t c = f.columns.size();
      const double* data = f.columns[0].data();
      if (c > 1) {
        scratch.resize(n * c);
        for (std::size_t j = 0; j < c; ++j) {
          const double* col = f.columns[j].data();
          for (std::size_t i = 0; i < n; ++i) scratch[i * c + j] = col[i];
        }
        data = scratch.data();
      }
      write_dataset(g.get(), base + "/" + f.name, f.name, c, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                    data);
    }
    write_frame_views(name, fields);
  } catch (...) {
    // Drop the half-written frame so that the next try reuses its name.
    H5Ldelete(frames_group.get(), name.c_str(), H5P_DEFAULT);
    H5Ldelete(views_group.get(), name.c_str(), H5P_DEFAULT);
    H5Eclear2(H5E_DEFAULT);
    throw;
  }
}

void ResultWriter::Impl::write_frame_views(const std::string& name,
                                           std::span<const FrameColumns> fields) {
  const std::string base = "/views/" + name;
  h5::Handle g = make_group(views_group.get(), base, name);
  for (const FrameColumns& f : fields) {
    const std::size_t c = f.columns.size();
    if (c == 1 || f.name == "x") continue;  // x is the XDMF geometry itself
    const std::string source = "/frames/" + name + "/" + f.name;
    const std::vector<std::string> parts = result_names::component_names(f.name, c);
    std::vector<std::size_t> all;
    for (std::size_t j = 0; j < c; ++j) {
      const std::string view = f.name + "_" + parts[j];
      const std::array<std::size_t, 1> column{j};
      write_view(g.get(), base + "/" + view, view, source, c, column, false);
      all.push_back(j);
    }
    if (c == 2) write_view(g.get(), base + "/" + f.name, f.name, source, c, all, true);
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
  const std::string name = result_names::frame_name(s.frame_count);
  const std::string base = "/frames/" + name;
  const std::vector<FieldShape> shapes = s.check_frame(base, fields, scalars);
  if (publish) {
    hsize_t bytes = 65536;
    for (const FieldShape& f : shapes) bytes += 8 * s.n * f.columns + 4096;
    s.claim_room(bytes, base);
  }
  s.write_frame_group(name, step, time, fields, scalars);
  if (publish) {
    h5::check(H5Fflush(s.h5file.get(), H5F_SCOPE_GLOBAL), s.file, "cannot flush after " + base);
    s.trim_room(s.close_reserve());
  }
  ++s.frame_count;
  s.xdmf_text += s.xdmf_grid(name, time, shapes);
  if (publish) s.write_xdmf();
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

void ResultWriter::mark_finished(std::int64_t step) {
  h5::silence_errors();
  Impl& s = *impl_;
  s.require_open();
  h5::Handle meta = h5::group(H5Gopen2(s.h5file.get(), "meta", H5P_DEFAULT));
  if (!meta) throw h5::error(s.file, "cannot open /meta to mark the run finished");
  s.number_attr(meta.get(), "/meta", "finished_step", H5T_STD_I64LE, H5T_NATIVE_INT64, &step);
  flush();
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
    h5::Handle g =
        h5::group(h5::check(H5Gcreate2(root, staging, H5P_DEFAULT, s.gcpl.get(), H5P_DEFAULT),
                            s.file, "cannot create group /links"));
    const hid_t id = g.get();
    s.write_array(id, "/links/i", "i", pairs, 0, H5T_STD_U32LE, H5T_NATIVE_UINT32, links.i.data());
    s.write_array(id, "/links/j", "j", pairs, 0, H5T_STD_U32LE, H5T_NATIVE_UINT32, links.j.data());
    s.write_array(id, "/links/broken_step", "broken_step", pairs, 0, H5T_STD_I32LE,
                  H5T_NATIVE_INT32, links.broken_step.data());
    {
      h5::Handle d = s.write_array(id, "/links/mode", "mode", pairs, 0, H5T_STD_U8LE,
                                   H5T_NATIVE_UINT8, links.mode.data());
      const std::vector<std::string> names(kLinkFailureModeNames.begin(),
                                           kLinkFailureModeNames.end());
      s.string_attr(d.get(), "/links/mode", "mode_names", result_names::join(names, '\n'));
    }
    {
      h5::Handle d = s.write_array(id, "/links/segments", "segments", links.segments.size() / 4, 4,
                                   H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, links.segments.data());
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

}  // namespace htmsph
