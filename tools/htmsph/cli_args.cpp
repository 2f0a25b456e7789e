#include "tools/htmsph/cli_args.hpp"

#include <charconv>

namespace htmsph::cli {

namespace {

const std::vector<std::string>& verbs() {
  static const std::vector<std::string> v{"run", "sweep", "graph", "info", "validate"};
  return v;
}

bool is_verb(const std::string& s) {
  for (const auto& v : verbs()) {
    if (v == s) return true;
  }
  return false;
}

int parse_count(const std::string& option, const std::string& text) {
  int value = 0;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || value < 1 || value > 1024) {
    throw UsageError(option + ": found '" + text + "'; allowed: an integer from 1 to 1024");
  }
  return value;
}

int parse_threads(const std::string& text) { return parse_count("--threads", text); }

/// --shard I/N: 0 <= I < N, N from 1 to 1,000,000.
void parse_shard(const std::string& text, Args& a) {
  const auto slash = text.find('/');
  const auto number = [](std::string_view t, int& v) {
    const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    return ec == std::errc() && ptr == t.data() + t.size();
  };
  int i = -1, n = 0;
  if (slash == std::string::npos || !number(std::string_view(text).substr(0, slash), i) ||
      !number(std::string_view(text).substr(slash + 1), n) || n < 1 || n > 1000000 || i < 0 || i >= n) {
    throw UsageError("--shard: found '" + text +
                     "'; allowed: I/N with 0 <= I < N <= 1000000, e.g. --shard ${SLURM_ARRAY_TASK_ID}/8 "
                     "for an array 0-7");
  }
  a.shard = i;
  a.shards = n;
}

double parse_factor(const std::string& text) {
  double value = 0;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || !(value > 0) || value > 1e6) {
    throw UsageError("--tolerance-factor: found '" + text + "'; allowed: a number in (0, 1e6]");
  }
  return value;
}

/// An option without a value (--help, --quick, ...): set in `a`; false when `arg` is none.
bool read_flag(const std::string& arg, Args& a) {
  if (arg == "-h" || arg == "--help") {
    a.help = true;
  } else if (arg == "--version") {
    a.version = true;
  } else if (arg == "-q" || arg == "--quiet") {
    a.quiet = true;
  } else if (arg == "--retry-failed") {
    a.retry_failed = true;
  } else if (arg == "--no-link-reuse") {
    a.no_link_reuse = true;
  } else if (arg == "--merge") {
    a.merge = true;
  } else if (arg == "--quick") {
    a.quick = true;
  } else if (arg == "--convergence") {
    a.convergence = true;
  } else if (arg == "--stability") {
    a.stability = true;
  } else {
    return false;
  }
  return true;
}

/// validate's options: no file, none of run's or sweep's, one study at a time.
void check_validate(const Args& a) {
  if (!a.positional.empty()) {
    throw UsageError("validate: takes no file argument, found '" + a.positional[0] +
                     "'; name cases with --case NAME");
  }
  if (!a.sets.empty() || (a.out && !a.convergence && !a.stability) || a.resume || a.jobs != 0 || a.retry_failed ||
      a.no_link_reuse || a.link_cache) {
    throw UsageError(
        "validate: allowed options: --quick, --case NAME..., --csv FILE, --tolerance-factor F, "
        "--threads N, --quiet; with --convergence: --out DIR, --case NAME..., --quick, --threads N, --quiet; "
        "with --stability: --out DIR, --case METHOD_OR_CASE..., --threads N, --quiet");
  }
  if (a.convergence && a.stability) {
    throw UsageError("validate: --convergence and --stability are separate studies; give one");
  }
  if ((a.convergence || a.stability) && (a.csv || a.tolerance_factor != 1)) {
    throw UsageError(std::string("validate ") + (a.convergence ? "--convergence" : "--stability") +
                     ": writes its CSV files into --out DIR; "
                     "--csv and --tolerance-factor are options of the table run");
  }
  if (a.stability && a.quick) throw UsageError("validate --stability: has no --quick size");
  if (a.out && a.out->empty()) throw UsageError("--out: found ''; allowed: a directory path");
}

