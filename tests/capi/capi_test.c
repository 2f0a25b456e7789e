/* The C API from a C11 program: bad input gives a code and a message, a run stepped and paused
 * equals an uninterrupted one bit for bit, fields are read and written in place, monitors are
 * read, and a handle destroyed mid-run leaves a checkpoint.
 *
 *   capi_test SCENE.toml OUT_BASE     (SCENE: tests/data/small_block.toml, 120 steps)
 *
 * The runs add gravity, so that the block settles on its fixed base and u and sigma move. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <htmsph/htmsph.h>

static int failures = 0;

#define CHECK(cond)                                                               \
  do {                                                                            \
    if (!(cond)) {                                                                \
      fprintf(stderr, "%s:%d: CHECK failed: %s (last error: %s)\n", __FILE__,    \
              __LINE__, #cond, htmsph_last_error());                              \
      ++failures;                                                                 \
    }                                                                             \
  } while (0)

static char out_base[1024];
static const char* gravity[] = {"physics.gravity=[0, -9.81]"};

static htmsph_options options_for(const char* name, int threads) {
  static char dirs[8][1100];
  static int next = 0;
  char* d = dirs[next++ % 8];
  snprintf(d, sizeof dirs[0], "%s/%s", out_base, name);
  htmsph_options o;
  o.out_dir = d;
  o.threads = threads;
  o.log = 0;
  return o;
}

static double* read_all(htmsph_sim* sim, const char* field, size_t* count) {
  htmsph_field f;
  if (htmsph_get_field(sim, field, &f) != HTMSPH_OK) return NULL;
  *count = f.length * (size_t)f.components;
  double* buf = malloc(*count * sizeof(double));
  if (htmsph_read_field(sim, field, buf, *count) != HTMSPH_OK) {
    free(buf);
    return NULL;
  }
  return buf;
}

static void bad_input(const char* scene_path) {
  htmsph_sim* sim = (htmsph_sim*)1;
  /* A scene with a key the format does not know. */
  const char* text = "[domain]\nwidht = 1.0\n";
  int rc = htmsph_create_from_string(text, "bad.toml", NULL, 0, NULL, &sim);
  CHECK(rc == HTMSPH_ERR_SCENE);
  CHECK(sim == NULL);
  CHECK(htmsph_last_error_code() == HTMSPH_ERR_SCENE);
  CHECK(strstr(htmsph_last_error(), "bad.toml:2") != NULL);
  CHECK(strstr(htmsph_last_error(), "widht") != NULL);
  printf("bad scene: %d %s\n", rc, htmsph_last_error());

  /* A bad override names --set and the key. */
  const char* overrides[] = {"discretisation.spacing=\"-1 m\""};
  rc = htmsph_create_from_file(scene_path, overrides, 1, NULL, &sim);
  CHECK(rc == HTMSPH_ERR_SCENE);
  CHECK(sim == NULL);
  CHECK(strstr(htmsph_last_error(), "discretisation.spacing") != NULL);
  printf("bad override: %d %s\n", rc, htmsph_last_error());

  rc = htmsph_create_from_file("/nonexistent/scene.toml", NULL, 0, NULL, &sim);
  CHECK(rc == HTMSPH_ERR_SCENE);
  CHECK(strlen(htmsph_last_error()) > 0);
  printf("missing file: %d %s\n", rc, htmsph_last_error());

  CHECK(htmsph_create_from_string(NULL, NULL, NULL, 0, NULL, &sim) == HTMSPH_ERR_ARGUMENT);
  CHECK(htmsph_step(NULL, 1) == HTMSPH_ERR_ARGUMENT);
  htmsph_destroy(NULL);
}

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: capi_test SCENE.toml OUT_BASE\n");
    return 2;
  }
  const char* scene = argv[1];
  snprintf(out_base, sizeof out_base, "%s", argv[2]);
  printf("htmsph %s (%s)\n", htmsph_version(), htmsph_git_revision());
  bad_input(scene);

  /* The reference: the whole run at once, on 1 thread. */
  htmsph_options o = options_for("whole", 1);
  htmsph_sim* ref = NULL;
  CHECK(htmsph_create_from_file(scene, gravity, 1, &o, &ref) == HTMSPH_OK);
  if (ref == NULL) return 1;
  const size_t n = htmsph_particle_count(ref);
  CHECK(n == 200);
  CHECK(htmsph_run(ref) == HTMSPH_OK);
  CHECK(htmsph_finished(ref) == 1);
  CHECK(htmsph_step_count(ref) == 120);
  size_t nu = 0, nT = 0, ns = 0;
  double* ref_u = read_all(ref, "u", &nu);
  double* ref_T = read_all(ref, "T", &nT);
  double* ref_s = read_all(ref, "sigma", &ns);
  CHECK(ref_u != NULL && nu == 2 * n);
  CHECK(ref_T != NULL && nT == n);
  CHECK(ref_s != NULL && ns == 4 * n);
  CHECK(htmsph_step(ref, 1) == HTMSPH_ERR_STATE); /* the run has ended */

  /* Monitors: the table of the finished run (centre every 10 steps: 0, 10, ..., 120). */
  CHECK(htmsph_monitor_count(ref) == 2);
  CHECK(strcmp(htmsph_monitor_name(ref, 0), "centre") == 0);
  CHECK(htmsph_monitor_columns(ref, 0) == 3);
  CHECK(strcmp(htmsph_monitor_column(ref, 0, 2), "T") == 0);
  CHECK(htmsph_monitor_columns(ref, 1) == 5);
  size_t rows = 0;
  CHECK(htmsph_monitor_table(ref, "centre", NULL, 0, &rows) == HTMSPH_OK);
  CHECK(rows == 13);
  double table[13 * 5];
  CHECK(htmsph_monitor_table(ref, "centre", table, 13 * 5, &rows) == HTMSPH_OK);
  CHECK(table[0] == 0.0 && table[1] == 0.0);
  CHECK(table[12 * 5 + 1] == 120.0);
  double centre[3];
  CHECK(htmsph_monitor_sample(ref, "centre", centre, 3) == HTMSPH_OK);
  CHECK(centre[2] == table[12 * 5 + 4]); /* the last row holds the final state */
  CHECK(htmsph_monitor_sample(ref, "nowhere", centre, 3) == HTMSPH_ERR_ARGUMENT);
  CHECK(strstr(htmsph_last_error(), "centre") != NULL);
  printf("monitor centre: %zu rows, final T %.6f degC\n", rows, centre[2]);
  htmsph_destroy(ref);

  /* The same scene stepped: 37 steps, to a time, then to the end, on 2 threads. */
  o = options_for("stepped", 2);
  htmsph_sim* sim = NULL;
  CHECK(htmsph_create_from_file(scene, gravity, 1, &o, &sim) == HTMSPH_OK);
  if (sim == NULL) return 1;
  htmsph_field T;
  CHECK(htmsph_get_field(sim, "T", &T) == HTMSPH_OK);
  CHECK(T.length == n && T.components == 1 && T.component[0] != NULL && T.component[1] == NULL);
  CHECK(T.component[0][0] == 200.0); /* the initial temperature */
  CHECK(htmsph_monitor_table(sim, "centre", NULL, 0, &rows) == HTMSPH_ERR_STATE);
  CHECK(htmsph_step(sim, 37) == HTMSPH_OK);
  CHECK(htmsph_step_count(sim) == 37);
  const double t37 = htmsph_time(sim);
  CHECK(t37 > 0);
  CHECK(htmsph_run_to(sim, 2.5 * t37) == HTMSPH_OK);
  CHECK(htmsph_time(sim) >= 2.5 * t37 * (1 - 1e-12));
  CHECK(htmsph_step_count(sim) >= 92 && htmsph_step_count(sim) <= 93);
  printf("stepped: 37 steps to t = %.9g s, run_to(%.9g s) -> step %lld\n", t37, 2.5 * t37,
         (long long)htmsph_step_count(sim));
  CHECK(htmsph_finished(sim) == 0);
  CHECK(htmsph_run(sim) == HTMSPH_OK);
  CHECK(htmsph_finished(sim) == 1);
  size_t mu = 0, mT = 0, ms = 0;
  double* u = read_all(sim, "u", &mu);
  double* t = read_all(sim, "T", &mT);
  double* s = read_all(sim, "sigma", &ms);
  CHECK(u != NULL && mu == nu && memcmp(u, ref_u, nu * sizeof(double)) == 0);
  CHECK(t != NULL && mT == nT && memcmp(t, ref_T, nT * sizeof(double)) == 0);
  CHECK(s != NULL && ms == ns && memcmp(s, ref_s, ns * sizeof(double)) == 0);
  /* In place: the field view reads the same memory as the copy. */
  CHECK(htmsph_get_field(sim, "u", &T) == HTMSPH_OK);
  CHECK(T.components == 2 && T.component[1][7] == u[7 * 2 + 1]);
  /* one block: component c at component[0] + c * length (a column-major n x 2 array) */
  CHECK(T.component[1] == T.component[0] + T.length);
  htmsph_field sig;
  CHECK(htmsph_get_field(sim, "sigma", &sig) == HTMSPH_OK);
  CHECK(sig.components == 4 && sig.component[3] == sig.component[0] + 3 * sig.length);
  CHECK(sig.component[3][5] == s[5 * 4 + 3]);
  double umax = 0;
  for (size_t i = 0; i < nu; ++i) umax = fmax(umax, fabs(u[i]));
  CHECK(umax > 0);
  printf("stepped run equals the whole run bitwise (u, T, sigma); max |u| = %.6e m\n", umax);
  free(u);
  free(t);
  free(s);

  /* Fields: unknown, not held by the physics, short buffers. */
  CHECK(htmsph_get_field(sim, "temperature", &T) == HTMSPH_ERR_ARGUMENT);
  CHECK(strstr(htmsph_last_error(), "allowed") != NULL);
  CHECK(htmsph_get_field(sim, "p", &T) == HTMSPH_ERR_ARGUMENT); /* no seepage */
  CHECK(strstr(htmsph_last_error(), "not held") != NULL);
  double small[3];
  CHECK(htmsph_read_field(sim, "u", small, 3) == HTMSPH_ERR_ARGUMENT);
  htmsph_destroy(sim);

  /* Writing a field between steps changes what the next step starts from. */
  o = options_for("written", 1);
  CHECK(htmsph_create_from_file(scene, gravity, 1, &o, &sim) == HTMSPH_OK);
  if (sim == NULL) return 1;
  CHECK(htmsph_step(sim, 10) == HTMSPH_OK);
  double* hot = malloc(n * sizeof(double));
  for (size_t i = 0; i < n; ++i) hot[i] = 500.0;
  CHECK(htmsph_write_field(sim, "T", hot, n) == HTMSPH_OK);
  CHECK(htmsph_get_field(sim, "T", &T) == HTMSPH_OK && T.component[0][n / 2] == 500.0);
  CHECK(htmsph_run(sim) == HTMSPH_OK);
  double* t_hot = read_all(sim, "T", &mT);
  double hotter = 0;
  for (size_t i = 0; i < n; ++i) hotter = fmax(hotter, t_hot[i] - ref_T[i]);
  CHECK(hotter > 1.0);
  printf("T written to 500 degC at step 10: final T up to %.3f K above the reference\n", hotter);
  free(hot);
  free(t_hot);
  htmsph_destroy(sim);

  /* Destroyed mid-run: a stop request, which leaves a checkpoint to resume from. */
  o = options_for("destroyed", 1);
  CHECK(htmsph_create_from_file(scene, NULL, 0, &o, &sim) == HTMSPH_OK);
  if (sim == NULL) return 1;
  CHECK(htmsph_step(sim, 30) == HTMSPH_OK);
  htmsph_destroy(sim);
  char dir[1200];
  snprintf(dir, sizeof dir, "%s/checkpoints", o.out_dir);
  DIR* d = opendir(dir);
  int found = 0;
  if (d != NULL) {
    struct dirent* e;
    while ((e = readdir(d)) != NULL) found += e->d_name[0] != '.';
    closedir(d);
  }
  CHECK(found >= 1);

  free(ref_u);
  free(ref_T);
  free(ref_s);
  if (failures > 0) {
    fprintf(stderr, "%d checks failed\n", failures);
    return 1;
  }
  printf("all checks passed\n");
  return 0;
}
