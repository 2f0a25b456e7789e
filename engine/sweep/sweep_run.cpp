// The sweep runner: resume scan, the lock on DIR, workers that run one child process per
// case, the case folder committed by one rename, the summary rewritten as cases end.
#include "engine/sweep/sweep_run.hpp"

#include <fcntl.h>
#include <sched.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <toml++/toml.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <ostream>
#include <sstream>
#include <string_view>
#include <thread>

#include "engine/sweep/files.hpp"
#include "engine/sweep/sweep_mpi.hpp"
#include "engine/sweep/sweep_parts.hpp"

namespace htmsph::sweep {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

bool finished_ok(const std::string& status) { return status == "done"; }

/// `htmsph run`'s exit code for a run stopped by SIGINT or SIGTERM (after its checkpoint).
constexpr int stopped_by_signal = 3;

std::string record_text(const CaseRecord& r, int exit_code, int signal, int threads, int rank,
                        const std::string& host) {
  toml::table t;
  t.insert("status", r.status);
  t.insert("exit_code", exit_code);
  t.insert("signal", signal);
  t.insert("wall_s", r.wall_s);
  t.insert("threads", threads);
  t.insert("rank", rank);
  t.insert("host", host);
  t.insert("error", r.error);
  std::ostringstream os;
  os << "# htmsph sweep: how this case ended; the folder is renamed into place only after this\n"
        "# file is written, so a folder DIR/cases/ID is always a finished case\n"
     << t << '\n';
  return os.str();
}

/// A finished case's record from its case.toml; false when there is none or it is damaged.
bool read_record(const fs::path& file, CaseRecord& r) {
  std::string text;
  if (!read_text(file, text)) return false;
  try {
    const toml::table t = toml::parse(text, file.string());
    const auto status = t["status"].value<std::string>();
    if (!status || status->empty()) return false;
    r.status = *status;
    r.wall_s = t["wall_s"].value<double>().value_or(std::numeric_limits<double>::quiet_NaN());
    r.error = t["error"].value<std::string>().value_or("");
    return true;
  } catch (const toml::parse_error&) {
    return false;
  }
}

/// The line of a case's log that says why it stopped: the last "htmsph: ..." or
/// "htmsph run: ..." line, else the last non-empty one.
std::string error_from_log(const fs::path& log) {
  std::string text;
  if (!read_text(log, text)) return "no log";
  std::istringstream in(text);
  std::string line, last, last_htmsph;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.rfind("htmsph: ", 0) == 0 || line.rfind("htmsph run: ", 0) == 0) last_htmsph = line;
  }
  std::string out = last_htmsph.empty() ? last : last_htmsph;
  if (out.size() > 600) out = out.substr(0, 597) + "...";
  return out.empty() ? "no message (empty log)" : out;
}

std::string seconds_text(double s) {
  std::ostringstream os;
  os.precision(3);
  os << s;
  return os.str();
}

