// The C API (htmsph.h) over EmbeddedRun: every entry point catches what the engine throws and
// turns it into a status code and the calling thread's last error message.
#include <cstring>
#include <functional>
#include <iostream>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "engine/capi/embedded.hpp"
#include "engine/capi/htmsph.h"
#include "engine/io/checkpoint_file.hpp"
#include "engine/io/result_file.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/run_error.hpp"
#include "engine/version.hpp"

struct htmsph_sim {
  std::unique_ptr<htmsph::EmbeddedRun> run;
  std::string result_path;
};

namespace {

thread_local std::string last_message;
thread_local int last_code = HTMSPH_OK;

int fail(int code, std::string message) {
  last_code = code;
  last_message = std::move(message);
  return code;
}

int ok() {
  last_code = HTMSPH_OK;
  last_message.clear();
  return HTMSPH_OK;
}

/// Run `body`, mapping the engine's exceptions to codes.
template <class Body>
int guarded(Body&& body) {
  try {
    body();
    return ok();
  } catch (const htmsph::SceneError& e) {
    return fail(HTMSPH_ERR_SCENE, e.what());
  } catch (const htmsph::RunError& e) {
    return fail(HTMSPH_ERR_RUN, e.what());
  } catch (const htmsph::ResultFileError& e) {
    return fail(HTMSPH_ERR_IO, e.what());
  } catch (const htmsph::CheckpointError& e) {
    return fail(HTMSPH_ERR_IO, e.what());
  } catch (const htmsph::EmbedStateError& e) {
    return fail(HTMSPH_ERR_STATE, e.what());
  } catch (const std::invalid_argument& e) {
    return fail(HTMSPH_ERR_ARGUMENT, e.what());
  } catch (const std::bad_alloc&) {
    return fail(HTMSPH_ERR_INTERNAL, "out of memory");
  } catch (const std::exception& e) {
    return fail(HTMSPH_ERR_INTERNAL, e.what());
  } catch (...) {
    return fail(HTMSPH_ERR_INTERNAL, "unknown error");
  }
}

int null_argument(const char* what) {
  return fail(HTMSPH_ERR_ARGUMENT, std::string(what) + " is NULL");
}

std::vector<std::string> overrides_of(const char* const* overrides, size_t n) {
  std::vector<std::string> out;
  for (size_t i = 0; i < n; ++i) {
    if (overrides[i] == nullptr) {
      throw std::invalid_argument("override " + std::to_string(i) + " is NULL");
    }
    out.emplace_back(overrides[i]);
  }
  return out;
}

htmsph::EmbedOptions options_of(const htmsph_options* o) {
  htmsph::EmbedOptions e;
  if (o == nullptr) return e;
  if (o->out_dir != nullptr) e.out_dir = o->out_dir;
  if (o->threads < 0) {
    throw std::invalid_argument("threads must be >= 0 (0: all cores), not " +
                                std::to_string(o->threads));
  }
  e.threads = o->threads;
  if (o->log != 0) e.log = &std::cerr;
  return e;
}

int create(htmsph_sim** sim, const std::function<htmsph::Scene()>& load,
           const htmsph_options* options) {
  *sim = nullptr;
  return guarded([&] {
    auto handle = std::make_unique<htmsph_sim>();
    htmsph::EmbedOptions eo = options_of(options);
    handle->run = std::make_unique<htmsph::EmbeddedRun>(load(), std::move(eo));
    handle->result_path = handle->run->result_path().string();
    *sim = handle.release();
  });
}

int field_view(htmsph_sim* sim, const char* name, htmsph::FieldView* view) {
  if (sim == nullptr) return null_argument("sim");
  if (name == nullptr) return null_argument("name");
  return guarded([&] { *view = sim->run->field(name); });
}

/// field_view for a copy to or from `buffer`, which must hold `count` >= n x components
/// doubles.
int buffer_field_view(htmsph_sim* sim, const char* name, const double* buffer, size_t count,
                      htmsph::FieldView* view) {
  if (buffer == nullptr) return null_argument("buffer");
  const int rc = field_view(sim, name, view);
  if (rc != HTMSPH_OK) return rc;
  const std::size_t n = view->length(), c = view->components.size();
  if (count < n * c) {
    return fail(HTMSPH_ERR_ARGUMENT, "buffer of " + std::to_string(count) + " doubles for field '" +
                                         name + "', which needs " + std::to_string(n) + " x " +
                                         std::to_string(c));
  }
  return HTMSPH_OK;
}

}  // namespace

