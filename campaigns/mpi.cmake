# MPI backend (issue 6). MPI is kept out of `rotorsweep` itself: linking libmpi adds several ms to
# every process start and every run starts a `rotorsweep worker` (docs/performance.md, Cluster).
# `rotorsweep --backend mpi` execs the launcher `rotorsweep-mpi`, built beside it (cli/CMakeLists.txt:
# its main is cli/mpi_main.cc). Included from campaigns/CMakeLists.txt.
target_sources(rs_campaigns PRIVATE ${CMAKE_CURRENT_LIST_DIR}/mpi_launch.cc)

find_package(MPI COMPONENTS C)
if(NOT MPI_C_FOUND)
  message(WARNING "MPI (C) not found: rotorsweep-mpi is not built and --backend mpi is unavailable "
                  "(install libopenmpi-dev: scripts/install-deps)")
  return()
endif()
rs_library(rs_campaigns_mpi
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/mpi_executor.cc
  PUBLIC_LINK rs_campaigns
  PRIVATE_LINK MPI::MPI_C fmt::fmt nlohmann_json::nlohmann_json)
# The C API only: Open MPI's mpi.h would pull in its deprecated C++ bindings from C++ sources.
target_compile_definitions(rs_campaigns_mpi PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