/// Run one case's child process into `partial`, wait for it (or its timeout).
CaseRecord run_child(const detail::CaseJob& c, const SweepOptions& opt, int threads, const fs::path& partial,
                     int& exit_code, int& signal) {
  CaseRecord r;
  fs::create_directories(partial);
  write_file_atomic(partial / "scene.toml", c.resolved_scene);
  std::vector<std::string> args{opt.executable.string(), "run", c.scene.string(), "--out", partial.string(),
                                "--threads", std::to_string(threads)};
  if (opt.link_reuse) {
    args.emplace_back("--link-cache");
    args.push_back((opt.out_dir / "links").string());
  }
  for (const auto& o : c.overrides) {
    args.emplace_back("--set");
    args.push_back(o);
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // A case is one process, not a rank: without the launcher's rank variables (which
  // `htmsph run` refuses to start under) when the sweep itself runs under mpirun.
  std::vector<char*> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view v(*e);
    bool rank_variable = false;
    for (const std::string_view name :
         {"OMPI_COMM_WORLD_SIZE=", "OMPI_COMM_WORLD_RANK=", "PMI_SIZE=", "PMI_RANK="}) {
      rank_variable = rank_variable || v.starts_with(name);
    }
    if (!rank_variable) env.push_back(*e);
  }
  env.push_back(nullptr);
  const fs::path log_path = partial / "log.txt";
  const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log < 0) throw SweepError(log_path.string() + ": cannot create: " + std::strerror(errno), false);
  static const char exec_failed[] = "htmsph: cannot start the case's htmsph process (exec failed)\n";
  const pid_t parent = ::getpid();
  const auto start = Clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // the child: only async-signal-safe calls until exec
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // dies with the sweep, however the sweep ends
    if (::getppid() != parent) ::_exit(127);
    ::dup2(log, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, STDIN_FILENO);
    // no other descriptor of the sweep (an HDF5 file another worker has open) lives on in the case
    if (::close_range(3, ~0u, 0) != 0) {
      for (int fd = 3; fd < 4096; ++fd) ::close(fd);
    }
    ::execve(argv[0], argv.data(), env.data());
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, exec_failed, sizeof exec_failed - 1);
    ::_exit(127);
  }
  ::close(log);
  if (pid < 0) throw SweepError(std::string("cannot start a process for case ") + c.id + ": " + std::strerror(errno), false);
  int st = 0;
  bool timed_out = false;
  for (;;) {
    const pid_t w = ::waitpid(pid, &st, c.timeout ? WNOHANG : 0);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) throw SweepError(std::string("waiting for case ") + c.id + ": " + std::strerror(errno), false);
    if (w == 0) {
      const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
      if (!timed_out && elapsed > *c.timeout) {
        ::kill(pid, SIGKILL);
        timed_out = true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  r.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  signal = WIFSIGNALED(st) ? WTERMSIG(st) : 0;
  if (timed_out) {
    r.status = "timeout";
    r.error = "stopped after the sweep's timeout of " + seconds_text(*c.timeout) + " s";
  } else if (exit_code == 0) {
    r.status = "done";
  } else if (signal != 0) {
    r.status = "crashed";
    r.error = "killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + "); last output: " +
              error_from_log(log_path);
  } else {
    r.status = "failed";
    r.error = "exit code " + std::to_string(exit_code) + ": " + error_from_log(log_path);
  }
  return r;
}

/// Commit a finished case: case.toml into the partial folder, then one rename into place.
void commit(const fs::path& partial, const fs::path& dir, const detail::CaseOutcome& o) {
  write_file_atomic(partial / "case.toml", record_text(o.record, o.exit_code, o.signal, o.threads, o.rank, o.host));
  fs::path old = dir;
  old += ".old";
  std::error_code ec;
  fs::remove_all(old, ec);
  if (fs::exists(dir)) fs::rename(dir, old);  // a failure being retried
  fs::rename(partial, dir);
  sync_path(dir.parent_path());
  fs::remove_all(old, ec);
}

}  // namespace

int available_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  const unsigned h = std::thread::hardware_concurrency();
  return h > 0 ? static_cast<int>(h) : 1;
}

