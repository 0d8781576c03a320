#pragma once
// The type by which a program hands an executor of its own to the supervisor (SuperviseOptions::
// make_executor) or to the command line (cli::Main): rotorsweep-mpi passes the MPI executor this
// way. Declared apart from executor.h so that cli/cli.h and main() need not include the campaign
// headers.
#include <functional>
#include <memory>

namespace rotorsweep::campaigns {

class Executor;
struct LocalExecutorOptions;

/// Builds an executor from the local executor's options (worker command, worker count, per-attempt
/// timeout).
using ExecutorFactory = std::function<std::unique_ptr<Executor>(const LocalExecutorOptions&)>;

}  // namespace rotorsweep::campaigns
