// htmsph: the command line. Exit codes: 0 ok, 2 bad input, 1 run failure, 3 stopped by a
// signal (a checkpoint was written; run --resume continues).
#include <unistd.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <span>
#include <string>
#include <thread>

#include "engine/graph/step_graph.hpp"
#include "engine/sim/run_error.hpp"
#include "engine/io/result_file.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/checkpointing.hpp"
#include "engine/sim/simulation.hpp"
#include "engine/sim/stop_signal.hpp"
#include "engine/sweep/files.hpp"
#include "engine/sweep/link_cache.hpp"
#include "engine/sweep/sweep_mpi.hpp"
#include "engine/sweep/sweep_run.hpp"
#include "engine/version.hpp"
#include "kernels/simd.hpp"
#include "tools/htmsph/cli_args.hpp"
#include "tools/htmsph/cmd_validate.hpp"

namespace {

constexpr int exit_ok = 0;
constexpr int exit_failure = 1;
constexpr int exit_bad_input = 2;
constexpr int exit_stopped = 3;

/// The result directory `dir`, created if needed, is one this process can write: else a
/// bad-input message for `option` (e.g. "--out").
std::optional<std::string> unwritable_directory(const std::filesystem::path& dir,
                                                const std::string& option) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto refuse = [&](const std::string& why) {
    return option + " " + dir.string() + ": " + why + "; allowed: a directory this user can create and write";
  };
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) return refuse("exists and is not a directory");
  fs::create_directories(dir, ec);
  if (ec) return refuse("cannot create it (" + ec.message() + ")");
  const fs::path probe = dir / ".htmsph-write-probe";
  {
    std::ofstream f(probe);
    if (!(f << "probe")) return refuse("cannot write in it");
  }
  fs::remove(probe, ec);
  return std::nullopt;
}

/// More worker threads than cores: the same results, only slower (said once, at the start).
void warn_threads(const char* verb, int threads) {
  const unsigned cores = std::thread::hardware_concurrency();
  if (threads > 0 && cores > 0 && static_cast<unsigned>(threads) > cores) {
    std::cerr << "htmsph " << verb << ": warning: --threads " << threads << " on a machine with "
              << cores << " cores: the threads share the cores (the results are the same, the "
              << "run is slower)\n";
  }
}

/// `run --resume DIR` where DIR holds no checkpoint: a run killed before its first one starts
/// again from the scene its result file holds (or the scene given), with a notice. A finished
/// run (or an unreadable result file without a scene given) is refused.
htmsph::Scene scene_to_start_again(const htmsph::cli::Args& a, const std::filesystem::path& dir) {
  std::optional<htmsph::StoredScene> stored;
  try {
    stored = htmsph::stored_scene(dir / "run.h5");
  } catch (const htmsph::ResultFileError& e) {
    if (a.positional.empty()) {
      throw htmsph::CheckpointError(std::string(e.what()) + " (" + (dir / "checkpoints").string() +
                                        " holds no checkpoint either)",
                                    false);
    }
  }
  if (stored && stored->finished_step >= 0) {
    throw htmsph::CheckpointError((dir / "run.h5").string() + ": the run finished (step " +
                                      std::to_string(stored->finished_step) +
                                      "); nothing to resume. To run it again: htmsph run "
                                      "SCENE.toml --out " + dir.string(),
                                  false);
  }
  htmsph::Scene scene;
  if (a.positional.empty()) {
    scene = htmsph::stored_scene_again(stored->text, stored->path, stored->overrides, a.sets);
  } else {
    scene = htmsph::load_scene(a.positional[0], a.sets);
  }
  std::cerr << "htmsph run: " << (dir / "checkpoints").string()
            << ": no checkpoint to resume from; the run starts again from step 0 with "
            << (a.positional.empty() ? "the scene stored in " + (dir / "run.h5").string()
                                     : "the scene " + a.positional[0])
            << " (the results in " << dir.string() << " are replaced)\n";
  return scene;
}