WorkerPlan plan_workers(int jobs, int threads, int cores, std::size_t pending) {
  cores = std::max(cores, 1);
  const int want = static_cast<int>(std::min<std::size_t>(std::max<std::size_t>(pending, 1), 1u << 20));
  const std::string machine = std::to_string(cores) + " core" + (cores == 1 ? "" : "s") + " of this machine";
  if (jobs > 0 && threads > 0 && static_cast<long>(jobs) * threads > cores) {
    throw SweepError("--jobs " + std::to_string(jobs) + " x --threads " + std::to_string(threads) + " = " +
                         std::to_string(static_cast<long>(jobs) * threads) + " threads, more than the " + machine +
                         "; allowed jobs x threads <= " + std::to_string(cores),
                     true);
  }
  if (jobs > cores) {
    throw SweepError("--jobs " + std::to_string(jobs) + ": more concurrent cases than the " + machine +
                         "; allowed --jobs from 1 to " + std::to_string(cores),
                     true);
  }
  if (threads > cores) {
    throw SweepError("--threads " + std::to_string(threads) + ": more threads per case than the " + machine +
                         "; allowed --threads from 1 to " + std::to_string(cores),
                     true);
  }
  WorkerPlan p;
  if (jobs > 0 && threads > 0) {
    p = {std::min(jobs, want), threads};
  } else if (jobs > 0) {
    p.jobs = std::min(jobs, want);
    p.threads = std::max(1, cores / p.jobs);
  } else if (threads > 0) {
    p.threads = threads;
    p.jobs = std::max(1, std::min(cores / threads, want));
  } else {
    p.jobs = std::min(cores, want);
    p.threads = std::max(1, cores / p.jobs);
  }
  return p;
}

namespace detail {

DirLock::DirLock(const fs::path& dir, const std::string& name) {
  const fs::path path = dir / name;
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw SweepError(path.string() + ": cannot create the lock file: " + std::strerror(errno), false);
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    std::string holder;
    read_text(path, holder);
    ::close(fd_);
    throw SweepError(dir.string() + ": in use by another htmsph sweep (process " +
                         (holder.empty() ? std::string("?") : holder.substr(0, holder.find('\n'))) +
                         "); allowed: one sweep per --out folder at a time",
                     true);
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t n = ::pwrite(fd_, pid.data(), pid.size(), 0);
  }
}

DirLock::~DirLock() { ::close(fd_); }

CaseJob job_of(const SweepSpec& spec, const Case& c) {
  return CaseJob{c.index, c.id, spec.scene, c.overrides, c.resolved_scene, spec.timeout};
}

std::string host_name() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) return "?";
  return host;
}

CaseOutcome run_case(const CaseJob& job, const SweepOptions& opt, int threads, int rank) {
  const fs::path dir = opt.out_dir / "cases" / job.id;
  fs::path partial = dir;
  partial += ".partial";
  CaseOutcome o;
  o.index = job.index;
  o.threads = threads;
  o.rank = rank;
  o.host = host_name();
  o.record = run_child(job, opt, threads, partial, o.exit_code, o.signal);
  if (o.exit_code == stopped_by_signal) {  // someone stopped it (SIGINT, SIGTERM): not a result
    o.interrupted = true;
    return o;
  }
  commit(partial, dir, o);
  return o;
}

std::vector<std::size_t> scan_cases(const SweepSpec& spec, const std::vector<Case>& cases, const SweepOptions& opt,
                                    SweepReport& report) {
  const fs::path cases_dir = opt.out_dir / "cases";
  std::error_code ec;
  const bool sharded = opt.shards > 1;
  // Shards start at once: each writes the same text through a temporary of its own.
  write_file_atomic(opt.out_dir / "sweep.toml", spec.text,
                    sharded ? ".tmp-shard-" + shard_label(opt) : std::string(".tmp"));
  // temporaries of link cache files whose writer was killed (not while shards may write)
  if (!sharded && !opt.merge && fs::is_directory(opt.out_dir / "links", ec)) {
    for (const auto& e : fs::directory_iterator(opt.out_dir / "links", ec)) {
      if (e.path().filename().string().find(".links.tmp.") != std::string::npos) fs::remove(e.path(), ec);
    }
  }
  report.cases = cases.size();
  report.records.assign(cases.size(), CaseRecord{});
  std::vector<std::size_t> pending;
  for (const Case& c : cases) {
    const fs::path dir = cases_dir / c.id;
    CaseRecord& r = report.records[c.index];
    r.figures.assign(spec.summaries.size(), std::numeric_limits<double>::quiet_NaN());
    if (sharded && c.index % static_cast<std::size_t>(opt.shards) != static_cast<std::size_t>(opt.shard)) {
      continue;  // another shard's case
    }
    for (const char* leftover : {".partial", ".old"}) {
      if (opt.merge) break;  // a shard may be running it
      fs::path p = dir;
      p += leftover;
      fs::remove_all(p, ec);  // what a killed sweep left half-written
    }
    if (fs::exists(dir) && read_record(dir / "case.toml", r)) {
      std::string stored;
      if (!read_text(dir / "scene.toml", stored) || stored != c.resolved_scene) {
        throw SweepError(dir.string() + " holds a case of another sweep: its scene.toml differs from case " + c.id +
                             " of " + spec.file.string() +
                             " (the sweep or its base scene changed); allowed: the --out folder of this "
                             "sweep's results, or a new one",
                         true);
      }
      if (opt.merge || !(opt.retry_failed && !finished_ok(r.status))) {
        ++report.skipped;
        if (finished_ok(r.status)) {
          std::string problems;
          r.figures = case_figures(spec.summaries, dir, problems);
          r.error = problems;
        }
        continue;
      }
    } else if (fs::exists(dir) && !opt.merge) {
      fs::remove_all(dir, ec);  // not a case this runner committed
    }
    r = CaseRecord{};
    r.figures.assign(spec.summaries.size(), std::numeric_limits<double>::quiet_NaN());
    if (opt.merge) continue;  // not run (yet): an empty row
    pending.push_back(c.index);
  }
  return pending;
}