/// The options of run, sweep, graph and info (none of validate's), and their one file argument.
void check_command(const Args& a) {
  if (a.quick || a.convergence || a.stability || !a.cases.empty() || a.csv || a.tolerance_factor != 1) {
    throw UsageError(a.verb +
                     ": --quick, --convergence, --stability, --case, --csv and --tolerance-factor are options of "
                     "validate");
  }
  if (a.resume && a.verb != "run") throw UsageError(a.verb + ": --resume is an option of run");
  if (a.resume && a.out) {
    throw UsageError("run: --resume DIR continues in DIR; --out cannot be given with it");
  }
  const bool resume_alone = a.resume && a.positional.empty();  // the checkpoint's own scene
  if (a.positional.size() != 1 && !resume_alone) {
    const char* what = a.verb == "info" ? "RUN.h5" : a.verb == "sweep" ? "SWEEP.toml" : "SCENE.toml";
    throw UsageError(a.verb + ": expected one " + what + ", found " +
                     std::to_string(a.positional.size()) + " arguments");
  }
  if (a.verb != "sweep" && (a.jobs != 0 || a.retry_failed || a.no_link_reuse || a.shards != 0 || a.merge)) {
    throw UsageError(a.verb + ": --jobs, --retry-failed, --no-link-reuse, --shard and --merge are options of sweep");
  }
  if (a.merge && (a.shards != 0 || a.jobs != 0 || a.threads != 0 || a.retry_failed)) {
    throw UsageError("sweep --merge: runs no case; --shard, --jobs, --threads and --retry-failed do not apply");
  }
  if (a.verb != "run" && a.link_cache) throw UsageError(a.verb + ": --link-cache is an option of run");
  if (a.verb == "info" && (!a.sets.empty() || a.threads != 0 || a.out)) {
    throw UsageError("info: takes only RUN.h5 (no --set, --threads or --out)");
  }
}

// The help texts, one a command (htmsph COMMAND --help).

std::string run_usage() {
  return "usage: htmsph run SCENE.toml [--out DIR] [--threads N] [--set key=value ...] [--quiet]\n"
         "       htmsph run [SCENE.toml] --resume DIR [--threads N] [--set key=value ...]\n"
         "\n"
         "Run a scene stage by stage and write DIR/run.h5 (frames, monitors, the scene),\n"
         "DIR/run.xdmf (open it in ParaView) and DIR/monitors/*.csv.\n"
         "\n"
         "  --out DIR        result directory (default: out)\n"
         "  --threads N      worker threads, 1 to 1024 (default: all cores); results are\n"
         "                   the same for every N\n"
         "  --set key=value  override a scene key, e.g. --set discretisation.spacing=\"0.1 m\"\n"
         "                   --set stage[0].steps=100 (repeatable; value in TOML syntax)\n"
         "  --quiet          no progress output\n"
         "  --link-cache DIR read the links from DIR when it holds those of this discretisation,\n"
         "                   else build them and write them there (what sweep cases do;\n"
         "                   docs/SWEEP.md); the results are the same as without\n"
         "  --resume DIR     continue the run in DIR from its newest whole checkpoint\n"
         "                   (DIR/checkpoints; a damaged one falls back to the one before);\n"
         "                   frames and monitor rows after it are replaced, so the results\n"
         "                   equal an uninterrupted run's. Without SCENE.toml the checkpoint's\n"
         "                   scene is used; a scene given must be the same (only [checkpoint]\n"
         "                   may differ). A DIR without checkpoints whose run did not finish\n"
         "                   (killed before its first) starts again from the scene its run.h5\n"
         "                   holds. A run checkpoints every 10 min unless [checkpoint] says\n"
         "                   otherwise\n"
         "\n"
         "Progress goes to stderr: stage, step, simulated time, steps/s and the ETA; in a stage\n"
         "whose stop rule can end it early the ETA follows the residual's decay towards the\n"
         "rule (\"stop rule in ~N steps\"), and a stage that ends early leaves the total.\n"
         "More --threads than cores is allowed (a warning: the same results, slower).\n"
         "\n"
         "SIGINT or SIGTERM stops the run at the next step: it writes a checkpoint, a frame and\n"
         "the monitors, and exits 3 (a second signal ends it at once). docs/CHECKPOINT.md.\n"
         "\n"
         "Exit codes: 0 done, 2 bad input (scene, option, checkpoint), 1 the run failed,\n"
         "3 stopped by a signal (resumable with --resume).\n";
}