int cmd_run(const htmsph::cli::Args& a) {
  if (htmsph::sweep::launched_ranks() > 1) {
    // Every rank would run the whole scene into the same --out.
    if (htmsph::sweep::launched_rank() == 0) {
      std::cerr << "htmsph run: started by mpirun with " << htmsph::sweep::launched_ranks()
                << " ranks; a run is one process (its threads: --threads N), and every rank "
                   "would run the whole scene into one --out. Allowed: htmsph run without "
                   "mpirun, or mpirun ... htmsph sweep SWEEP.toml to spread a sweep's cases "
                   "over the ranks (docs/SWEEP.md)\n";
    }
    return exit_bad_input;
  }
  warn_threads("run", a.threads);
  const htmsph::StopOnSignals signals;
  htmsph::RunOptions opt;
  htmsph::Scene scene;
  htmsph::FoundCheckpoint found;
  const bool start_again = a.resume && htmsph::list_checkpoints(*a.resume).empty() &&
                           std::filesystem::exists(std::filesystem::path(*a.resume) / "run.h5");
  if (start_again) {
    opt.out_dir = *a.resume;
    scene = scene_to_start_again(a, opt.out_dir);
  } else if (a.resume) {
    found = htmsph::find_checkpoint(*a.resume);
    for (const auto& w : found.warnings) std::cerr << "htmsph run: warning: " << w << "\n";
    if (a.positional.empty()) {
      scene = htmsph::checkpoint_scene(found.data, a.sets);
    } else {
      scene = htmsph::load_scene(a.positional[0], a.sets);
    }
    htmsph::require_same_scene(scene, found.data, found.file);
    opt.out_dir = *a.resume;
    opt.resume = &found.data;
    if (!a.quiet) std::cerr << "resuming from " << found.file.string() << "\n";
  } else {
    scene = htmsph::load_scene(a.positional[0], a.sets);
    opt.out_dir = a.out.value_or("out");
  }
  htmsph::LinkBuilder links;
  if (a.link_cache) {  // a sweep's case: links shared with the cases of its discretisation
    links = [dir = std::filesystem::path(*a.link_cache), quiet = a.quiet](
                std::span<const double> X, std::span<const double> Y, std::span<const double> area,
                const htmsph::LinkOptions& o) {
      htmsph::sweep::LinkCacheUse use;
      htmsph::Links l = htmsph::sweep::cached_links(dir, X, Y, area, o, &use);
      if (!quiet) {
        std::cerr << "links: " << (use.built ? "built and written to " : "read from ") << use.file.string()
                  << " in " << use.seconds << " s" << (use.note.empty() ? "" : " (the file found: " + use.note + ")")
                  << "\n";
      }
      return l;
    };
  }
  htmsph::Simulation sim(std::move(scene), true, links);
  // After every check of the scene, so that a refused scene leaves no directory behind.
  if (const auto why = unwritable_directory(opt.out_dir, a.resume ? "--resume" : "--out")) {
    std::cerr << "htmsph run: " << *why << "\n";
    return exit_bad_input;
  }
  opt.threads = a.threads;
  opt.log = a.quiet ? nullptr : &std::cerr;
  opt.terminal = isatty(fileno(stderr)) != 0;
  opt.stop = signals.flag();
  const htmsph::RunSummary s = sim.run(opt);
  if (s.stopped) {
    std::cerr << "htmsph run: stopped by signal " << signals.signal() << " at step " << s.steps
              << "; wrote " << s.checkpoint.string() << " and " << s.result.string() << " ("
              << s.frames << " frames); continue with: htmsph run --resume "
              << opt.out_dir.string() << "\n";
    return exit_stopped;
  }
  if (!a.quiet) {
    std::cerr << "wrote " << s.result.string() << " (" << s.frames << " frames)\n";
  }
  return exit_ok;
}

int cmd_sweep(const htmsph::cli::Args& a, const char* argv0) {
  namespace sw = htmsph::sweep;
  auto prepare = [&a] {
    sw::PreparedSweep p{sw::load_sweep(a.positional[0]), {}};
    p.cases = sw::expand_cases(p.spec, a.sets);
    sw::resolve_cases(p.spec, p.cases);  // every case's scene, before any case runs
    return p;
  };
  sw::SweepOptions opt;
  opt.out_dir = a.out ? std::filesystem::path(*a.out)
                      : std::filesystem::path("out") / std::filesystem::path(a.positional[0]).stem();
  opt.jobs = a.jobs;
  opt.threads = a.threads;
  opt.retry_failed = a.retry_failed;
  opt.shard = a.shard;
  opt.shards = a.shards > 0 ? a.shards : 1;
  opt.merge = a.merge;
  opt.link_reuse = !a.no_link_reuse;
  std::error_code ec;
  opt.executable = std::filesystem::read_symlink("/proc/self/exe", ec);  // this binary runs the cases
  if (ec) opt.executable = std::filesystem::absolute(argv0);
  opt.log = a.quiet ? nullptr : &std::cerr;
  sw::SweepReport r;
  if (sw::launched_ranks() > 1 && (a.shards > 0 || a.merge)) {
    if (sw::launched_rank() == 0) {
      std::cerr << "htmsph sweep: --shard and --merge are for job arrays of separate processes; "
                   "under mpirun the ranks share the cases already. Allowed: one of the two\n";
    }
    return exit_bad_input;
  }
  if (sw::launched_ranks() > 1) {  // under mpirun: the cases spread over the ranks
#if HTMSPH_MPI
    int code = exit_ok;
    const std::optional<sw::SweepReport> report = sw::run_sweep_mpi(prepare, opt, code);
    // Not rank 0: rank 0 prints the outcome and exits with the job's code (`code` here); a
    // worker exits 0, since mpirun kills the other ranks once one exits non-zero, which
    // could take rank 0 down before it printed why.
    if (!report) return exit_ok;
    r = *report;
#else
    if (sw::launched_rank() == 0) {
      std::cerr << "htmsph sweep: started by mpirun with " << sw::launched_ranks()
                << " ranks, but this htmsph was built without MPI (HTMSPH_MPI off, or CMake found no MPI); "
                   "every rank would run the whole sweep. Allowed: run it without mpirun (--jobs N on one "
                   "machine), or rebuild with MPI (libopenmpi-dev, tools/setup)\n";
    }
    return exit_bad_input;
#endif
  } else {
    const sw::PreparedSweep p = prepare();
    if (const auto why = unwritable_directory(opt.out_dir, "--out")) {  // after every check
      std::cerr << "htmsph sweep: " << *why << "\n";
      return exit_bad_input;
    }
    r = sw::run_sweep(p.spec, p.cases, opt);
  }
  if (!a.quiet && opt.merge) {
    std::cerr << "wrote " << (opt.out_dir / "sweep.csv").string() << ": " << r.cases << " cases, " << r.done
              << " done, " << r.failed << " failed, " << r.cases - r.done - r.failed << " not run (merged)\n";
  } else if (!a.quiet) {
    std::cerr << "wrote " << (sw::summary_dir(opt) / "sweep.csv").string() << ": " << r.cases << " cases, " << r.done
              << " done, " << r.failed << " failed (" << r.skipped << " finished before, " << r.ran
              << " run now, " << r.wall_seconds << " s)\n";
  }
  return exit_ok;
}