Ledger::Ledger(const SweepSpec& spec, const std::vector<Case>& cases, const SweepOptions& options,
               SweepReport& report, std::vector<std::size_t> pending, const SummaryMeta& meta, bool name_ranks)
    : spec_(spec),
      cases_(cases),
      options_(options),
      report_(report),
      pending_(std::move(pending)),
      meta_(meta),
      name_ranks_(name_ranks) {
  write_summary(spec_, cases_, report_.records, summary_dir(options_), meta_);
}

std::optional<std::size_t> Ledger::next() {
  const std::lock_guard<std::mutex> hold(mutex_);
  if (stop_ || next_ >= pending_.size()) return std::nullopt;
  return pending_[next_++];
}

void Ledger::ended(const CaseOutcome& o) {
  const std::lock_guard<std::mutex> hold(mutex_);
  const Case& c = cases_[o.index];
  if (o.interrupted) {
    if (interrupted_.empty()) interrupted_ = c.id;
    stop_ = true;
    return;
  }
  CaseRecord r = o.record;
  r.figures.assign(spec_.summaries.size(), std::numeric_limits<double>::quiet_NaN());
  if (finished_ok(r.status)) {
    std::string problems;
    r.figures = case_figures(spec_.summaries, options_.out_dir / "cases" / c.id, problems);
    r.error = problems;
  }
  report_.records[c.index] = r;
  ++ended_;
  write_summary(spec_, cases_, report_.records, summary_dir(options_), meta_);
  if (options_.log) {
    *options_.log << "case " << c.id << " " << r.status << " in " << seconds_text(r.wall_s) << " s"
                  << (name_ranks_ ? " on rank " + std::to_string(o.rank) + " (" + o.host + ")" : std::string())
                  << " [" << ended_ << "/" << pending_.size() << "]" << (r.error.empty() ? "" : ": " + r.error)
                  << "\n";
    options_.log->flush();
  }
}

void Ledger::failed(std::exception_ptr error) {
  const std::lock_guard<std::mutex> hold(mutex_);
  if (!failure_) failure_ = std::move(error);
  stop_ = true;
}

void Ledger::finish() {
  if (failure_) std::rethrow_exception(failure_);
  if (!interrupted_.empty()) {
    write_summary(spec_, cases_, report_.records, summary_dir(options_), meta_);
    throw SweepError("case " + interrupted_ + " was stopped by a signal (exit code 3); the sweep stopped with it. "
                         "Its folder stays unfinished: run the sweep again with the same --out to go on",
                     false);
  }
  report_.ran = ended_;
  report_.done = report_.failed = 0;
  for (const CaseRecord& r : report_.records) {
    if (finished_ok(r.status)) {
      ++report_.done;
    } else if (!r.status.empty()) {
      ++report_.failed;
    }
  }
  write_summary(spec_, cases_, report_.records, summary_dir(options_), meta_);
}

}  // namespace detail

