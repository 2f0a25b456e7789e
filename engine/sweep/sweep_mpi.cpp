// htmsph sweep over MPI ranks: rank 0 is the coordinator and a worker, the others are
// workers. Every MPI call is made by the main thread of its rank (MPI_THREAD_FUNNELED);
// cases run in slot threads, each waiting on a child process. Waits are MPI_Iprobe /
// MPI_Test with a short sleep, so that a waiting rank takes no core from the cases (a
// blocking MPI call spins in Open MPI).
//
// Messages (one tag, a kind byte first, then length-prefixed fields):
//   worker -> 0   hello(slots, host, error, bad input)  asks for `slots` cases
//                 result(CaseOutcome)                   a case ended; asks for the next
//                 fail(message, bad input)              a slot could not go on; asks for the next
//   0 -> worker   assign(CaseJob)                        run it
//                 none                                   nothing more: the slot retires
// Rank 0 answers every request, so it knows each slot's state; the job ends when every
// slot has retired. Two broadcasts frame it: the start (rank 0's preparation ended well,
// or its exit code) and the end (the exit code of the sweep).
#include "engine/sweep/sweep_mpi.hpp"

#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <deque>
#include <exception>
#include <iterator>
#include <mutex>
#include <ostream>
#include <string>
#include <string_view>
#include <thread>
#include <tuple>
#include <type_traits>
#include <vector>

#include "engine/scene/load.hpp"
#include "engine/sweep/files.hpp"
#include "engine/sweep/sweep_parts.hpp"

