// The Python module `htmsph` (docs/EMBEDDING.md): scenes loaded from text or a file with
// overrides, runs advanced by steps, to a time or to the end, particle fields as NumPy arrays
// over the engine's own memory (no copy; the array keeps its Simulation alive), monitors, and
// sweeps through the engine's sweep runner.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "engine/capi/embedded.hpp"
#include "engine/io/checkpoint_file.hpp"
#include "engine/io/result_file.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/run_error.hpp"
#include "engine/sweep/files.hpp"
#include "engine/sweep/sweep_run.hpp"
#include "engine/version.hpp"

namespace py = pybind11;

namespace {

using htmsph::EmbeddedRun;

htmsph::EmbedOptions embed_options(const std::string& out_dir, int threads, bool log) {
  if (threads < 0) throw std::invalid_argument("threads must be >= 0 (0: all cores)");
  htmsph::EmbedOptions o;
  o.out_dir = out_dir;
  o.threads = threads;
  o.log = log ? &std::cerr : nullptr;
  return o;
}

/// A writable 1-D view of one component, owned by `self` (the Python Simulation).
py::array view(std::vector<double>& a, const py::object& self) {
  return py::array_t<double>({static_cast<py::ssize_t>(a.size())}, {sizeof(double)}, a.data(),
                             self);
}

EmbeddedRun& run_of(const py::object& self) { return self.cast<EmbeddedRun&>(); }

py::object field(const py::object& self, const std::string& name) {
  htmsph::FieldView f = run_of(self).field(name);
  if (f.components.size() == 1) return view(*f.components[0], self);
  py::tuple out(f.components.size());
  for (std::size_t c = 0; c < f.components.size(); ++c) out[c] = view(*f.components[c], self);
  return out;
}

py::array monitor_table(EmbeddedRun& run, const std::string& name) {
  std::vector<double> t = run.monitor_table(name);
  std::size_t width = 2;
  for (const auto& m : run.monitors()) {
    if (m.name == name) width += m.columns.size();
  }
  py::array_t<double> out({static_cast<py::ssize_t>(t.size() / width),
                           static_cast<py::ssize_t>(width)});
  std::copy(t.begin(), t.end(), out.mutable_data());
  return out;
}

/// The htmsph executable beside an installed module (PREFIX/bin/htmsph), else this build's.
std::filesystem::path default_executable() {
  namespace fs = std::filesystem;
  const fs::path module = py::module_::import("htmsph").attr("__file__").cast<std::string>();
  const fs::path dir = module.parent_path();
  std::error_code ec;
  if (!fs::equivalent(dir, HTMSPH_BUILD_MODULE_DIR, ec)) {
    const fs::path installed = dir / HTMSPH_INSTALLED_EXECUTABLE;
    if (fs::exists(installed, ec)) return installed.lexically_normal();
  }
  return HTMSPH_DEFAULT_EXECUTABLE;
}

py::dict run_sweep(const std::string& file, const std::string& out_dir, int jobs, int threads,
                   const std::vector<std::string>& sets, const std::string& executable,
                   bool retry_failed, bool log) {
  namespace sw = htmsph::sweep;
  sw::SweepSpec spec = sw::load_sweep(file);
  std::vector<sw::Case> cases = sw::expand_cases(spec, sets);
  sw::resolve_cases(spec, cases);
  sw::SweepOptions opt;
  opt.out_dir = out_dir;
  opt.jobs = jobs;
  opt.threads = threads;
  opt.retry_failed = retry_failed;
  opt.log = log ? &std::cerr : nullptr;
  opt.executable = executable;
  if (opt.executable.empty()) {
    const char* env = std::getenv("HTMSPH_EXECUTABLE");
    opt.executable = env != nullptr ? std::filesystem::path(env) : default_executable();
  }
  if (!std::filesystem::exists(opt.executable)) {
    throw std::invalid_argument("the htmsph executable that runs the cases, " +
                                opt.executable.string() +
                                ", does not exist: pass executable= or set HTMSPH_EXECUTABLE");
  }
  sw::SweepReport r;
  {
    py::gil_scoped_release release;
    r = sw::run_sweep(spec, cases, opt);
  }
  py::list records;
  for (std::size_t k = 0; k < r.records.size() && k < cases.size(); ++k) {
    const sw::CaseRecord& rec = r.records[k];
    py::dict figures;
    for (std::size_t f = 0; f < spec.summaries.size() && f < rec.figures.size(); ++f) {
      figures[py::str(spec.summaries[f].name)] = rec.figures[f];
    }
    py::dict d;
    d["id"] = cases[k].id;
    d["overrides"] = cases[k].overrides;
    d["status"] = rec.status;
    d["wall_s"] = rec.wall_s;
    d["error"] = rec.error;
    d["figures"] = figures;
    records.append(d);
  }
  py::dict out;
  out["cases"] = r.cases;
  out["done"] = r.done;
  out["failed"] = r.failed;
  out["skipped"] = r.skipped;
  out["ran"] = r.ran;
  out["jobs"] = r.workers.jobs;
  out["threads"] = r.workers.threads;
  out["wall_seconds"] = r.wall_seconds;
  out["records"] = records;
  out["summary_csv"] = (std::filesystem::path(out_dir) / "sweep.csv").string();
  return out;
}

/// The engine's errors as Python exceptions: SceneError (a ValueError), RunError, StateError,
/// SweepError (RuntimeErrors); result file and checkpoint errors as OSError.
void register_errors(py::module_& m) {
  static py::exception<htmsph::SceneError> scene_error(m, "SceneError", PyExc_ValueError);
  static py::exception<htmsph::RunError> run_error(m, "RunError", PyExc_RuntimeError);
  static py::exception<htmsph::EmbedStateError> state_error(m, "StateError", PyExc_RuntimeError);
  static py::exception<htmsph::sweep::SweepError> sweep_error(m, "SweepError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const htmsph::SceneError& e) {
      scene_error(e.what());
    } catch (const htmsph::RunError& e) {
      run_error(e.what());
    } catch (const htmsph::EmbedStateError& e) {
      state_error(e.what());
    } catch (const htmsph::sweep::SweepError& e) {
      sweep_error(e.what());
    } catch (const htmsph::ResultFileError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const htmsph::CheckpointError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });
}