std::string shard_label(const SweepOptions& options) {
  return std::to_string(options.shard) + "-of-" + std::to_string(options.shards);
}

fs::path summary_dir(const SweepOptions& options) {
  if (options.shards <= 1) return options.out_dir;
  return options.out_dir / "shards" / shard_label(options);
}

SweepReport run_sweep(const SweepSpec& spec, const std::vector<Case>& cases, const SweepOptions& opt) {
  const auto start = Clock::now();
  if (::access(opt.executable.c_str(), X_OK) != 0) {
    throw SweepError(opt.executable.string() + ": cannot run the cases with it (not an executable file)", false);
  }
  std::error_code ec;
  fs::create_directories(opt.out_dir / "cases", ec);
  if (ec) throw SweepError((opt.out_dir / "cases").string() + ": cannot create: " + ec.message(), false);
  const bool sharded = opt.shards > 1;
  const std::string shard_name = shard_label(opt);
  const detail::DirLock lock(opt.out_dir, sharded ? ".lock-shard-" + shard_name : ".lock");
  fs::create_directories(summary_dir(opt), ec);
  if (ec) throw SweepError(summary_dir(opt).string() + ": cannot create: " + ec.message(), false);
  SweepReport report;
  std::vector<std::size_t> pending = detail::scan_cases(spec, cases, opt, report);
  report.workers = plan_workers(opt.jobs, opt.threads, opt.cores > 0 ? opt.cores : available_cores(), pending.size());
  if (opt.log && opt.merge) {
    *opt.log << "sweep " << spec.file.string() << ": merging the " << cases.size() << " cases of "
             << (opt.out_dir / "cases").string() << "\n";
  } else if (opt.log) {
    *opt.log << "sweep " << spec.file.string() << ": " << cases.size() << " cases"
             << (sharded ? ", shard " + shard_name + " (" + std::to_string(pending.size() + report.skipped) +
                               " of them)"
                         : std::string())
             << ", " << report.skipped << " finished before, " << pending.size() << " to run: "
             << report.workers.jobs << " at a time, " << report.workers.threads << " thread"
             << (report.workers.threads == 1 ? "" : "s") << " each\n";
  }
  const SummaryMeta meta{report.workers.jobs, report.workers.threads, 1};
  detail::Ledger ledger(spec, cases, opt, report, std::move(pending), meta, false);
  auto worker = [&] {
    while (const auto k = ledger.next()) {
      try {
        ledger.ended(detail::run_case(detail::job_of(spec, cases[*k]), opt, report.workers.threads, 0));
      } catch (...) {
        ledger.failed(std::current_exception());
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < report.workers.jobs && static_cast<std::size_t>(j) < ledger.pending(); ++j) {
    pool.emplace_back(worker);
  }
  for (auto& t : pool) t.join();
  ledger.finish();
  report.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace htmsph::sweep

namespace htmsph::sweep {

namespace {

/// A positive integer from the environment variable `name`, or -1.
long env_count(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return -1;
  char* end = nullptr;
  errno = 0;
  const long n = std::strtol(v, &end, 10);
  if (errno != 0 || *end != '\0' || n < 0) return -1;
  return n;
}

}  // namespace

int launched_ranks() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    const long n = env_count(name);
    if (n >= 1 && n <= 1 << 24) return static_cast<int>(n);
  }
  return 1;
}

int launched_rank() {
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMI_RANK"}) {
    const long n = env_count(name);
    if (n >= 0 && n < 1 << 24) return static_cast<int>(n);
  }
  return 0;
}

}  // namespace htmsph::sweep
