#pragma once
// `rotorsweep optimize CAMPAIGN --out DIR` and `rotorsweep worst-case CAMPAIGN --out DIR`
// (docs/optimize.md): thin layers over optimize/. Registered in cli.cc.
#include <string>
#include <vector>

#include "campaigns/executor_factory.h"

namespace rotorsweep::cli {

struct OptimizeCommandOptions {
  std::vector<std::string> files;  // the campaign file (with /optimize or /worst_case), merged in order
  std::vector<std::string> sets;   // "/pointer=value" on the campaign document
  std::string out;                 // the optimisation directory
  int workers = 0;                 // 0: the campaign's execution.workers (0 there: every core)
  std::string backend = "local";   // local | slurm (job arrays) | mpi (under mpirun, through rotorsweep-mpi)
  // --backend slurm (campaigns/slurm_executor.h): as `run`'s flags; "" / -1: not given (defaults)
  std::string slurm_partition, slurm_account, slurm_time, slurm_mem, slurm_extra;
  int runs_per_task = -1;
  int slurm_max_running = -1;
  std::string launch = "pool";     // pool | fork | spawn
  bool quiet = false;              // no line per evaluation
  campaigns::ExecutorFactory mpi_executor;  // --backend mpi: the MPI executor (rank 0)
};

// Exit 0 done (a feasible optimum / a worst case found), 2 bad input (nothing written), 3 no
// feasible design or runs without results, 130 interrupted (run the same command to resume).
int Optimize(const OptimizeCommandOptions& options);
int WorstCase(const OptimizeCommandOptions& options);

}  // namespace rotorsweep::cli