/// htmsph.Simulation: an EmbeddedRun, its steps, fields in place and monitors.
void bind_simulation(py::module_& m) {
  py::class_<EmbeddedRun>(m, "Simulation",
                          "A scene's simulation: particles, links and step graph built; run by "
                          "step(), run_to() or run(), paused between calls.")
      .def(py::init([](const std::string& path, const std::vector<std::string>& overrides,
                       const std::string& out_dir, int threads, bool log) {
             return std::make_unique<EmbeddedRun>(htmsph::load_scene(path, overrides),
                                                  embed_options(out_dir, threads, log));
           }),
           py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
           py::arg("out_dir") = "out", py::arg("threads") = 0, py::arg("log") = false,
           "Load the scene file `path` with overrides 'key.path=value' (as htmsph run --set); "
           "results go to out_dir (run.h5, run.xdmf, monitors/).")
      .def_static(
          "from_text",
          [](const std::string& text, const std::vector<std::string>& overrides,
             const std::string& out_dir, int threads, bool log, const std::string& name) {
            return std::make_unique<EmbeddedRun>(htmsph::parse_scene(text, name, overrides),
                                                 embed_options(out_dir, threads, log));
          },
          py::arg("text"), py::arg("overrides") = std::vector<std::string>{},
          py::arg("out_dir") = "out", py::arg("threads") = 0, py::arg("log") = false,
          py::arg("name") = "<string>", "The same from scene text; `name` names it in errors.")
      .def("step", [](EmbeddedRun& r, std::int64_t steps) { r.step(steps); }, py::arg("steps") = 1,
           py::call_guard<py::gil_scoped_release>(), "Advance by `steps` steps.")
      .def("run_to", [](EmbeddedRun& r, double time) { r.run_to(time); }, py::arg("time"),
           py::call_guard<py::gil_scoped_release>(),
           "Advance until the simulated time reaches `time` (s; whole steps).")
      .def("run", [](EmbeddedRun& r) { r.run_to_end(); }, py::call_guard<py::gil_scoped_release>(),
           "Advance to the end of the last stage.")
      .def_property_readonly("finished", &EmbeddedRun::finished)
      .def_property_readonly("steps", &EmbeddedRun::steps)
      .def_property_readonly("time", &EmbeddedRun::time)
      .def_property_readonly("particles", &EmbeddedRun::particles)
      .def_property_readonly("result_path",
                             [](const EmbeddedRun& r) { return r.result_path().string(); })
      .def_property_readonly("fields", &EmbeddedRun::field_names,
                             "The field names this scene holds.")
      .def("field", &field, py::arg("name"),
           "A field in place, as writable NumPy arrays over the engine's memory: one array of "
           "n values, or a tuple of one per component in the result file's column order "
           "(u: x y; sigma: xx yy xy zz). Writes change what the next step starts from.")
      .def_property_readonly("monitors",
                             [](const EmbeddedRun& r) {
                               py::dict d;
                               for (const auto& mi : r.monitors()) d[py::str(mi.name)] = mi.columns;
                               return d;
                             },
                             "Monitor names and their columns.")
      .def("sample", [](EmbeddedRun& r, const std::string& name) {
             const std::vector<double> s = r.sample_monitor(name);
             py::array_t<double> out(static_cast<py::ssize_t>(s.size()));
             std::copy(s.begin(), s.end(), out.mutable_data());
             return out;
           }, py::arg("monitor"), "A monitor's columns sampled from the current state.")
      .def("monitor_table", &monitor_table, py::arg("monitor"),
           "A finished run's monitor rows: time, step, then its columns.");
}

/// htmsph.run_sweep.
void bind_sweep(py::module_& m) {
  m.def("run_sweep", &run_sweep, py::arg("file"), py::arg("out_dir"), py::arg("jobs") = 0,
        py::arg("threads") = 0, py::arg("sets") = std::vector<std::string>{},
        py::arg("executable") = "", py::arg("retry_failed") = false, py::arg("log") = false,
        "Run the sweep file's cases into out_dir as htmsph sweep does (docs/SWEEP.md): a child "
        "process of the htmsph executable per case, resumable. Returns the counts and one "
        "record per case (id, overrides, status, wall_s, error, figures).");
}

}  // namespace

PYBIND11_MODULE(htmsph, m) {
  m.doc() = "htmsph: coupled hydro-thermo-mechanical total-Lagrangian SPH with virtual-link "
            "failure (docs/EMBEDDING.md)";
  m.attr("__version__") = htmsph::version();
  m.attr("git_revision") = htmsph::git_revision();

  register_errors(m);
  bind_simulation(m);
  bind_sweep(m);
}
