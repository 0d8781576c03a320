# Cluster backends against the real engines (issue 6): a private single-node Slurm started by the
# test itself (scripts/cluster/slurm-up) and Open MPI's mpirun. Both run in `make test`; as a
# non-root user they skip loudly (exit 77); a missing package fails with its name.
if(NOT TARGET rotorsweep)
  return()
endif()
add_test(NAME cluster_slurm_backend
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_backend_test.sh $<TARGET_FILE:rotorsweep>)
add_test(NAME cluster_mpi_backend
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_backend_test.sh $<TARGET_FILE:rotorsweep>)
# Growing a campaign on the real backends (issue 14: extend, run --until-decided, resume after an
# interruption) and the accounting after cancel, crash and requeue (issue 18, item 1).
add_test(NAME cluster_slurm_grow
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_grow_test.sh $<TARGET_FILE:rotorsweep>)
add_test(NAME cluster_mpi_grow
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_grow_test.sh $<TARGET_FILE:rotorsweep>)
add_test(NAME cluster_slurm_accounting
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_accounting_test.sh $<TARGET_FILE:rotorsweep>)
# Two cores each: they time real schedulers, and the Slurm node offers every core of the machine.
set_tests_properties(cluster_slurm_backend cluster_mpi_backend cluster_slurm_grow cluster_mpi_grow
                     cluster_slurm_accounting PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 300 PROCESSORS 2 LABELS cluster RESOURCE_LOCK rs_cluster)
