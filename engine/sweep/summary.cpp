// Summary figures of finished cases (monitor CSVs, the last frame, /links) and the sweep's
// table as CSV and HDF5.
#include "engine/sweep/summary.hpp"

#include <hdf5.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <utility>

#include "engine/io/result_file.hpp"
#include "engine/quantities.hpp"
#include "engine/sweep/files.hpp"
#include "engine/text.hpp"
#include "engine/version.hpp"

namespace htmsph::sweep {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------- HDF5, the little needed

/// Owns one hid_t.
class Id {
 public:
  Id(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  ~Id() {
    if (id_ >= 0) closer_(id_);
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  [[nodiscard]] hid_t get() const { return id_; }
  [[nodiscard]] bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*closer_)(hid_t);
};

void quiet_hdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

/// Whether every component of an absolute path exists.
bool exists(hid_t file, const std::string& path) {
  std::size_t pos = 1;
  while (pos <= path.size()) {
    const std::size_t slash = path.find('/', pos);
    const std::string prefix = path.substr(0, slash);
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (slash == std::string::npos) break;
    pos = slash + 1;
  }
  return true;
}

/// A numeric dataset as doubles (row-major) and its shape; false when it cannot be read.
bool read_doubles(hid_t file, const std::string& path, std::vector<double>& values,
                  std::vector<hsize_t>& dims) {
  if (!exists(file, path)) return false;
  const Id d(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.ok()) return false;
  const Id space(H5Dget_space(d.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) return false;
  dims.assign(static_cast<std::size_t>(rank), 0);
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  hsize_t n = 1;
  for (hsize_t x : dims) n *= x;
  values.assign(n, 0.0);
  if (n == 0) return true;
  return H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0;
}

bool read_attribute(hid_t file, const std::string& object, const std::string& name, double& value) {
  if (!exists(file, object) || H5Aexists_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT) <= 0) {
    return false;
  }
  const Id a(H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  return a.ok() && H5Aread(a.get(), H5T_NATIVE_DOUBLE, &value) >= 0;
}

// ---------------------------------------------------------------- figures

double statistic(SummaryStat stat, const std::vector<double>& v) {
  if (v.empty()) return nan;
  switch (stat) {
    case SummaryStat::final_value: return v.back();
    case SummaryStat::initial: return v.front();
    case SummaryStat::max: return *std::max_element(v.begin(), v.end());
    case SummaryStat::min: return *std::min_element(v.begin(), v.end());
    case SummaryStat::mean: {
      double s = 0;
      for (double x : v) s += x;
      return s / static_cast<double>(v.size());
    }
    case SummaryStat::max_abs: {
      double m = 0;
      for (double x : v) m = std::max(m, std::abs(x));
      return m;
    }
  }
  return nan;
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out = split(line, ',');
  if (!out.empty() && !out.back().empty() && out.back().back() == '\r') out.back().pop_back();
  return out;
}

double monitor_figure(const Summary& s, const std::filesystem::path& dir, std::string& why) {
  const std::filesystem::path csv = dir / "monitors" / (s.monitor + ".csv");
  std::string text;
  if (!read_text(csv, text)) {
    why = "cannot read " + csv.string();
    return nan;
  }
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header = split_csv_line(line);
  for (std::string& cell : header) cell = monitor_column_of(cell);  // "u_y [m]" -> "u_y"
  // The columns read: s.column, or for "q[*]" every "q[k]" of a line, averaged per row.
  std::vector<std::size_t> cols;
  const bool mean = s.column.ends_with("[*]");
  const std::string prefix = s.column.substr(0, s.column.size() - 2);  // "q["
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (mean ? header[c].starts_with(prefix) && header[c] != s.column : header[c] == s.column) {
      cols.push_back(c);
    }
  }
  if (cols.empty()) {
    why = csv.string() + " has no column '" + s.column + "'";
    return nan;
  }
  std::vector<double> values;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto cells = split_csv_line(line);
    if (cols.back() >= cells.size()) continue;  // a row cut short by a kill: not a value
    double sum = 0;
    std::size_t finite = 0;
    bool whole = true;  // every cell a number (a row cut short by a kill is not)
    for (const std::size_t col : cols) {
      double v = 0;
      const std::string& c = cells[col];
      const auto [ptr, ec] = std::from_chars(c.data(), c.data() + c.size(), v);
      whole = whole && ec == std::errc{} && ptr == c.data() + c.size();
      if (!mean) {
        sum = v;  // one column: its value as it is, NaN included
        finite = 1;
      } else if (!std::isnan(v)) {  // a point in an opening is left out of the mean
        sum += v;
        ++finite;
      }
    }
    if (whole && finite > 0) values.push_back(sum / static_cast<double>(finite));
  }
  if (values.empty()) why = csv.string() + " has no rows";
  return statistic(s.stat, values);
}

double field_figure(const Summary& s, hid_t file, std::string& why) {
  const Id frames(H5Gopen2(file, "/frames", H5P_DEFAULT), H5Gclose);
  H5G_info_t info{};
  if (!frames.ok() || H5Gget_info(frames.get(), &info) < 0 || info.nlinks == 0) {
    why = "no frames";
    return nan;
  }
  char name[32];
  std::snprintf(name, sizeof name, "/frames/%06llu", static_cast<unsigned long long>(info.nlinks - 1));
  std::vector<double> data, active;
  std::vector<hsize_t> dims, adims;
  if (!read_doubles(file, std::string(name) + "/" + s.field, data, dims)) {
    why = std::string("no dataset ") + name + "/" + s.field;
    return nan;
  }
  const bool has_active = read_doubles(file, std::string(name) + "/active", active, adims);
  const std::size_t n = dims.empty() ? 0 : dims[0];
  const std::size_t c = dims.size() > 1 ? dims[1] : 1;
  std::vector<double> v;
  v.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (has_active && i < active.size() && active[i] == 0) continue;
    if (s.component >= 0 && static_cast<std::size_t>(s.component) < c) {
      v.push_back(data[i * c + static_cast<std::size_t>(s.component)]);
    } else if (c == 1) {
      v.push_back(data[i]);
    } else {
      double m = 0;
      for (std::size_t k = 0; k < c; ++k) m += data[i * c + k] * data[i * c + k];
      v.push_back(std::sqrt(m));
    }
  }
  return statistic(s.stat, v);
}

