// ResultWriter's monitor tables: /monitors/<name> (chunked, one row appended per sample) and
// DIR/monitors/<name>.csv (each line flushed); a resumed run copies the rows its checkpoint
// counts into the new table and a *.csv.resume (docs/ARCHITECTURE.md, "Writing the result
// file").
#include <algorithm>
#include <array>

#include "engine/io/result_writer_impl.hpp"

namespace htmsph {

namespace {

/// "time", "step" and `columns`: each name of `columns` checked to be a CSV header cell.
std::vector<std::string> monitor_columns(const std::string& file, const std::string& path,
                                         const std::vector<std::string>& columns) {
  std::vector<std::string> all{"time", "step"};
  for (const std::string& c : columns) {
    if (c.empty() || c.find_first_of(",\n\r\"") != std::string::npos ||
        c.find(" [") != std::string::npos) {
      throw ResultFileError(file + ": monitor " + path + ": column name '" + c +
                            "' is empty or holds a comma, quote, line break or ' ['");
    }
    all.push_back(c);
  }
  return all;
}

/// "s", "" (the step) and `units`, checked: one a column, no comma, quote or bracket.
std::vector<std::string> monitor_units(const std::string& file, const std::string& path,
                                       const std::vector<std::string>& columns,
                                       const std::vector<std::string>& units) {
  if (!units.empty() && units.size() != columns.size()) {
    throw ResultFileError(file + ": monitor " + path + ": " + std::to_string(units.size()) +
                          " units for " + std::to_string(columns.size()) + " columns");
  }
  std::vector<std::string> all{"s", ""};
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const std::string u = units.empty() ? std::string() : units[c];
    if (u.find_first_of(",\n\r\"[]") != std::string::npos) {
      throw ResultFileError(file + ": monitor " + path + ": unit '" + u + "' of column '" +
                            columns[c] + "' holds a comma, quote, bracket or line break");
    }
    all.push_back(u);
  }
  return all;
}

}  // namespace

std::string monitor_header_cell(const std::string& column, const std::string& unit) {
  return unit.empty() ? column : column + " [" + unit + "]";
}

std::string monitor_column_of(const std::string& header_cell) {
  const std::size_t at = header_cell.rfind(" [");
  if (at == std::string::npos || header_cell.empty() || header_cell.back() != ']') {
    return header_cell;
  }
  return header_cell.substr(0, at);
}

h5::Handle ResultWriter::Impl::create_monitor_dataset(const std::string& name,
                                                      const std::string& path,
                                                      std::size_t columns) const {
  const std::string what = "cannot create dataset " + path;
  const std::array<hsize_t, 2> dims{0, columns};
  const std::array<hsize_t, 2> max{H5S_UNLIMITED, columns};
  // About 32 KiB a chunk: few chunks for long tables, little waste for short ones.
  const std::array<hsize_t, 2> chunk{std::max<hsize_t>(16, 4096 / columns), columns};
  h5::Handle sp = h5::space(h5::check(H5Screate_simple(2, dims.data(), max.data()), file, what));
  h5::Handle props = h5::plist(h5::check(H5Pcreate(H5P_DATASET_CREATE), file, what));
  h5::check(H5Pset_chunk(props.get(), 2, chunk.data()), file, what);
  h5::check(H5Pset_obj_track_times(props.get(), 0), file, what);
  return h5::dataset(h5::check(H5Dcreate2(monitors_group.get(), name.c_str(), H5T_IEEE_F64LE,
                                          sp.get(), H5P_DEFAULT, props.get(), H5P_DEFAULT),
                               file, what));
}

void ResultWriter::Impl::open_monitor_csv(Monitor& m, const std::string& header) const {
  m.csv_path = dir / "monitors" / (m.name + ".csv");
  m.final_csv = m.csv_path;
  if (resume) m.csv_path += ".resume";
  m.csv.reset(std::fopen(m.csv_path.c_str(), "w"));
  if (!m.csv) throw ResultFileError(m.csv_path.string() + ": cannot create");
  if (std::fputs((header + "\n").c_str(), m.csv.get()) < 0 || std::fflush(m.csv.get()) != 0) {
    throw ResultFileError(m.csv_path.string() + ": cannot write");
  }
}

ResultWriter::Impl::Monitor& ResultWriter::Impl::monitor(const std::string& name) {
  for (Monitor& m : monitors) {
    if (m.name == name) return m;
  }
  throw ResultFileError(file + ": no monitor /monitors/" + name + " (add_monitor first)");
}

void ResultWriter::add_monitor(const std::string& name, const std::vector<std::string>& columns,
                               const std::vector<std::string>& units) {
  h5::silence_errors();
  Impl& s = *impl_;
  s.require_open();
  const std::string path = "/monitors/" + name;
  if (!result_names::valid_name(name)) {
    throw ResultFileError(s.file + ": cannot create dataset " + path +
                          ": a monitor name uses letters, digits, '_', '-', '.'");
  }
  for (const auto& m : s.monitors) {
    if (m.name == name) throw ResultFileError(s.file + ": monitor " + path + " declared twice");
  }
  const std::vector<std::string> all = monitor_columns(s.file, path, columns);
  const std::vector<std::string> all_units = monitor_units(s.file, path, columns, units);

  Impl::Monitor m;
  m.name = name;
  m.columns = all.size();
  m.dataset = s.create_monitor_dataset(name, path, m.columns);
  const std::string header = result_names::join(all, ',');
  s.string_attr(m.dataset.get(), path, "columns", header);
  s.string_attr(m.dataset.get(), path, "units", result_names::join(all_units, ','));
  std::vector<std::string> cells;
  for (std::size_t c = 0; c < all.size(); ++c) {
    cells.push_back(monitor_header_cell(all[c], all_units[c]));
  }
  s.open_monitor_csv(m, result_names::join(cells, ','));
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

void ResultWriter::Impl::append_h5_row(Monitor& m, const std::string& path,
                                       const std::vector<double>& row) const {
  const std::string what = "cannot append to dataset " + path;
  const std::array<hsize_t, 2> extent{m.rows + 1, m.columns};
  h5::check(H5Dset_extent(m.dataset.get(), extent.data()), file, what);
  h5::Handle fspace = h5::space(h5::check(H5Dget_space(m.dataset.get()), file, what));
  const std::array<hsize_t, 2> start{m.rows, 0};
  const std::array<hsize_t, 2> count{1, m.columns};
  h5::check(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                                nullptr),
            file, what);
  h5::Handle mspace = h5::space(h5::check(H5Screate_simple(2, count.data(), nullptr), file, what));
  h5::check(H5Dwrite(m.dataset.get(), H5T_NATIVE_DOUBLE, mspace.get(), fspace.get(), H5P_DEFAULT,
                     row.data()),
            file, what);
  ++m.rows;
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
  s.append_h5_row(m, path, row);

  s.line.clear();
  s.line += result_names::number(time);
  s.line += ',';
  s.line += std::to_string(step);
  for (const double v : values) {
    s.line += ',';
    s.line += result_names::number(v);
  }
  s.line += '\n';
  if (std::fputs(s.line.c_str(), m.csv.get()) < 0 || std::fflush(m.csv.get()) != 0) {
    throw ResultFileError(m.csv_path.string() + ": cannot write");
  }
}

}  // namespace htmsph
