// The Python module `htmsph` (docs/EMBEDDING.md): scenes loaded from text or a file with
// overrides, runs advanced by steps, to a time or to the end (Ctrl-C stops them as on the
// command line; a callback every N steps), particle fields as NumPy arrays over the engine's
// own memory ((n,) or (n, k), no copy; the array keeps its Simulation alive) or as copies, region,
// material and held masks, monitors, and sweeps through the engine's sweep runner.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <span>
#include <sstream>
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

/// A ResourceWarning for a paused run that is collected without close() (not while the
/// interpreter shuts down); the exception state is kept.
void warn_collected(const EmbeddedRun& run) {
#if PY_VERSION_HEX >= 0x030D0000
  if (Py_IsFinalizing() != 0) return;
#else
  if (_Py_IsFinalizing() != 0) return;
#endif
  PyObject* type = nullptr;
  PyObject* value = nullptr;
  PyObject* trace = nullptr;
  PyErr_Fetch(&type, &value, &trace);
  const std::string message =
      "htmsph.Simulation collected while paused at step " + std::to_string(run.steps()) +
      ": the run ends there without a checkpoint (close() it, or close(checkpoint=True) to "
      "keep one)";
  if (PyErr_WarnEx(PyExc_ResourceWarning, message.c_str(), 1) != 0) PyErr_WriteUnraisable(nullptr);
  PyErr_Restore(type, value, trace);
}

/// htmsph.Simulation: an EmbeddedRun that ends without a checkpoint when it is collected
/// (the C API's destroy, EmbeddedRun's destructor, keeps one).
struct PySimulation {
  std::unique_ptr<EmbeddedRun> run;
  explicit PySimulation(std::unique_ptr<EmbeddedRun> r) : run(std::move(r)) {}
  PySimulation(const PySimulation&) = delete;
  PySimulation& operator=(const PySimulation&) = delete;
  ~PySimulation() {
    if (!run) return;
    if (run->state() == "paused") warn_collected(*run);
    try {
      run->close(false);
    } catch (...) {  // NOLINT(bugprone-empty-catch): a collection reports nothing
    }
  }
};

EmbeddedRun& run_of(const py::object& self) { return *self.cast<PySimulation&>().run; }

/// A writable 1-D view of one component, owned by `self` (the Python Simulation).
py::array view(std::span<double> a, const py::object& self) {
  return py::array_t<double>({static_cast<py::ssize_t>(a.size())}, {sizeof(double)}, a.data(),
                             self);
}

py::tuple components(const py::object& self, const std::string& name) {
  htmsph::FieldView f = run_of(self).field(name);
  py::tuple out(f.components.size());
  for (std::size_t c = 0; c < f.components.size(); ++c) out[c] = view(f.components[c], self);
  return out;
}

/// A field in place: (n,) for a scalar, (n, k) for k components. The components lie one
/// after another in the engine's memory (FieldView), so the (n, k) view has strides
/// (8, 8 n): a column-major (Fortran-ordered) array over that memory, no copy.
py::array field(const py::object& self, const std::string& name) {
  htmsph::FieldView f = run_of(self).field(name);
  const std::size_t k = f.components.size();
  if (k == 1) return view(f.components[0], self);
  const std::size_t n = f.length();
  for (std::size_t c = 1; c < k; ++c) {
    if (f.components[c].data() != f.components[0].data() + c * n) {
      throw std::logic_error("field '" + name + "': components not stored as one block");
    }
  }
  const auto sn = static_cast<py::ssize_t>(n), sk = static_cast<py::ssize_t>(k);
  const auto row = static_cast<py::ssize_t>(sizeof(double));
  return py::array_t<double>({sn, sk}, {row, row * sn}, f.components[0].data(), self);
}

/// A copy laid out as in the result file: (n,) for a scalar, (n, k) for k components.
py::array array(EmbeddedRun& run, const std::string& name) {
  const htmsph::FieldView f = run.field(name);
  const auto n = static_cast<py::ssize_t>(f.length());
  const auto k = static_cast<py::ssize_t>(f.components.size());
  if (k == 1) {
    py::array_t<double> out(n);
    std::copy(f.components[0].begin(), f.components[0].end(), out.mutable_data());
    return out;
  }
  py::array_t<double> out({n, k});
  auto o = out.mutable_unchecked<2>();
  for (py::ssize_t c = 0; c < k; ++c) {
    const std::span<double> a = f.components[static_cast<std::size_t>(c)];
    for (py::ssize_t i = 0; i < n; ++i) o(i, c) = a[static_cast<std::size_t>(i)];
  }
  return out;
}