double links_figure(const Summary& s, hid_t file, std::string& why) {
  double tension = 0, shear = 0, crack = 0;
  std::vector<double> mode;
  std::vector<hsize_t> dims;
  if (!read_attribute(file, "/links", "tension", tension) || !read_attribute(file, "/links", "shear", shear) ||
      !read_attribute(file, "/links", "crack_length", crack) || !read_doubles(file, "/links/mode", mode, dims)) {
    why = "no /links crack summary";
    return nan;
  }
  switch (s.links) {
    case LinkFigure::broken: return tension + shear;
    case LinkFigure::tension: return tension;
    case LinkFigure::shear: return shear;
    case LinkFigure::crack_length: return crack;
    case LinkFigure::damage_ratio: {
      const auto excavated = static_cast<double>(std::count(mode.begin(), mode.end(), 3.0));
      const double rock = static_cast<double>(mode.size()) - excavated;
      return rock > 0 ? (tension + shear) / rock : 0.0;
    }
  }
  return nan;
}

// ---------------------------------------------------------------- the table

struct Column {
  std::string name;                 // dataset name: the axis key, summary name, ...
  std::string unit;                 // parameters with a unit
  std::string kind;                 // "case", "parameter", "summary"
  std::string source;               // summaries
  bool numeric = false;
  std::vector<double> numbers;
  std::vector<std::string> text;
};

std::string display_text(const std::string& toml) {
  if (toml.size() >= 2 && toml.front() == '"' && toml.back() == '"' &&
      toml.find_first_of("\\\"", 1) == toml.size() - 1) {
    return toml.substr(1, toml.size() - 2);
  }
  return toml;
}

/// The SI unit of a summary's figure: its monitor column's or field's ("" for a damage ratio,
/// a count or D).
std::string summary_units(const Summary& s) {
  switch (s.source) {
    case SummarySource::monitor:
      return quantity_units(s.column);
    case SummarySource::field:
      return frame_field_units(s.field);
    case SummarySource::links:
      return s.links == LinkFigure::crack_length ? "m" : "";
  }
  return "";
}