int cmd_graph(const htmsph::cli::Args& a) {
  htmsph::Scene scene = htmsph::load_scene(a.positional[0], a.sets);
  const htmsph::Simulation sim(std::move(scene), /*build_particles=*/false);
  const std::string dot = sim.graph().dot(sim.scene().title.empty() ? "step" : sim.scene().title);
  if (a.out) {
    std::ofstream f(*a.out);
    if (!(f << dot)) {
      std::cerr << "htmsph graph: cannot write " << *a.out << "\n";
      return exit_failure;
    }
  } else {
    std::cout << dot;
  }
  return exit_ok;
}

int cmd_info(const htmsph::cli::Args& a) {
  try {
    std::cout << htmsph::describe_result(a.positional[0]);
  } catch (const htmsph::ResultFileError& e) {  // the file given is the bad input
    std::cerr << "htmsph: " << e.what() << "\n";
    return exit_bad_input;
  }
  return exit_ok;
}

}  // namespace

int main(int argc, char** argv) {
  htmsph::cli::Args args;
  try {
    args = htmsph::cli::parse_args(argc, argv);
  } catch (const htmsph::cli::UsageError& e) {
    std::cerr << "htmsph: " << e.what() << "\n(htmsph --help lists the commands)\n";
    return exit_bad_input;
  }
  // The SIMD path (kernels/simd.hpp): a bad HTMSPH_SIMD is bad input, reported before work.
  try {
    static_cast<void>(htmsph::simd_path());
  } catch (const std::invalid_argument& e) {
    std::cerr << "htmsph: " << e.what() << "\n";
    return exit_bad_input;
  }
  if (args.version) {
    std::cout << "htmsph " << htmsph::version() << " (" << htmsph::git_revision() << ")\n";
    std::string available;
    for (const htmsph::SimdPath p : htmsph::simd_paths_available()) {
      if (!available.empty()) available += ' ';
      available += htmsph::simd_path_name(p);
    }
    std::cout << "simd: " << htmsph::simd_instruction_set() << " (available: " << available
              << "; HTMSPH_SIMD=NAME forces one)\n";
    for (const std::string& k : htmsph::kernel_simd_paths()) std::cout << "  " << k << "\n";
    return exit_ok;
  }
  if (args.help) {
    std::cout << htmsph::cli::usage(args.verb);
    return exit_ok;
  }
  try {
    if (args.verb == "run") return cmd_run(args);
    if (args.verb == "sweep") return cmd_sweep(args, argv[0]);
    if (args.verb == "graph") return cmd_graph(args);
    if (args.verb == "validate") return htmsph::cli::cmd_validate(args);
    return cmd_info(args);
  } catch (const htmsph::SceneError& e) {
    std::cerr << "htmsph: " << e.what() << "\n";
    return exit_bad_input;
  } catch (const htmsph::CheckpointError& e) {  // a checkpoint given to --resume
    std::cerr << "htmsph " << args.verb << ": cannot resume: " << e.what() << "\n";
    return exit_bad_input;
  } catch (const htmsph::ResultFileError& e) {
    std::cerr << "htmsph: " << e.what() << "\n";
    return exit_failure;
  } catch (const htmsph::sweep::SweepError& e) {
    std::cerr << "htmsph sweep: " << e.what() << "\n";
    return e.bad_input() ? exit_bad_input : exit_failure;
  } catch (const htmsph::RunError& e) {
    std::cerr << "htmsph " << args.verb << ": stopped at " << e.what()
              << "\n(the frames written so far are kept)\n";
    return exit_failure;
  } catch (const std::exception& e) {
    std::cerr << "htmsph " << args.verb << ": failed: " << e.what() << "\n";
    return exit_failure;
  }
}