namespace htmsph::sweep {

namespace fs = std::filesystem;

namespace {

constexpr int tag = 8;
constexpr auto poll = std::chrono::milliseconds(5);

enum Kind : std::uint8_t { hello = 1, result = 2, fail = 3, assign = 4, none = 5 };

// ---------------------------------------------------------------- messages

class Out {
 public:
  explicit Out(Kind k) { bytes_.push_back(static_cast<char>(k)); }
  template <class T>
  Out& num(T v) {
    static_assert(std::is_arithmetic_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&v), sizeof v);
    return *this;
  }
  Out& str(const std::string& s) {
    num(static_cast<std::uint64_t>(s.size()));
    bytes_.append(s);
    return *this;
  }
  [[nodiscard]] const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

/// Reads a message; a malformed one (which only a mismatched htmsph build could send) throws.
class In {
 public:
  explicit In(std::string_view bytes) : b_(bytes) { kind_ = static_cast<Kind>(num<std::uint8_t>()); }
  [[nodiscard]] Kind kind() const { return kind_; }
  template <class T>
  T num() {
    T v{};
    if (b_.size() - at_ < sizeof v) bad();
    std::memcpy(&v, b_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::string str() {
    const auto n = num<std::uint64_t>();
    if (n > b_.size() - at_) bad();
    std::string s(b_.substr(at_, n));
    at_ += n;
    return s;
  }

 private:
  [[noreturn]] static void bad() {
    throw SweepError("a malformed message between the sweep's MPI ranks (do all ranks run the same htmsph?)", false);
  }
  std::string_view b_;
  std::size_t at_ = 0;
  Kind kind_ = none;
};

void send(const Out& m, int to) {
  MPI_Send(m.bytes().data(), static_cast<int>(m.bytes().size()), MPI_BYTE, to, tag, MPI_COMM_WORLD);
}

/// A message from `from` (MPI_ANY_SOURCE: anyone) if one is there; sets `source`.
bool try_receive(int from, std::string& bytes, int& source) {
  int flag = 0;
  MPI_Status st;
  MPI_Iprobe(from, tag, MPI_COMM_WORLD, &flag, &st);
  if (!flag) return false;
  int count = 0;
  MPI_Get_count(&st, MPI_BYTE, &count);
  bytes.assign(static_cast<std::size_t>(count), '\0');
  MPI_Recv(bytes.data(), count, MPI_BYTE, st.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  source = st.MPI_SOURCE;
  return true;
}

Out job_message(const detail::CaseJob& j) {
  Out m(assign);
  m.num(static_cast<std::uint64_t>(j.index)).str(j.id).str(j.scene.string()).str(j.resolved_scene);
  m.num(static_cast<std::uint8_t>(j.timeout ? 1 : 0)).num(j.timeout.value_or(0.0));
  m.num(static_cast<std::uint64_t>(j.overrides.size()));
  for (const auto& o : j.overrides) m.str(o);
  return m;
}

detail::CaseJob job_from(In& m) {
  detail::CaseJob j;
  j.index = static_cast<std::size_t>(m.num<std::uint64_t>());
  j.id = m.str();
  j.scene = m.str();
  j.resolved_scene = m.str();
  const bool has_timeout = m.num<std::uint8_t>() != 0;
  const double timeout = m.num<double>();
  if (has_timeout) j.timeout = timeout;
  const auto n = m.num<std::uint64_t>();
  for (std::uint64_t k = 0; k < n; ++k) j.overrides.push_back(m.str());
  return j;
}

Out outcome_message(const detail::CaseOutcome& o) {
  Out m(result);
  m.num(static_cast<std::uint64_t>(o.index)).str(o.record.status).num(o.record.wall_s).str(o.record.error);
  m.num(o.exit_code).num(o.signal).num(o.threads).num(static_cast<std::uint8_t>(o.interrupted ? 1 : 0));
  m.num(o.rank).str(o.host);
  return m;
}

detail::CaseOutcome outcome_from(In& m) {
  detail::CaseOutcome o;
  o.index = static_cast<std::size_t>(m.num<std::uint64_t>());
  o.record.status = m.str();
  o.record.wall_s = m.num<double>();
  o.record.error = m.str();
  o.exit_code = m.num<int>();
  o.signal = m.num<int>();
  o.threads = m.num<int>();
  o.interrupted = m.num<std::uint8_t>() != 0;
  o.rank = m.num<int>();
  o.host = m.str();
  return o;
}

/// The exit code htmsph gives an exception (tools/htmsph/main.cpp): 2 bad input, else 1.
int code_of(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const SweepError& x) {
    return x.bad_input() ? 2 : 1;
  } catch (const SceneError&) {
    return 2;
  } catch (...) {
    return 1;
  }
}

std::pair<std::string, bool> message_of(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const SweepError& x) {
    return {x.what(), x.bad_input()};
  } catch (const std::exception& x) {
    return {x.what(), false};
  } catch (...) {
    return {"an unknown error", false};
  }
}

/// Broadcast `values` from rank 0 without spinning.
void broadcast(int* values, int count) {
  MPI_Request req;
  MPI_Ibcast(values, count, MPI_INT, 0, MPI_COMM_WORLD, &req);
  for (int done = 0;;) {
    MPI_Test(&req, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(poll);
  }
}

/// MPI from construction to destruction (also when an exception leaves run_sweep_mpi).
class MpiSession {
 public:
  MpiSession() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    MPI_Comm node;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
    MPI_Comm_size(node, &node_ranks_);
    MPI_Comm_free(&node);
  }
  ~MpiSession() { MPI_Finalize(); }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }
  [[nodiscard]] int node_ranks() const { return node_ranks_; }

 private:
  int rank_ = 0, size_ = 1, node_ranks_ = 1;
};

/// The cores a rank plans its cases on: options.cores, else its CPU affinity; when the
/// launcher bound it to no subset (affinity = every core of the node), the node's cores
/// shared among the node's ranks, so that the ranks of one node do not oversubscribe it.
int rank_cores(const SweepOptions& opt, const MpiSession& mpi) {
  if (opt.cores > 0) return opt.cores;
  const int mine = available_cores();
  const int node = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (mpi.node_ranks() > 1 && mine >= node) return std::max(1, mine / mpi.node_ranks());
  return mine;
}

/// A worker rank's slots: `slots` threads that run the jobs the main thread queues and
/// queue the messages that report them.
class Slots {
 public:
  Slots(int slots, const SweepOptions& opt, int threads, int rank) {
    for (int s = 0; s < slots; ++s) {
      pool_.emplace_back([this, &opt, threads, rank] {
        for (;;) {
          detail::CaseJob job;
          {
            std::unique_lock<std::mutex> lock(mutex_);
            ready_.wait(lock, [this] { return closed_ || !jobs_.empty(); });
            if (jobs_.empty()) return;
            job = std::move(jobs_.front());
            jobs_.pop_front();
          }
          Out report(fail);
          try {
            report = outcome_message(detail::run_case(job, opt, threads, rank));
          } catch (...) {
            const auto [what, bad] = message_of(std::current_exception());
            report = Out(fail);
            report.str("case " + job.id + " on rank " + std::to_string(rank) + ": " + what)
                .num(static_cast<std::uint8_t>(bad ? 1 : 0));
          }
          const std::lock_guard<std::mutex> hold(mutex_);
          reports_.push_back(std::move(report));
        }
      });
    }
  }
  ~Slots() {
    {
      const std::lock_guard<std::mutex> hold(mutex_);
      closed_ = true;
    }
    ready_.notify_all();
    for (auto& t : pool_) t.join();
  }
  Slots(const Slots&) = delete;
  Slots& operator=(const Slots&) = delete;