std::vector<Column> table_of(const SweepSpec& spec, const std::vector<Case>& cases,
                             const std::vector<CaseRecord>& records) {
  std::vector<Column> cols;
  Column id{"case", "", "case", "", false, {}, {}};
  Column status{"status", "", "case", "", false, {}, {}};
  for (std::size_t i = 0; i < cases.size(); ++i) {
    id.text.push_back(cases[i].id);
    status.text.push_back(records[i].status.empty() ? "pending" : records[i].status);
  }
  cols.push_back(std::move(id));
  cols.push_back(std::move(status));
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    const Axis& axis = spec.axes[a];
    Column c{axis.key, axis.unit, "parameter", "", true, {}, {}};
    for (const AxisValue& v : axis.values) c.numeric = c.numeric && v.number.has_value();
    for (const Case& k : cases) {
      const AxisValue& v = axis.values[k.value[a]];
      if (c.numeric) {
        c.numbers.push_back(*v.number);
      } else {
        c.text.push_back(display_text(v.toml));
      }
    }
    cols.push_back(std::move(c));
  }
  Column wall{"wall_s", "s", "case", "", true, {}, {}};
  for (const CaseRecord& r : records) wall.numbers.push_back(r.wall_s);
  cols.push_back(std::move(wall));
  for (std::size_t s = 0; s < spec.summaries.size(); ++s) {
    Column c{spec.summaries[s].name, summary_units(spec.summaries[s]), "summary",
             summary_source_text(spec.summaries[s]), true, {}, {}};
    for (const CaseRecord& r : records) c.numbers.push_back(s < r.figures.size() ? r.figures[s] : nan);
    cols.push_back(std::move(c));
  }
  Column error{"error", "", "case", "", false, {}, {}};
  for (const CaseRecord& r : records) error.text.push_back(r.error);
  cols.push_back(std::move(error));
  return cols;
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c == '\n' || c == '\r' ? ' ' : c;
  }
  return out + "\"";
}

std::string number_text(double v) {
  if (std::isnan(v)) return "";
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc{} ? std::string(buf, ptr) : std::to_string(v);
}

