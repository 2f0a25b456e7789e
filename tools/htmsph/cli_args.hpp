#pragma once
// Command-line arguments of htmsph: verb, positional arguments and options, checked.
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace htmsph::cli {

/// A command line that cannot be used (exit code 2).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Args {
  std::string verb;                     // run, sweep, graph, info, validate; empty with --help / --version
  std::vector<std::string> positional;  // SCENE.toml, SWEEP.toml or RUN.h5
  std::optional<std::string> out;       // --out DIR (run) or FILE (graph)
  int threads = 0;                      // --threads N (0: all cores; sweep: per case)
  int jobs = 0;                         // sweep --jobs N: concurrent cases (0: from the cores)
  bool retry_failed = false;            // sweep --retry-failed
  bool no_link_reuse = false;           // sweep --no-link-reuse: every case builds its links
  int shard = 0, shards = 0;            // sweep --shard I/N: the cases of index % N == I (N 0: all)
  bool merge = false;                   // sweep --merge: the summary of DIR's cases, nothing run
  std::optional<std::string> link_cache;  // run --link-cache DIR: read / write the links there
  std::optional<std::string> resume;    // run --resume DIR: continue from DIR's checkpoint
  std::vector<std::string> sets;        // --set key=value, in order
  bool help = false;
  bool version = false;
  bool quiet = false;
  bool quick = false;                   // validate --quick: the small sizes
  std::vector<std::string> cases;       // validate --case NAME ...: those cases only
  std::optional<std::string> csv;       // validate --csv FILE: the table as CSV
  double tolerance_factor = 1;          // validate --tolerance-factor F: every tolerance x F
  bool convergence = false;             // validate --convergence: the convergence study into --out DIR
  bool stability = false;               // validate --stability: the explicit step's stability map
};

/// Parse argv. Throws UsageError naming the argument, what was found and what is allowed.
Args parse_args(int argc, const char* const* argv);

/// The help text of a verb ("" for the overview).
std::string usage(const std::string& verb);

}  // namespace htmsph::cli
