#include "tools/htmsph/cli_args.hpp"

#include <charconv>

namespace htmsph::cli {

namespace {

const std::vector<std::string>& verbs() {
  static const std::vector<std::string> v{"run", "graph", "info"};
  return v;
}

bool is_verb(const std::string& s) {
  for (const auto& v : verbs()) {
    if (v == s) return true;
  }
  return false;
}

int parse_threads(const std::string& text) {
  int value = 0;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || value < 1 || value > 1024) {
    throw UsageError("--threads: found '" + text + "'; allowed: an integer from 1 to 1024");
  }
  return value;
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
    if (arg == "-h" || arg == "--help") {
      a.help = true;
    } else if (arg == "--version") {
      a.version = true;
    } else if (arg == "-q" || arg == "--quiet") {
      a.quiet = true;
    } else if (arg == "-o" || arg == "--out") {
      a.out = value_of(arg);
    } else if (arg.rfind("--out=", 0) == 0) {
      a.out = arg.substr(6);
    } else if (arg == "-j" || arg == "--threads") {
      a.threads = parse_threads(value_of(arg));
    } else if (arg.rfind("--threads=", 0) == 0) {
      a.threads = parse_threads(arg.substr(10));
    } else if (arg == "--set") {
      const std::string kv = value_of(arg);
      if (kv.find('=') == std::string::npos || kv.front() == '=') {
        throw UsageError("--set: found '" + kv + "'; allowed: key.path=value");
      }
      a.sets.push_back(kv);
    } else if (!arg.empty() && arg[0] == '-' && arg != "-") {
      throw UsageError("unknown option '" + arg +
                       "'; allowed: --out, --threads, --set, --quiet, --help, --version");
    } else if (a.verb.empty()) {
      if (!is_verb(arg)) {
        throw UsageError("unknown command '" + arg + "'; allowed: run, graph, info");
      }
      a.verb = arg;
    } else {
      a.positional.push_back(arg);
    }
  }
  if (a.help || a.version) return a;
  if (a.verb.empty()) throw UsageError("no command given; allowed: run, graph, info");
  if (a.positional.size() != 1) {
    const char* what = a.verb == "info" ? "RUN.h5" : "SCENE.toml";
    throw UsageError(a.verb + ": expected one " + what + ", found " +
                     std::to_string(a.positional.size()) + " arguments");
  }
  if (a.verb == "info" && (!a.sets.empty() || a.threads != 0 || a.out)) {
    throw UsageError("info: takes only RUN.h5 (no --set, --threads or --out)");
  }
  return a;
}

std::string usage(const std::string& verb) {
  if (verb == "run") {
    return "usage: htmsph run SCENE.toml [--out DIR] [--threads N] [--set key=value ...] [--quiet]\n"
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
           "\n"
           "Exit codes: 0 done, 2 bad input (scene, option), 1 the run failed.\n";
  }
  if (verb == "graph") {
    return "usage: htmsph graph SCENE.toml [--set key=value ...] [--out FILE]\n"
           "\n"
           "Print the step's kernel graph as Graphviz DOT: each kernel with the fields it\n"
           "reads and writes, edges labelled with the fields that order them.\n"
           "  dot -Tpng graph.dot -o graph.png   draws it.\n";
  }
  if (verb == "info") {
    return "usage: htmsph info RUN.h5\n"
           "\n"
           "Print what a result file holds: engine version and revision, seed, threads,\n"
           "particles, frames (step, time, datasets) and monitors.\n"
           "A missing, damaged or truncated file is reported by name, exit code 2.\n";
  }
  return "htmsph: coupled hydro-thermo-mechanical TLF-SPH for fractured rock\n"
         "\n"
         "usage: htmsph COMMAND [options]\n"
         "\n"
         "commands:\n"
         "  run SCENE.toml     run a scene, write results (htmsph run --help)\n"
         "  graph SCENE.toml   print the step's kernel graph as DOT\n"
         "  info RUN.h5        describe a result file\n"
         "\n"
         "  --help             this text, or a command's help: htmsph run --help\n"
         "  --version          engine version and git revision\n";
}

}  // namespace htmsph::cli
