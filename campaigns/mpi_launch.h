#pragma once
// How `--backend mpi` reaches MPI without linking it into `rotorsweep` (issue 6).
//
// Linking Open MPI into an executable loads libmpi, libopen-rte, libopen-pal, hwloc, libevent and
// libudev at every start: measured here that adds several milliseconds to each process start
// (docs/performance.md, "Cluster"), and every run of every backend starts one `rotorsweep worker`
// process. So MPI lives in a separate launcher, `rotorsweep-mpi`, installed beside `rotorsweep`:
//
//   mpirun -n K rotorsweep run campaign.json --out OUT --backend mpi
//     each rank starts the plain rotorsweep, which sees --backend mpi and execv()s
//     rotorsweep-mpi with the same arguments (same pid, so mpirun still tracks the rank);
//     rotorsweep-mpi (cli/mpi_main.cc) calls MPI_Init; rank 0 runs the ordinary command line
//     (cli::Main) with the MPI executor (campaigns/mpi_executor.h) passed in, the other ranks
//     serve runs.
//
// The plain rotorsweep is given no MPI executor, so `--backend mpi` there means: exec the launcher.
namespace rotorsweep::campaigns {

/// Replaces this process by `rotorsweep-mpi` (beside /proc/self/exe) with this process's own
/// arguments (/proc/self/cmdline). Returns only by throwing std::runtime_error (launcher missing
/// or not executable: the message says where it was looked for).
[[noreturn]] void ExecMpiLauncher();

}  // namespace rotorsweep::campaigns