void write_string_attribute(hid_t object, const char* name, const std::string& value) {
  const Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  const Id space(H5Screate(H5S_SCALAR), H5Sclose);
  const Id a(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const char* p = value.c_str();
  if (!a.ok() || H5Awrite(a.get(), type.get(), &p) < 0) {
    throw SweepError(std::string("cannot write the attribute ") + name + " of sweep.h5", false);
  }
}

void write_int_attribute(hid_t object, const char* name, std::int64_t value) {
  const Id space(H5Screate(H5S_SCALAR), H5Sclose);
  const Id a(H5Acreate2(object, name, H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.ok() || H5Awrite(a.get(), H5T_NATIVE_INT64, &value) < 0) {
    throw SweepError(std::string("cannot write the attribute ") + name + " of sweep.h5", false);
  }
}

void write_h5(const std::filesystem::path& path, const SweepSpec& spec, const std::vector<Column>& cols,
              std::size_t cases, const SummaryMeta& meta) {
  quiet_hdf5();
  const Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST);
  const Id file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  if (!file.ok()) throw SweepError(path.string() + ": cannot create", false);
  {
    const Id m(H5Gcreate2(file.get(), "/meta", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    write_string_attribute(m.get(), "sweep_path", spec.file.string());
    write_string_attribute(m.get(), "sweep_text", spec.text);
    write_string_attribute(m.get(), "scene_path", spec.scene.string());
    write_string_attribute(m.get(), "title", spec.title);
    write_string_attribute(m.get(), "version", version());
    write_string_attribute(m.get(), "git_revision", git_revision());
    write_int_attribute(m.get(), "cases", static_cast<std::int64_t>(cases));
    write_int_attribute(m.get(), "jobs", meta.jobs);
    write_int_attribute(m.get(), "threads", meta.threads);
    write_int_attribute(m.get(), "ranks", meta.ranks);
    std::string names;
    for (const Column& c : cols) {
      if (!names.empty()) names += '\n';
      names += c.name;
    }
    write_string_attribute(m.get(), "columns", names);
  }
  const Id table(H5Gcreate2(file.get(), "/table", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  const hsize_t n = cases;
  const Id space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  for (const Column& c : cols) {
    herr_t rc = 0;
    if (c.numeric) {
      const Id d(H5Dcreate2(table.get(), c.name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                            H5P_DEFAULT, H5P_DEFAULT),
                 H5Dclose);
      rc = d.ok() ? (n ? H5Dwrite(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, c.numbers.data()) : 0) : -1;
      if (rc >= 0) {
        write_string_attribute(d.get(), "kind", c.kind);
        if (!c.unit.empty()) write_string_attribute(d.get(), "unit", c.unit);
        if (!c.source.empty()) write_string_attribute(d.get(), "source", c.source);
      }
    } else {
      const Id type(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(type.get(), H5T_VARIABLE);
      H5Tset_cset(type.get(), H5T_CSET_UTF8);
      const Id d(H5Dcreate2(table.get(), c.name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT,
                            H5P_DEFAULT),
                 H5Dclose);
      std::vector<const char*> p;
      for (const auto& s : c.text) p.push_back(s.c_str());
      rc = d.ok() ? (n ? H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()) : 0) : -1;
      if (rc >= 0) write_string_attribute(d.get(), "kind", c.kind);
    }
    if (rc < 0) throw SweepError(path.string() + ": cannot write /table/" + c.name, false);
  }
  if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) throw SweepError(path.string() + ": cannot flush", false);
}

}  // namespace

std::vector<double> case_figures(const std::vector<Summary>& summaries,
                                 const std::filesystem::path& run_dir, std::string& problems) {
  std::vector<double> out(summaries.size(), nan);
  bool needs_h5 = false;
  for (const Summary& s : summaries) needs_h5 = needs_h5 || s.source != SummarySource::monitor;
  quiet_hdf5();
  const std::filesystem::path h5 = run_dir / "run.h5";
  const Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_file_locking(fapl.get(), 0, 1);
  const Id file(needs_h5 ? H5Fopen(h5.c_str(), H5F_ACC_RDONLY, fapl.get()) : H5I_INVALID_HID, H5Fclose);
  for (std::size_t k = 0; k < summaries.size(); ++k) {
    const Summary& s = summaries[k];
    std::string why;
    if (s.source == SummarySource::monitor) {
      out[k] = monitor_figure(s, run_dir, why);
    } else if (!file.ok()) {
      why = "cannot open " + h5.string();
    } else if (s.source == SummarySource::field) {
      out[k] = field_figure(s, file.get(), why);
    } else {
      out[k] = links_figure(s, file.get(), why);
    }
    if (why.empty()) continue;
    if (!problems.empty()) problems += "; ";
    problems += "summary " + s.name + ": " + why;
  }
  return out;
}

std::string summary_csv(const SweepSpec& spec, const std::vector<Case>& cases,
                        const std::vector<CaseRecord>& records) {
  const std::vector<Column> cols = table_of(spec, cases, records);
  std::string out;
  for (std::size_t c = 0; c < cols.size(); ++c) {
    const std::string head = cols[c].kind != "case" && !cols[c].unit.empty()
                                 ? monitor_header_cell(cols[c].name, cols[c].unit)
                                 : cols[c].name;
    if (c) out += ',';
    out += csv_cell(head);
  }
  out += '\n';
  for (std::size_t i = 0; i < cases.size(); ++i) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      if (c) out += ',';
      out += cols[c].numeric ? number_text(cols[c].numbers[i]) : csv_cell(cols[c].text[i]);
    }
    out += '\n';
  }
  return out;
}

void write_summary(const SweepSpec& spec, const std::vector<Case>& cases,
                   const std::vector<CaseRecord>& records, const std::filesystem::path& dir,
                   const SummaryMeta& meta) {
  write_file_atomic(dir / "sweep.csv", summary_csv(spec, cases, records));
  const std::filesystem::path h5 = dir / "sweep.h5";
  std::filesystem::path tmp = h5;
  tmp += ".tmp";
  write_h5(tmp, spec, table_of(spec, cases, records), cases.size(), meta);  // closed on return
  sync_path(tmp);
  std::error_code ec;
  std::filesystem::rename(tmp, h5, ec);
  if (ec) throw SweepError(h5.string() + ": cannot rename the temporary file onto it: " + ec.message(), false);
  sync_path(dir);
}

}  // namespace htmsph::sweep
