#pragma once
// The summary of a sweep: the figures each [[summary]] names, read from a finished case's
// run directory, and the table of every case (DIR/sweep.csv, DIR/sweep.h5):
//   case, status, one column per axis (its key; "KEY [UNIT]" in the CSV where the values
//   carry a unit), wall_s, one column per summary, error
// sweep.h5:
//   /meta     attributes sweep_path, sweep_text, scene_path, title, version, git_revision
//             (strings), cases, jobs, threads (per rank), ranks (int64), columns
//             (newline-joined)
//   /table/<column>  one dataset per column, in CSV order, one value per case: float64 (NaN
//             where there is none) or variable-length UTF-8 strings; attributes kind
//             ("case", "parameter", "summary"), unit (parameters with a unit) and source
//             (summaries: where the figure comes from)
// Not thread-safe: the sweep runner calls these from one thread at a time (HDF5 inside).
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "engine/sweep/sweep_file.hpp"

namespace htmsph::sweep {

/// What is known of one case.
struct CaseRecord {
  std::string status;            // "done", "failed", "crashed", "timeout"; "" not run yet
  double wall_s = std::numeric_limits<double>::quiet_NaN();
  std::string error;             // why it failed, or a summary figure that could not be read
  std::vector<double> figures;   // one per summary; NaN where there is none
};

/// The summary figures of a finished case from its run directory (run.h5, monitors/*.csv).
/// A figure that cannot be read is NaN; the reason is appended to `problems`.
std::vector<double> case_figures(const std::vector<Summary>& summaries,
                                 const std::filesystem::path& run_dir, std::string& problems);

struct SummaryMeta {
  int jobs = 1, threads = 1;  // per rank
  int ranks = 1;              // MPI ranks that ran cases (1: one machine, no MPI)
};

/// The text of sweep.csv.
std::string summary_csv(const SweepSpec& spec, const std::vector<Case>& cases,
                        const std::vector<CaseRecord>& records);

/// Write DIR/sweep.csv and DIR/sweep.h5, each atomically (temporary file, then rename).
/// Throws SweepError naming the file.
void write_summary(const SweepSpec& spec, const std::vector<Case>& cases,
                   const std::vector<CaseRecord>& records, const std::filesystem::path& dir,
                   const SummaryMeta& meta);

}  // namespace htmsph::sweep
