#pragma once
// Running a sweep on one machine (docs/SWEEP.md): every case in a child process
// (`htmsph run BASE --set ...`), `jobs` at a time with `threads` each, into
// DIR/cases/ID.partial, renamed to DIR/cases/ID once its case.toml (status, wall time,
// error) is written; a restarted sweep skips the cases whose folder exists and reruns the
// rest. DIR/sweep.csv and DIR/sweep.h5 are rewritten (atomically) as cases finish.
//
// Why child processes: a case that crashes hard (a signal, an abort, memory exhausted) or
// hangs (the sweep's timeout) takes only itself down and is recorded as such; each case has
// its own oneTBB thread limit (Simulation::run caps threads process-wide); the case's
// progress and messages go to its own log. Cases that share a discretisation share its
// links through a cache in DIR/links (engine/sweep/link_cache.hpp). Under mpirun the same
// cases are spread over ranks (engine/sweep/sweep_mpi.hpp).
#include <cstddef>
#include <filesystem>
#include <string>
#include <iosfwd>
#include <vector>

#include "engine/sweep/summary.hpp"
#include "engine/sweep/sweep_file.hpp"

namespace htmsph::sweep {

struct SweepOptions {
  std::filesystem::path out_dir = "out/sweep";
  int jobs = 0;                        // concurrent cases; 0: from the cores and threads
  int threads = 0;                     // threads per case; 0: cores / jobs
  int cores = 0;                       // 0: the cores this process may use
  std::filesystem::path executable;    // the htmsph binary that runs one case
  bool retry_failed = false;           // rerun recorded failures too (not only unfinished cases)
  bool link_reuse = true;              // cases read / write their links in DIR/links
  std::ostream* log = nullptr;         // a line per case; nullptr: silent
  // A job array's part (--shard I/N): only the cases whose index % shards == shard, under
  // their own lock, with their summary in DIR/shards/I-of-N; shards share DIR/cases.
  int shard = 0, shards = 1;
  bool merge = false;  // --merge: run nothing; DIR/sweep.csv and sweep.h5 from DIR/cases
};

/// "I-of-N": a shard's name in its lock, temporaries and summary folder.
std::string shard_label(const SweepOptions& options);

/// Where the sweep's summary goes: DIR, or DIR/shards/I-of-N for a shard.
std::filesystem::path summary_dir(const SweepOptions& options);

/// Concurrent cases and threads per case.
struct WorkerPlan {
  int jobs = 1;
  int threads = 1;
};

/// jobs x threads within `cores`, for `pending` cases (0 and 0: one thread per case, as
/// many cases as cores). Throws SweepError (bad input) when jobs x threads exceeds the cores.
WorkerPlan plan_workers(int jobs, int threads, int cores, std::size_t pending);

/// The cores this process may run on (its CPU affinity).
int available_cores();

struct SweepReport {
  std::size_t cases = 0;     // in the sweep
  std::size_t skipped = 0;   // finished before this invocation
  std::size_t ran = 0;       // run now
  std::size_t done = 0;      // ended well, all told
  std::size_t failed = 0;    // ended otherwise (failed, crashed, timeout), all told
  WorkerPlan workers;
  double wall_seconds = 0;
  std::vector<CaseRecord> records;  // one per case
};

/// Run the cases of `spec` (expanded and resolved: resolve_cases) that DIR does not hold
/// finished. Throws SweepError: DIR in use by another sweep, DIR holding cases of a
/// different sweep (bad input), a folder that cannot be written.
SweepReport run_sweep(const SweepSpec& spec, const std::vector<Case>& cases, const SweepOptions& options);

}  // namespace htmsph::sweep