std::string sweep_usage() {
  return "usage: htmsph sweep SWEEP.toml [--out DIR] [--jobs N] [--threads N] [--retry-failed]\n"
         "                   [--no-link-reuse] [--shard I/N] [--set key=value ...] [--quiet]\n"
         "       htmsph sweep SWEEP.toml --out DIR --merge   (the summary of a sharded sweep)\n"
         "       mpirun -np R htmsph sweep SWEEP.toml ...   (cases spread over R ranks)\n"
         "\n"
         "Run every case of a sweep file (docs/SWEEP.md): a base scene and axes over its keys.\n"
         "Each case runs as its own htmsph process into DIR/cases/ID (run.h5, monitors, scene.toml,\n"
         "log.txt, case.toml); DIR/sweep.csv and DIR/sweep.h5 hold one row per case. Run again\n"
         "with the same DIR to go on: finished cases are skipped, unfinished ones rerun.\n"
         "Under mpirun (more than one rank) rank 0 hands cases out one at a time to whichever\n"
         "rank has a free slot (its own included) and writes the summary; --jobs and --threads\n"
         "then apply per rank; DIR must be a folder every rank sees.\n"
         "\n"
         "  --out DIR        result directory (default: out/SWEEP, the sweep file's name)\n"
         "  --jobs N         cases at a time (default: the cores / threads)\n"
         "  --threads N      threads per case (default: the cores / jobs); jobs x threads\n"
         "                   may not exceed the cores; results are the same for every N\n"
         "  --retry-failed   rerun the cases recorded as failed, crashed or timed out\n"
         "  --no-link-reuse  every case builds its particles' links (default: cases sharing a\n"
         "                   discretisation read them from DIR/links; the results are the same)\n"
         "  --shard I/N      one part of a job array: only the cases whose index % N == I\n"
         "                   (0 <= I < N); shards share DIR/cases, each writes its summary to\n"
         "                   DIR/shards/I-of-N; e.g. Slurm: --array=0-7 with\n"
         "                   --shard ${SLURM_ARRAY_TASK_ID}/8\n"
         "  --merge          run nothing: write DIR/sweep.csv and sweep.h5 from every case\n"
         "                   DIR/cases holds (after the shards; a case not run yet is an\n"
         "                   empty row)\n"
         "  --set key=value  override a scene key in every case (before the axes)\n"
         "  --quiet          no line per case\n"
         "\n"
         "Exit codes: 0 every case recorded (failed cases too: see the status column),\n"
         "2 bad input (sweep file, a case's scene, an option), 1 the sweep could not go on.\n";
}

std::string validate_usage() {
  return "usage: htmsph validate [--quick] [--case NAME ...] [--csv FILE] [--tolerance-factor F]\n"
         "                      [--threads N] [--quiet]\n"
         "       htmsph validate --convergence [--out DIR] [--case NAME ...] [--quick] [--threads N]\n"
         "       htmsph validate --stability [--out DIR] [--case NAME ...] [--threads N]\n"
         "\n"
         "Run the analytic validation cases in-process and print the error table: case, field,\n"
         "size, relative L2 and max error against the analytic reference, the tolerance and\n"
         "the norm it holds, pass or FAIL, wall time and particles (docs/VALIDATION.md).\n"
         "\n"
         "  --quick          the small size of every case (under a minute on 2 cores)\n"
         "  --case NAME ...  only these cases (repeatable); an unknown name lists the known ones\n"
         "  --csv FILE       also write the table as CSV\n"
         "  --tolerance-factor F  every tolerance times F, in (0, 1e6] (F < 1: a stricter check)\n"
         "  --threads N      worker threads, 1 to 1024 (default: all cores)\n"
         "  --quiet          no line per case as it starts\n"
         "\n"
         "--convergence runs each case at 3-5 resolutions with each of its method choices\n"
         "(kernel, support radius, gradient correction, precision, integrator and step, ...),\n"
         "writes DIR/convergence.csv (case,method,dx,particles,field,l2,max,wall_s) and\n"
         "DIR/orders.csv, and prints the fitted convergence orders (least squares in log-log).\n"
         "  --out DIR        where the CSV files go (default: out/convergence; created)\n"
         "  --quick          the two coarsest levels, the default method only\n"
         "Charts: python3 tools/plot_convergence.py DIR.\n"
         "\n"
         "--stability measures the largest stable step of the explicit integrators against\n"
         "the engine's predicted limit (mechanics dx / c_p; heat and seepage dx^2 / (4 D)),\n"
         "per method choice (Poisson's ratio, kernel, support radius, hourglass control,\n"
         "gradient correction, conductivity and storage contrasts, ...), by bisection, and\n"
         "writes DIR/stability.csv (default DIR: out/stability); --case NAME ... picks\n"
         "methods or whole cases (mechanics_explicit, heat_explicit, seepage_explicit).\n"
         "Chart: python3 tools/plot_convergence.py DIR --stability.\n"
         "\n"
         "Exit codes: 0 every case within its tolerance (--convergence: every run finished),\n"
         "1 a case failed (a run failed), 2 bad options.\n";
}

std::string graph_usage() {
  return "usage: htmsph graph SCENE.toml [--set key=value ...] [--out FILE]\n"
         "\n"
         "Print the step's kernel graph as Graphviz DOT: each kernel with the fields it\n"
         "reads and writes, edges labelled with the fields that order them.\n"
         "  dot -Tpng graph.dot -o graph.png   draws it.\n";
}

