# optimize and worst-case end to end (they drive ${RS_BINARY_DIR}/cli/rotorsweep).
if(NOT TARGET rotorsweep)
  return()
endif()
rs_test(optimize_test SOURCES optimize_test.cc LINK nlohmann_json::nlohmann_json TIMEOUT 900)
add_dependencies(optimize_test rotorsweep)
# The quantile, statistics and constraint values the optimiser sees, on a hand-made table.
rs_test(optimize_constraint_test SOURCES constraint_test.cc LINK rs_optimize)
# optimize and worst-case on --backend mpi and --backend slurm give local's result bit for bit
# (a private single-node Slurm and mpirun, as tests/cluster; root only, else skipped with 77).
foreach(backend mpi slurm)
  add_test(NAME optimize_cluster_${backend}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/optimize_cluster_test.sh $<TARGET_FILE:rotorsweep> ${backend})
  set_tests_properties(optimize_cluster_${backend} PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 300 PROCESSORS 2 LABELS cluster RESOURCE_LOCK rs_cluster)
endforeach()
