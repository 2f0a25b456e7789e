/* htmsph C API: load a scene, run it step by step or to a time, read and write the particle
 * fields in place, read monitors; no C++ exception crosses it. docs/EMBEDDING.md.
 *
 * Every function returning int returns HTMSPH_OK (0) or an error code; the message of the
 * last error of the calling thread is htmsph_last_error(). A handle is used by one thread at
 * a time. Numbers are SI (temperature in degC, as in the result file). */
#ifndef HTMSPH_CAPI_H
#define HTMSPH_CAPI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

enum htmsph_status {
  HTMSPH_OK = 0,
  HTMSPH_ERR_SCENE = 1,    /* the scene or an override is bad: "FILE:LINE: key 'k': ..." */
  HTMSPH_ERR_RUN = 2,      /* the run failed (diverged, inverted particle, guard) */
  HTMSPH_ERR_IO = 3,       /* a result or checkpoint file could not be written or read */
  HTMSPH_ERR_ARGUMENT = 4, /* a null pointer, an unknown field or monitor, a short buffer */
  HTMSPH_ERR_STATE = 5,    /* not now: the run has ended, or failed earlier */
  HTMSPH_ERR_INTERNAL = 6  /* anything else (out of memory, ...) */
};

typedef struct htmsph_sim htmsph_sim;

typedef struct htmsph_options {
  const char* out_dir; /* result directory (run.h5, run.xdmf, monitors/); NULL: "out" */
  int threads;         /* 0: all cores; results are the same for any count */
  int log;             /* non-zero: progress and notes on stderr */
} htmsph_options;

/* The message of the calling thread's last error ("" after success), valid until its next
 * call into the API; and its code. */
const char* htmsph_last_error(void);
int htmsph_last_error_code(void);

/* The engine's version ("0.1.0") and git revision. */
const char* htmsph_version(void);
const char* htmsph_git_revision(void);

/* Create a simulation from scene text (`name` names it in messages; NULL: "<string>") or a
 * scene file, with `n_overrides` overrides "key.path=value" (as htmsph run --set). The
 * particles, links and step graph are built; nothing is written until the first step.
 * `options` may be NULL. On error *sim is NULL. */
int htmsph_create_from_string(const char* text, const char* name, const char* const* overrides,
                              size_t n_overrides, const htmsph_options* options,
                              htmsph_sim** sim);
int htmsph_create_from_file(const char* path, const char* const* overrides, size_t n_overrides,
                            const htmsph_options* options, htmsph_sim** sim);

/* End the simulation and free it. A run paused between steps is ended as a stop request
 * (a checkpoint and a frame of the current state are written: htmsph run --resume DIR goes
 * on from it). NULL is ignored. */
void htmsph_destroy(htmsph_sim* sim);

/* Advance: `steps` more steps; until the simulated time reaches `time` (s; whole steps, so
 * it may pass it); or to the end of the last stage. The first call writes frame 0 and starts
 * the run; each stops early where the run ends. Stages, stop rules, frames, monitors and
 * checkpoints follow the scene as in htmsph run, and the results are bitwise those of an
 * uninterrupted run. */
int htmsph_step(htmsph_sim* sim, int64_t steps);
int htmsph_run_to(htmsph_sim* sim, double time);
int htmsph_run(htmsph_sim* sim);

/* 1 once the last stage has ended (run.h5 is then closed and complete), else 0. */
int htmsph_finished(const htmsph_sim* sim);
int64_t htmsph_step_count(const htmsph_sim* sim); /* steps taken */
double htmsph_time(const htmsph_sim* sim);        /* simulated time (s) */
size_t htmsph_particle_count(const htmsph_sim* sim);
/* The result file's path (DIR/run.h5), valid while the handle lives. */
const char* htmsph_result_path(const htmsph_sim* sim);

/* A particle field in place. Fields are named as in the result file's frames: u, v (2
 * components: x y), sigma (4: xx yy xy zz), p, T, D, vw (2), kappa; and X (2, the reference
 * positions, read only by convention) and volume. Storage is a structure of arrays: component
 * c of particle i is component[c][i], `length` values each, and the components lie one
 * after another (component[c] == component[0] + c * length): the field is also a
 * column-major length x components array at component[0]. The pointers stay valid while
 * the handle lives; between steps the program may read them, and writing them changes the
 * state the next step starts from. A field the scene's physics does not hold is
 * HTMSPH_ERR_ARGUMENT. */
typedef struct htmsph_field {
  size_t length;         /* particles */
  int components;        /* 1, 2 or 4 */
  double* component[4];  /* unused entries are NULL */
} htmsph_field;
int htmsph_get_field(htmsph_sim* sim, const char* name, htmsph_field* field);

/* Copy a field to or from an interleaved buffer laid out as in the result file: `length`
 * rows of `components` values (row-major, n x C). `count` is the buffer's size in doubles
 * and must be at least length x components. */
int htmsph_read_field(htmsph_sim* sim, const char* name, double* buffer, size_t count);
int htmsph_write_field(htmsph_sim* sim, const char* name, const double* buffer, size_t count);

/* The scene's monitors: how many, a name, its columns ("u_x" for a point, "u_x[3]" for a
 * line's 4th sample; as in run.h5). */
size_t htmsph_monitor_count(const htmsph_sim* sim);
const char* htmsph_monitor_name(const htmsph_sim* sim, size_t monitor);
size_t htmsph_monitor_columns(const htmsph_sim* sim, size_t monitor);
const char* htmsph_monitor_column(const htmsph_sim* sim, size_t monitor, size_t column);
/* The monitor's columns sampled from the current state (as the run samples them) into
 * `values` (`count` >= its columns). */
int htmsph_monitor_sample(htmsph_sim* sim, const char* monitor, double* values, size_t count);
/* The monitor's recorded table once the run has finished: *rows rows of time, step, then
 * its columns, copied into `values` when it holds rows x (2 + columns) doubles; with
 * `values` NULL only *rows is set. */
int htmsph_monitor_table(htmsph_sim* sim, const char* monitor, double* values, size_t count,
                         size_t* rows);

#ifdef __cplusplus
}
#endif

#endif /* HTMSPH_CAPI_H */