extern "C" {

const char* htmsph_last_error(void) { return last_message.c_str(); }
int htmsph_last_error_code(void) { return last_code; }

const char* htmsph_version(void) {
  static const std::string v = htmsph::version();
  return v.c_str();
}

const char* htmsph_git_revision(void) {
  static const std::string v = htmsph::git_revision();
  return v.c_str();
}

int htmsph_create_from_string(const char* text, const char* name, const char* const* overrides,
                              size_t n_overrides, const htmsph_options* options,
                              htmsph_sim** sim) {
  if (sim == nullptr) return null_argument("sim");
  *sim = nullptr;
  if (text == nullptr) return null_argument("text");
  if (overrides == nullptr && n_overrides > 0) return null_argument("overrides");
  return create(sim, [&] {
    return htmsph::parse_scene(text, name != nullptr ? name : "<string>",
                               overrides_of(overrides, n_overrides));
  }, options);
}

int htmsph_create_from_file(const char* path, const char* const* overrides, size_t n_overrides,
                            const htmsph_options* options, htmsph_sim** sim) {
  if (sim == nullptr) return null_argument("sim");
  *sim = nullptr;
  if (path == nullptr) return null_argument("path");
  if (overrides == nullptr && n_overrides > 0) return null_argument("overrides");
  return create(sim, [&] {
    return htmsph::load_scene(path, overrides_of(overrides, n_overrides));
  }, options);
}

void htmsph_destroy(htmsph_sim* sim) {
  if (sim == nullptr) return;
  guarded([&] { delete sim; });
}

int htmsph_step(htmsph_sim* sim, int64_t steps) {
  if (sim == nullptr) return null_argument("sim");
  return guarded([&] { sim->run->step(steps); });
}

int htmsph_run_to(htmsph_sim* sim, double time) {
  if (sim == nullptr) return null_argument("sim");
  return guarded([&] { sim->run->run_to(time); });
}

int htmsph_run(htmsph_sim* sim) {
  if (sim == nullptr) return null_argument("sim");
  return guarded([&] { sim->run->run_to_end(); });
}

int htmsph_finished(const htmsph_sim* sim) {
  return sim != nullptr && sim->run->finished() ? 1 : 0;
}

int64_t htmsph_step_count(const htmsph_sim* sim) { return sim != nullptr ? sim->run->steps() : 0; }

double htmsph_time(const htmsph_sim* sim) { return sim != nullptr ? sim->run->time() : 0.0; }

size_t htmsph_particle_count(const htmsph_sim* sim) {
  return sim != nullptr ? sim->run->particles() : 0;
}

const char* htmsph_result_path(const htmsph_sim* sim) {
  return sim != nullptr ? sim->result_path.c_str() : "";
}

int htmsph_get_field(htmsph_sim* sim, const char* name, htmsph_field* field) {
  if (field == nullptr) return null_argument("field");
  htmsph::FieldView view;
  const int rc = field_view(sim, name, &view);
  if (rc != HTMSPH_OK) return rc;
  *field = htmsph_field{};
  field->length = view.length();
  field->components = static_cast<int>(view.components.size());
  for (std::size_t c = 0; c < view.components.size(); ++c) {
    field->component[c] = view.components[c].data();
  }
  return HTMSPH_OK;
}

int htmsph_read_field(htmsph_sim* sim, const char* name, double* buffer, size_t count) {
  htmsph::FieldView view;
  const int rc = buffer_field_view(sim, name, buffer, count, &view);
  if (rc != HTMSPH_OK) return rc;
  const std::size_t n = view.length(), c = view.components.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < c; ++k) buffer[i * c + k] = view.components[k][i];
  }
  return HTMSPH_OK;
}

int htmsph_write_field(htmsph_sim* sim, const char* name, const double* buffer, size_t count) {
  htmsph::FieldView view;
  const int rc = buffer_field_view(sim, name, buffer, count, &view);
  if (rc != HTMSPH_OK) return rc;
  const std::size_t n = view.length(), c = view.components.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < c; ++k) view.components[k][i] = buffer[i * c + k];
  }
  return HTMSPH_OK;
}

size_t htmsph_monitor_count(const htmsph_sim* sim) {
  return sim != nullptr ? sim->run->monitors().size() : 0;
}

const char* htmsph_monitor_name(const htmsph_sim* sim, size_t monitor) {
  if (sim == nullptr || monitor >= sim->run->monitors().size()) return nullptr;
  return sim->run->monitors()[monitor].name.c_str();
}

size_t htmsph_monitor_columns(const htmsph_sim* sim, size_t monitor) {
  if (sim == nullptr || monitor >= sim->run->monitors().size()) return 0;
  return sim->run->monitors()[monitor].columns.size();
}

const char* htmsph_monitor_column(const htmsph_sim* sim, size_t monitor, size_t column) {
  if (sim == nullptr || monitor >= sim->run->monitors().size()) return nullptr;
  const auto& cols = sim->run->monitors()[monitor].columns;
  return column < cols.size() ? cols[column].c_str() : nullptr;
}

int htmsph_monitor_sample(htmsph_sim* sim, const char* monitor, double* values, size_t count) {
  if (sim == nullptr) return null_argument("sim");
  if (monitor == nullptr) return null_argument("monitor");
  if (values == nullptr) return null_argument("values");
  return guarded([&] {
    const std::vector<double> s = sim->run->sample_monitor(monitor);
    if (count < s.size()) {
      throw std::invalid_argument("buffer of " + std::to_string(count) + " doubles for monitor '" +
                                  monitor + "', which has " + std::to_string(s.size()) +
                                  " columns");
    }
    std::memcpy(values, s.data(), s.size() * sizeof(double));
  });
}

int htmsph_monitor_table(htmsph_sim* sim, const char* monitor, double* values, size_t count,
                         size_t* rows) {
  if (sim == nullptr) return null_argument("sim");
  if (monitor == nullptr) return null_argument("monitor");
  if (rows == nullptr) return null_argument("rows");
  return guarded([&] {
    const std::vector<double> t = sim->run->monitor_table(monitor);
    std::size_t width = 2;
    for (const auto& m : sim->run->monitors()) {
      if (m.name == monitor) width += m.columns.size();
    }
    *rows = t.size() / width;
    if (values == nullptr) return;
    if (count < t.size()) {
      throw std::invalid_argument("buffer of " + std::to_string(count) + " doubles for monitor '" +
                                  monitor + "', whose table is " + std::to_string(*rows) + " x " +
                                  std::to_string(width));
    }
    std::memcpy(values, t.data(), t.size() * sizeof(double));
  });
}

}  // extern "C"