  void run(detail::CaseJob job) {
    {
      const std::lock_guard<std::mutex> hold(mutex_);
      jobs_.push_back(std::move(job));
    }
    ready_.notify_one();
  }
  /// The reports of the cases ended since the last call.
  std::vector<Out> reports() {
    const std::lock_guard<std::mutex> hold(mutex_);
    std::vector<Out> out(std::make_move_iterator(reports_.begin()), std::make_move_iterator(reports_.end()));
    reports_.clear();
    return out;
  }

 private:
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<detail::CaseJob> jobs_;
  std::vector<Out> reports_;
  bool closed_ = false;
  std::vector<std::thread> pool_;
};

/// A worker rank (not 0): hello, then run what rank 0 sends until every slot retired.
void work(const SweepOptions& opt, const MpiSession& mpi, std::size_t pending) {
  WorkerPlan plan;
  std::string error;
  bool bad = false;
  try {
    if (::access(opt.executable.c_str(), X_OK) != 0) {
      throw SweepError(opt.executable.string() + ": cannot run the cases with it (not an executable file)", false);
    }
    plan = plan_workers(opt.jobs, opt.threads, rank_cores(opt, mpi), pending);
  } catch (...) {
    std::tie(error, bad) = message_of(std::current_exception());
    error = "rank " + std::to_string(mpi.rank()) + " (" + detail::host_name() + "): " + error;
    plan.jobs = 0;
  }
  send(Out(hello).num(plan.jobs).num(plan.threads).str(detail::host_name()).str(error).num(
           static_cast<std::uint8_t>(bad ? 1 : 0)),
       0);
  Slots slots(plan.jobs, opt, plan.threads, mpi.rank());
  int retired = 0;
  std::string bytes;
  int source = 0;
  while (retired < plan.jobs) {
    bool busy = false;
    while (try_receive(0, bytes, source)) {
      busy = true;
      In m(bytes);
      if (m.kind() == assign) {
        slots.run(job_from(m));
      } else {
        ++retired;
      }
    }
    for (const Out& r : slots.reports()) {
      busy = true;
      send(r, 0);
    }
    if (!busy) std::this_thread::sleep_for(poll);
  }
}

/// Rank 0: the ledger, its own slots, and the answers to every other rank's requests.
void coordinate(const PreparedSweep& prep, const SweepOptions& opt, const MpiSession& mpi, SweepReport& report,
                std::vector<std::size_t> pending) {
  const SummaryMeta meta{report.workers.jobs, report.workers.threads, mpi.size()};
  detail::Ledger ledger(prep.spec, prep.cases, opt, report, std::move(pending), meta, true);
  auto worker = [&] {
    while (const auto k = ledger.next()) {
      try {
        ledger.ended(detail::run_case(detail::job_of(prep.spec, prep.cases[*k]), opt, report.workers.threads, 0));
      } catch (...) {
        ledger.failed(std::current_exception());
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < report.workers.jobs && static_cast<std::size_t>(j) < ledger.pending(); ++j) {
    pool.emplace_back(worker);
  }
  auto answer = [&](int to, int& live) {
    if (const auto k = ledger.next()) {
      send(job_message(detail::job_of(prep.spec, prep.cases[*k])), to);
    } else {
      send(Out(none), to);
      --live;
    }
  };
  int hellos = 0, live = 0;  // live: requests not yet answered with `none`
  std::string bytes;
  int source = 0;
  while (hellos < mpi.size() - 1 || live > 0) {
    if (!try_receive(MPI_ANY_SOURCE, bytes, source)) {
      std::this_thread::sleep_for(poll);
      continue;
    }
    try {
      In m(bytes);
      if (m.kind() == hello) {
        ++hellos;
        const int slots = m.num<int>();
        const int threads = m.num<int>();
        const std::string host = m.str();
        const std::string error = m.str();
        const bool bad = m.num<std::uint8_t>() != 0;
        if (!error.empty()) ledger.failed(std::make_exception_ptr(SweepError(error, bad)));
        if (opt.log && error.empty()) {
          *opt.log << "rank " << source << " (" << host << "): " << slots << " at a time, " << threads << " thread"
                   << (threads == 1 ? "" : "s") << " each\n";
        }
        live += slots;
        for (int s = 0; s < slots; ++s) answer(source, live);
      } else if (m.kind() == result) {
        ledger.ended(outcome_from(m));
        answer(source, live);
      } else if (m.kind() == fail) {
        const std::string what = m.str();
        const bool bad = m.num<std::uint8_t>() != 0;
        ledger.failed(std::make_exception_ptr(SweepError(what, bad)));
        answer(source, live);
      }
    } catch (...) {  // a summary that cannot be written, a malformed message
      ledger.failed(std::current_exception());
      answer(source, live);
    }
  }
  for (auto& t : pool) t.join();
  ledger.finish();
}

}  // namespace

std::optional<SweepReport> run_sweep_mpi(const std::function<PreparedSweep()>& prepare, const SweepOptions& options,
                                         int& exit_code) {
  const auto start = std::chrono::steady_clock::now();
  const MpiSession mpi;
  SweepOptions opt = options;
  if (mpi.rank() != 0) opt.log = nullptr;

  // The start: rank 0 prepares; every rank learns whether it went well.
  std::exception_ptr error;
  PreparedSweep prep;
  SweepReport report;
  std::vector<std::size_t> pending;
  std::unique_ptr<detail::DirLock> lock;
  int head[2] = {0, 0};  // exit code, pending cases
  if (mpi.rank() == 0) {
    try {
      if (::access(opt.executable.c_str(), X_OK) != 0) {
        throw SweepError(opt.executable.string() + ": cannot run the cases with it (not an executable file)", false);
      }
      prep = prepare();
      std::error_code ec;
      fs::create_directories(opt.out_dir / "cases", ec);
      if (ec) throw SweepError((opt.out_dir / "cases").string() + ": cannot create: " + ec.message(), false);
      lock = std::make_unique<detail::DirLock>(opt.out_dir);
      pending = detail::scan_cases(prep.spec, prep.cases, opt, report);
      report.workers = plan_workers(opt.jobs, opt.threads, rank_cores(opt, mpi), pending.size());
      if (opt.log) {
        *opt.log << "sweep " << prep.spec.file.string() << ": " << prep.cases.size() << " cases, " << report.skipped
                 << " finished before, " << pending.size() << " to run over " << mpi.size()
                 << " MPI ranks; rank 0 (" << detail::host_name() << "): " << report.workers.jobs
                 << " at a time, " << report.workers.threads << " thread" << (report.workers.threads == 1 ? "" : "s")
                 << " each\n";
      }
      head[1] = static_cast<int>(std::min<std::size_t>(pending.size(), 1u << 30));
    } catch (...) {
      error = std::current_exception();
      head[0] = code_of(error);
    }
  }
  broadcast(head, 2);
  if (head[0] != 0) {
    exit_code = head[0];
    if (error) std::rethrow_exception(error);
    return std::nullopt;
  }

  // The cases.
  if (mpi.rank() == 0) {
    try {
      coordinate(prep, opt, mpi, report, std::move(pending));
    } catch (...) {
      error = std::current_exception();
    }
  } else {
    try {
      work(opt, mpi, static_cast<std::size_t>(head[1]));
    } catch (...) {  // only a malformed message: this rank stops; rank 0 sees its slots end
      error = std::current_exception();
    }
  }

  // The end: rank 0's outcome for everyone.
  int code[1] = {error ? code_of(error) : 0};
  broadcast(code, 1);
  exit_code = code[0];
  if (mpi.rank() != 0) return std::nullopt;
  if (error) std::rethrow_exception(error);
  report.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace htmsph::sweep
