// rotorsweep-mpi: the MPI launcher behind `mpirun -n K rotorsweep run ... --backend mpi`
// (campaigns/mpi_launch.h). Rank 0 runs the ordinary command line with the MPI executor passed
// in; the other ranks serve runs until rank 0 releases them. Lives in cli/, above both: campaigns/
// never calls up into the command line.
#include <mpi.h>
#include <signal.h>

#include "campaigns/mpi_executor.h"
#include "cli/cli.h"

int main(int argc, char** argv) {
  // SIGCHLD stays blocked in every thread MPI starts, so only the local executor's sigtimedwait
  // on a serving rank takes it (a thread with it unblocked would swallow the wake-up).
  sigset_t chld;
  sigemptyset(&chld);
  sigaddset(&chld, SIGCHLD);
  pthread_sigmask(SIG_BLOCK, &chld, nullptr);
  MPI_Init(&argc, &argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  int code = 0;
  if (rank == 0) {
    code = rotorsweep::cli::Main(argc, argv,
                                 [](const rotorsweep::campaigns::LocalExecutorOptions& setup) {
                                   return rotorsweep::campaigns::MakeMpiExecutor(setup);
                                 });
    rotorsweep::campaigns::MpiReleaseServers();
  } else {
    code = rotorsweep::campaigns::MpiServeRuns();
  }
  MPI_Finalize();
  return code;
}
