#pragma once
// htmsph sweep under mpirun (docs/SWEEP.md, "Across machines"): the cases of one sweep
// spread over the ranks of an MPI job. No MPI type appears here: MPI is confined to
// sweep_mpi.cpp, built into the htmsph_sweep_mpi library when CMake finds MPI
// (HTMSPH_MPI); launched_ranks lives in sweep_run.cpp and needs no MPI.
#include <functional>
#include <optional>
#include <vector>

#include "engine/sweep/sweep_file.hpp"
#include "engine/sweep/sweep_run.hpp"

namespace htmsph::sweep {

/// The number of ranks an MPI launcher started this process among, from the environment
/// it sets (OMPI_COMM_WORLD_SIZE of Open MPI's mpirun, PMI_SIZE of MPICH's and Intel MPI's
/// hydra); 1 when there is none (not under mpirun, or a malformed value).
int launched_ranks();

/// This process's rank among them, from the same environment (0 when there is none).
int launched_rank();

/// A sweep ready to run: the sweep file read and every case's scene resolved.
struct PreparedSweep {
  SweepSpec spec;
  std::vector<Case> cases;
};

/// Run one sweep over the ranks of this MPI job; MPI is initialised and finalised here.
/// Rank 0 alone calls `prepare` (reads and checks the sweep), takes DIR's lock, resumes as
/// run_sweep does, hands the pending cases out one at a time to whichever slot is free,
/// its own slots included (each rank runs options.jobs x options.threads, or what its
/// cores allow: the CPU affinity the launcher gave it, shared among the ranks of a node
/// when it gave none), and writes DIR/sweep.csv and DIR/sweep.h5 as results come in. The
/// other ranks run the cases they are sent (child processes, committed into the shared
/// DIR/cases) and report how each ended.
///
/// On rank 0: returns the report, or throws what prepare or the sweep threw, once every
/// rank knows. On the other ranks: nullopt, with `exit_code` set to the code rank 0 exits
/// with (0 every case recorded, 2 bad input, 1 the sweep could not go on); they print
/// nothing. `htmsph sweep` exits 0 on those ranks whatever the code: a rank exiting
/// non-zero first makes mpirun kill the others, rank 0 among them before it printed.
std::optional<SweepReport> run_sweep_mpi(const std::function<PreparedSweep()>& prepare, const SweepOptions& options,
                                         int& exit_code);

}  // namespace htmsph::sweep