void set_array(EmbeddedRun& run, const std::string& name,
               const py::array_t<double, py::array::c_style | py::array::forcecast>& values) {
  const htmsph::FieldView f = run.field(name);
  const auto n = static_cast<py::ssize_t>(f.length());
  const auto k = static_cast<py::ssize_t>(f.components.size());
  const bool fits = k == 1 ? (values.ndim() == 1 && values.shape(0) == n)
                           : (values.ndim() == 2 && values.shape(0) == n && values.shape(1) == k);
  if (!fits) {
    std::ostringstream m;
    m << "field '" << name << "' takes an array of shape (" << n;
    if (k == 1) {
      m << ",)";
    } else {
      m << ", " << k << ")";
    }
    m << ", not (";
    for (py::ssize_t d = 0; d < values.ndim(); ++d) m << (d == 0 ? "" : ", ") << values.shape(d);
    m << (values.ndim() == 1 ? ",)" : ")");
    throw std::invalid_argument(m.str());
  }
  const double* v = values.data();
  for (py::ssize_t c = 0; c < k; ++c) {
    const std::span<double> a = f.components[static_cast<std::size_t>(c)];
    for (py::ssize_t i = 0; i < n; ++i) a[static_cast<std::size_t>(i)] = v[i * k + c];
  }
}

py::array mask(const std::vector<std::uint8_t>& m) {
  py::array_t<bool> out(static_cast<py::ssize_t>(m.size()));
  bool* o = out.mutable_data();
  for (std::size_t i = 0; i < m.size(); ++i) o[i] = m[i] != 0;
  return out;
}

py::array positions(const EmbeddedRun& run) {
  const std::vector<double> x = run.positions();
  py::array_t<double> out({static_cast<py::ssize_t>(x.size() / 2), py::ssize_t{2}});
  std::copy(x.begin(), x.end(), out.mutable_data());
  return out;
}

enum class Target { steps, time, end };

/// step / run_to / run with the GIL released: Ctrl-C (the interpreter's SIGINT handler,
/// checked on this thread while the run computes) stops the run as the command line's does
/// and raises what the handler raised; `callback(sim)` runs every `every` steps, the run
/// paused and the GIL held.
void advance(const py::object& self, Target target, double value, const py::object& callback,
             std::int64_t every) {
  EmbeddedRun& run = run_of(self);
  htmsph::AdvanceHooks hooks;
  std::optional<py::error_already_set> signal_error;
  hooks.interrupted = [&signal_error] {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() == 0) return false;
    signal_error.emplace();  // what the handler raised (KeyboardInterrupt), fetched
    return true;
  };
  if (!callback.is_none()) {
    hooks.every = every;
    hooks.on_step = [&callback, &self] {
      py::gil_scoped_acquire gil;
      const py::object r = callback(self);  // an exception ends the advance
      return r.ptr() != Py_False;
    };
  }
  try {
    py::gil_scoped_release release;
    switch (target) {
      case Target::steps: run.step(static_cast<std::int64_t>(value), hooks); break;
      case Target::time: run.run_to(value, hooks); break;
      case Target::end: run.run_to_end(hooks); break;
    }
  } catch (const htmsph::EmbedInterrupted& e) {
    if (signal_error) throw std::move(*signal_error);
    PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    throw py::error_already_set();
  } catch (py::error_already_set& e) {
    // Ctrl-C while the callback ran: the run stops as it does while it computes.
    if (e.matches(PyExc_KeyboardInterrupt)) {
      py::gil_scoped_release release;
      run.close(true);
    }
    throw;
  }
}

std::string scene_name(const EmbeddedRun& run) {
  const htmsph::Scene& s = run.simulation().scene();
  if (!s.title.empty()) return s.title;
  return s.source_path.empty() ? std::string("<string>") : s.source_path;
}

