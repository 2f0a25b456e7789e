#pragma once
// The pieces of the sweep runner that the one-machine runner (sweep_run.cpp) and the MPI
// runner (sweep_mpi.cpp) share: a case run and committed on any rank, and the ledger that
// rank 0 (or the one machine) keeps of every case. Internal to engine/sweep.
#include <atomic>
#include <cstddef>
#include <exception>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "engine/sweep/summary.hpp"
#include "engine/sweep/sweep_file.hpp"
#include "engine/sweep/sweep_run.hpp"

namespace htmsph::sweep::detail {

/// The lock that keeps two sweeps out of one DIR (flock on DIR/`name`, ".lock" or a shard's
/// ".lock-shard-I-of-N"); released when the process ends, however it ends.
class DirLock {
 public:
  explicit DirLock(const std::filesystem::path& dir, const std::string& name = ".lock");
  ~DirLock();
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  int fd_ = -1;
};

/// What a worker needs to run one case (what rank 0 sends another rank).
struct CaseJob {
  std::size_t index = 0;
  std::string id;
  std::filesystem::path scene;          // the base scene
  std::vector<std::string> overrides;   // --set, in order
  std::string resolved_scene;           // written to scene.toml
  std::optional<double> timeout;        // s
};

CaseJob job_of(const SweepSpec& spec, const Case& c);

/// How a case ended, where.
struct CaseOutcome {
  std::size_t index = 0;
  CaseRecord record;            // status, wall_s, error (figures: read by the ledger)
  int exit_code = 0, signal = 0;
  int threads = 1;
  bool interrupted = false;     // stopped by SIGINT / SIGTERM: not committed, reruns later
  int rank = 0;
  std::string host;
};

/// This machine's name (gethostname).
std::string host_name();

/// Run one case's child process into OUT/cases/ID.partial and commit it to OUT/cases/ID
/// (case.toml, then one rename), unless it was stopped by a signal. With `link_reuse` the
/// case reads and writes its links in OUT/links. Throws SweepError: a folder that cannot be
/// written, a process that cannot be started.
CaseOutcome run_case(const CaseJob& job, const SweepOptions& options, int threads, int rank);

/// The start of a sweep in DIR, under its lock: DIR/cases created, DIR/sweep.toml written,
/// what a killed sweep left removed, finished cases' records read (their figures too).
/// Returns the indices of the cases to run. Throws SweepError (another sweep's cases).
/// A shard touches only its own cases (and leaves the link cache's temporaries, which
/// another shard may be writing); a merge reads every case and removes nothing.
std::vector<std::size_t> scan_cases(const SweepSpec& spec, const std::vector<Case>& cases,
                                    const SweepOptions& options, SweepReport& report);

/// Rank 0's account of the sweep: hands out the pending cases in order, records each case
/// as it ends (figures read from its folder, the summary rewritten, a line in the log), and
/// stops handing out after a failure of the sweep itself or an interrupted case. Thread-safe.
class Ledger {
 public:
  Ledger(const SweepSpec& spec, const std::vector<Case>& cases, const SweepOptions& options, SweepReport& report,
         std::vector<std::size_t> pending, const SummaryMeta& meta, bool name_ranks);
  /// The next case to run; nullopt when all are handed out or the sweep stops.
  std::optional<std::size_t> next();
  void ended(const CaseOutcome& outcome);
  void failed(std::exception_ptr error);
  [[nodiscard]] std::size_t pending() const { return pending_.size(); }
  /// After every worker is done: rethrows a failure, throws SweepError for an interrupted
  /// case, else counts the cases and writes the last summary.
  void finish();

 private:
  const SweepSpec& spec_;
  const std::vector<Case>& cases_;
  const SweepOptions& options_;
  SweepReport& report_;
  std::vector<std::size_t> pending_;
  SummaryMeta meta_;
  bool name_ranks_;
  std::mutex mutex_;
  std::size_t next_ = 0;
  std::size_t ended_ = 0;
  bool stop_ = false;
  std::exception_ptr failure_;
  std::string interrupted_;
};

}  // namespace htmsph::sweep::detail
