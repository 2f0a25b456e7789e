// htmsph: the command line. Exit codes: 0 ok, 2 bad input, 1 run failure.
#include <unistd.h>

#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>

#include "engine/graph/step_graph.hpp"
#include "engine/sim/run_error.hpp"
#include "engine/io/result_file.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/simulation.hpp"
#include "engine/version.hpp"
#include "tools/htmsph/cli_args.hpp"

namespace {

constexpr int exit_ok = 0;
constexpr int exit_failure = 1;
constexpr int exit_bad_input = 2;

int cmd_run(const htmsph::cli::Args& a) {
  htmsph::Scene scene = htmsph::load_scene(a.positional[0], a.sets);
  htmsph::Simulation sim(std::move(scene));
  htmsph::RunOptions opt;
  opt.out_dir = a.out.value_or("out");
  opt.threads = a.threads;
  opt.log = a.quiet ? nullptr : &std::cerr;
  opt.terminal = isatty(fileno(stderr)) != 0;
  const htmsph::RunSummary s = sim.run(opt);
  if (!a.quiet) {
    std::cerr << "wrote " << s.result.string() << " (" << s.frames << " frames)\n";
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
  if (args.version) {
    std::cout << "htmsph " << htmsph::version() << " (" << htmsph::git_revision() << ")\n";
    return exit_ok;
  }
  if (args.help) {
    std::cout << htmsph::cli::usage(args.verb);
    return exit_ok;
  }
  try {
    if (args.verb == "run") return cmd_run(args);
    if (args.verb == "graph") return cmd_graph(args);
    return cmd_info(args);
  } catch (const htmsph::SceneError& e) {
    std::cerr << "htmsph: " << e.what() << "\n";
    return exit_bad_input;
  } catch (const htmsph::ResultFileError& e) {
    std::cerr << "htmsph: " << e.what() << "\n";
    return exit_failure;
  } catch (const htmsph::RunError& e) {
    std::cerr << "htmsph " << args.verb << ": stopped at " << e.what()
              << "\n(the frames written so far are kept)\n";
    return exit_failure;
  } catch (const std::exception& e) {
    std::cerr << "htmsph " << args.verb << ": failed: " << e.what() << "\n";
    return exit_failure;
  }
}