std::string repr(const EmbeddedRun& run) {
  const htmsph::EmbedStatus st = run.status();
  const std::size_t stages = run.stage_names().size();
  std::ostringstream o;
  o << "<htmsph.Simulation '" << scene_name(run) << "': " << run.particles() << " particles, "
    << run.state() << " at step " << st.step << ", t = " << st.time << " s, stage "
    << st.stage + 1 << "/" << stages << " '" << st.stage_name << "'>";
  return o.str();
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

const char* const kAdvanceDoc =
    " callback(sim), when given, is called with the run paused after every step whose number "
    "is a multiple of `every` (it may read and write fields; returning False ends the call "
    "there, an exception ends it and propagates, the run stays paused). Ctrl-C stops the run "
    "as htmsph run's does (checkpoint and frame written) and raises KeyboardInterrupt.";

/// htmsph.Simulation: an EmbeddedRun, its steps, fields in place, masks and monitors.
void bind_simulation(py::module_& m) {
  using Sim = PySimulation;
  auto load = [](const std::string& path, const std::vector<std::string>& overrides,
                 const std::string& out_dir, int threads, bool log) {
    return std::make_unique<Sim>(std::make_unique<EmbeddedRun>(
        htmsph::load_scene(path, overrides), embed_options(out_dir, threads, log)));
  };
  auto from_text = [](const std::string& text, const std::vector<std::string>& overrides,
                      const std::string& out_dir, int threads, bool log,
                      const std::string& name) {
    return std::make_unique<Sim>(std::make_unique<EmbeddedRun>(
        htmsph::parse_scene(text, name, overrides), embed_options(out_dir, threads, log)));
  };
  auto of = [](Sim& s) -> EmbeddedRun& { return *s.run; };
  py::class_<Sim>(m, "Simulation",
                  "A scene's simulation: particles, links and step graph built; run by "
                  "step(), run_to() or run(), paused between calls. A context manager: "
                  "leaving the block closes it.")
      .def(py::init(load), py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
           py::arg("out_dir") = "out", py::arg("threads") = 0, py::arg("log") = false,
           "Load the scene file `path` with overrides 'key.path=value' (as htmsph run --set); "
           "results go to out_dir (run.h5, run.xdmf, monitors/).")
      .def_static("from_text", from_text, py::arg("text"),
                  py::arg("overrides") = std::vector<std::string>{}, py::arg("out_dir") = "out",
                  py::arg("threads") = 0, py::arg("log") = false, py::arg("name") = "<string>",
                  "The same from scene text; `name` names it in errors.")
      .def(
          "step",
          [](const py::object& self, std::int64_t steps, const py::object& callback,
             std::int64_t every) {
            if (steps < 0) throw std::invalid_argument("steps must be >= 0");
            advance(self, Target::steps, static_cast<double>(steps), callback, every);
          },
          py::arg("steps") = 1, py::kw_only(), py::arg("callback") = py::none(),
          py::arg("every") = 1, (std::string("Advance by `steps` steps.") + kAdvanceDoc).c_str())
      .def(
          "run_to",
          [](const py::object& self, double time, const py::object& callback,
             std::int64_t every) { advance(self, Target::time, time, callback, every); },
          py::arg("time"), py::kw_only(), py::arg("callback") = py::none(), py::arg("every") = 1,
          (std::string("Advance until the simulated time reaches `time` (s; whole steps).") +
           kAdvanceDoc).c_str())
      .def(
          "run",
          [](const py::object& self, const py::object& callback, std::int64_t every) {
            advance(self, Target::end, 0.0, callback, every);
          },
          py::kw_only(), py::arg("callback") = py::none(), py::arg("every") = 1,
          (std::string("Advance to the end of the last stage.") + kAdvanceDoc).c_str())
      .def(
          "close",
          [](Sim& s, bool checkpoint) {
            py::gil_scoped_release release;
            s.run->close(checkpoint);
          },
          py::arg("checkpoint") = false,
          "End the run now. A paused run ends as a stop: the current state's frame, the "
          "monitors and the links are written, and with checkpoint=True a checkpoint that "
          "htmsph run --resume goes on from; one paused after its very last step finishes "
          "instead. Fields stay readable; later advances raise StateError. A Simulation "
          "collected while paused is closed without a checkpoint (with a ResourceWarning).")
      .def("__enter__", [](const py::object& self) { return self; })
      .def(
          "__exit__",
          [](Sim& s, const py::args&) {
            py::gil_scoped_release release;
            s.run->close(false);
            return false;
          },
          "close()")
      .def("__repr__", [](Sim& s) { return repr(*s.run); })
      .def_property_readonly("state", [of](Sim& s) { return of(s).state(); },
                             "new, paused, running, finished, stopped, failed or closed.")
      .def_property_readonly("finished", [of](Sim& s) { return of(s).finished(); },
                             "Ended at the end of its last stage.")
      .def_property_readonly("stopped", [of](Sim& s) { return of(s).stopped(); },
                             "Ended early by Ctrl-C or close().")
      .def_property_readonly(
          "checkpoint",
          [of](Sim& s) -> py::object {
            EmbeddedRun& r = of(s);
            if (!r.finished() && !r.stopped()) return py::none();
            const std::filesystem::path& c = r.summary().checkpoint;
            return c.empty() ? py::object(py::none()) : py::object(py::str(c.string()));
          },
          "The latest checkpoint an ended run wrote (a stopped run's to resume from), or None.")
      .def_property_readonly("steps", [of](Sim& s) { return of(s).steps(); })
      .def_property_readonly("time", [of](Sim& s) { return of(s).time(); }, "Simulated time (s).")
      .def_property_readonly(
          "dt",
          [of](Sim& s) -> py::object {
            const htmsph::EmbedStatus st = of(s).status();
            return st.step == 0 ? py::object(py::none()) : py::object(py::float_(st.dt));
          },
          "The latest step's time step (s); None before the first step.")
      .def_property_readonly("stage", [of](Sim& s) { return of(s).status().stage_name; },
                             "The name of the latest step's stage (the first before any).")
      .def_property_readonly("stage_index", [of](Sim& s) { return of(s).status().stage; },
                             "Its index in `stages`.")
      .def_property_readonly("stage_step", [of](Sim& s) { return of(s).status().stage_step; },
                             "The steps that stage has taken.")
      .def_property_readonly("stages", [of](Sim& s) { return of(s).stage_names(); },
                             "The scene's stage names, in order.")
      .def_property_readonly(
          "residual",
          [of](Sim& s) -> py::object {
            const htmsph::EmbedStatus st = of(s).status();
            return st.residual ? py::object(py::float_(*st.residual)) : py::object(py::none());
          },
          "The mechanics' relative residual after the latest step where its stage has a stop "
          "rule (the figure the rule compares); None otherwise.")
      .def_property_readonly("particles", [of](Sim& s) { return of(s).particles(); })
      .def_property_readonly("result_path",
                             [of](Sim& s) { return of(s).result_path().string(); })
      .def_property_readonly("fields", [of](Sim& s) { return of(s).field_names(); },
                             "The field names this scene holds.")
      .def("field", &field, py::arg("name"),
           "A field in place, as a writable NumPy array over the engine's memory: (n,) for a "
           "scalar, (n, k) for k components in the result file's column order (u: x y; sigma: "
           "xx yy xy zz), column-major (strides 8, 8 n). Writes change what the next step "
           "starts from.")
      .def("components", &components, py::arg("name"),
           "A field's components in place, always as a tuple of writable (n,) views (one for "
           "a scalar).")
      .def("array", [of](Sim& s, const std::string& name) { return array(of(s), name); },
           py::arg("name"),
           "A copy of a field laid out as in run.h5: (n,) for a scalar, (n, k) for k "
           "components. Writes to it change nothing: set_array() writes one back.")
      .def(
          "set_array",
          [of](Sim& s, const std::string& name,
               const py::array_t<double, py::array::c_style | py::array::forcecast>& values) {
            set_array(of(s), name, values);
          },
          py::arg("name"), py::arg("values"),
          "Write a field from an array shaped as array(name) returns it.")
      .def("positions", [of](Sim& s) { return positions(of(s)); },
           "The current positions X + u, (n, 2) (a copy; X without mechanics).")
      .def_property_readonly("regions", [of](Sim& s) { return of(s).region_names(); },
                             "Region names: all, left, right, bottom, top, wall:HOLE, "
                             "hole:HOLE, then the scene's [[region]]s.")
      .def_property_readonly("materials", [of](Sim& s) { return of(s).material_names(); },
                             "Material names, in the scene's order.")
      .def("region", [of](Sim& s, const std::string& name) { return mask(of(s).region_mask(name)); },
           py::arg("name"), "A boolean (n,) array: the particles of region `name`.")
      .def("material",
           [of](Sim& s, const std::string& name) { return mask(of(s).material_mask(name)); },
           py::arg("name"), "A boolean (n,) array: the particles of material `name`.")
      .def("held", [of](Sim& s, const std::string& name) { return mask(of(s).held_mask(name)); },
           py::arg("field"),
           "A boolean (n,) array: the particles whose `field` (p or T) the latest step's stage "
           "holds at a fixed value (none before the first step). A write over them lasts "
           "until the next step, which holds them again.")
      .def_property_readonly(
          "monitors",
          [of](Sim& s) {
            py::dict d;
            for (const auto& mi : of(s).monitors()) d[py::str(mi.name)] = mi.columns;
            return d;
          },
          "Monitor names and their columns.")
      .def(
          "sample",
          [of](Sim& s, const std::string& name) {
            const std::vector<double> v = of(s).sample_monitor(name);
            py::array_t<double> out(static_cast<py::ssize_t>(v.size()));
            std::copy(v.begin(), v.end(), out.mutable_data());
            return out;
          },
          py::arg("monitor"), "A monitor's columns sampled from the current state.")
      .def("monitor_table", [of](Sim& s, const std::string& name) { return monitor_table(of(s), name); },
           py::arg("monitor"), "A finished run's monitor rows: time, step, then its columns.");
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
