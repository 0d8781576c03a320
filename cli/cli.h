#pragma once
// Entry point of the `rotorsweep` command line. main() only calls this.
#include "campaigns/executor_factory.h"

namespace rotorsweep::cli {

/// Parses and runs one command line; returns the process exit code (cli/exit_codes.h).
/// `mpi_executor`: the executor of `--backend mpi`, given by rotorsweep-mpi on rank 0
/// (cli/mpi_main.cc); empty in the plain rotorsweep, where `--backend mpi` execs rotorsweep-mpi.
int Main(int argc, char** argv, const campaigns::ExecutorFactory& mpi_executor = {});

}  // namespace rotorsweep::cli