std::string info_usage() {
  return "usage: htmsph info RUN.h5\n"
         "\n"
         "Print what a result file holds: engine version and revision, seed, threads,\n"
         "particles, frames (step, time, datasets) and monitors.\n"
         "A missing, damaged or truncated file is reported by name, exit code 2.\n";
}

/// Without a command: the commands and the global options.
std::string overview() {
  return "htmsph: coupled hydro-thermo-mechanical TLF-SPH for fractured rock\n"
         "\n"
         "usage: htmsph COMMAND [options]\n"
         "\n"
         "commands:\n"
         "  run SCENE.toml     run a scene, write results (htmsph run --help)\n"
         "  sweep SWEEP.toml   run the cases of a parameter sweep (htmsph sweep --help)\n"
         "  graph SCENE.toml   print the step's kernel graph as DOT\n"
         "  info RUN.h5        describe a result file\n"
         "  validate           run the analytic validation cases (htmsph validate --help)\n"
         "\n"
         "  --help             this text, or a command's help: htmsph run --help\n"
         "  --version          engine version and git revision\n";
}

}  // namespace

Args parse_args(int argc, const char* const* argv) {
  Args a;
  int i = 1;
  auto value_of = [&](const std::string& opt) -> std::string {
    if (i + 1 >= argc) throw UsageError(opt + ": a value is missing");
    return argv[++i];
  };
  for (; i < argc; ++i) {
    const std::string arg = argv[i];
    if (read_flag(arg, a)) continue;
    if (arg == "-o" || arg == "--out") {
      a.out = value_of(arg);
    } else if (arg.rfind("--out=", 0) == 0) {
      a.out = arg.substr(6);
    } else if (arg == "-j" || arg == "--threads") {
      a.threads = parse_threads(value_of(arg));
    } else if (arg.rfind("--threads=", 0) == 0) {
      a.threads = parse_threads(arg.substr(10));
    } else if (arg == "--jobs") {
      a.jobs = parse_count("--jobs", value_of(arg));
    } else if (arg.rfind("--jobs=", 0) == 0) {
      a.jobs = parse_count("--jobs", arg.substr(7));
    } else if (arg == "--shard") {
      parse_shard(value_of(arg), a);
    } else if (arg.rfind("--shard=", 0) == 0) {
      parse_shard(arg.substr(8), a);
    } else if (arg == "--link-cache") {
      a.link_cache = value_of(arg);
    } else if (arg.rfind("--link-cache=", 0) == 0) {
      a.link_cache = arg.substr(13);
    } else if (arg == "--resume") {
      a.resume = value_of(arg);
    } else if (arg.rfind("--resume=", 0) == 0) {
      a.resume = arg.substr(9);
    } else if (arg == "--case") {
      a.cases.push_back(value_of(arg));
      // --case A B ...: the names that follow, up to the next option
      while (!a.verb.empty() && i + 1 < argc && argv[i + 1][0] != '-') a.cases.push_back(argv[++i]);
    } else if (arg.rfind("--case=", 0) == 0) {
      a.cases.push_back(arg.substr(7));
    } else if (arg == "--tolerance-factor") {
      a.tolerance_factor = parse_factor(value_of(arg));
    } else if (arg == "--csv") {
      a.csv = value_of(arg);
    } else if (arg.rfind("--csv=", 0) == 0) {
      a.csv = arg.substr(6);
    } else if (arg == "--set") {
      const std::string kv = value_of(arg);
      if (kv.find('=') == std::string::npos || kv.front() == '=') {
        throw UsageError("--set: found '" + kv + "'; allowed: key.path=value");
      }
      a.sets.push_back(kv);
    } else if (!arg.empty() && arg[0] == '-' && arg != "-") {
      throw UsageError("unknown option '" + arg +
                       "'; allowed: --out, --threads, --jobs, --retry-failed, --no-link-reuse, --shard, --merge, --resume, "
                       "--link-cache, --set, --quick, --convergence, --stability, --case, --csv, --tolerance-factor, --quiet, --help, "
                       "--version");
    } else if (a.verb.empty()) {
      if (!is_verb(arg)) {
        throw UsageError("unknown command '" + arg + "'; allowed: run, sweep, graph, info, validate");
      }
      a.verb = arg;
    } else {
      a.positional.push_back(arg);
    }
  }
  if (a.help || a.version) return a;
  if (a.verb.empty()) throw UsageError("no command given; allowed: run, sweep, graph, info, validate");
  if (a.verb == "validate") {
    check_validate(a);
    return a;
  }
  check_command(a);
  return a;
}

std::string usage(const std::string& verb) {
  if (verb == "run") return run_usage();
  if (verb == "sweep") return sweep_usage();
  if (verb == "validate") return validate_usage();
  if (verb == "graph") return graph_usage();
  if (verb == "info") return info_usage();
  return overview();
}

}  // namespace htmsph::cli
