# Campaign runner benchmark: a script (it drives real processes), configured with the paths of
# this build. Run: ${build}/bench/runner_bench.sh  (needs python3 and GNU parallel).
configure_file(${CMAKE_CURRENT_LIST_DIR}/runner_bench.sh.in ${CMAKE_CURRENT_BINARY_DIR}/runner_bench.sh
               @ONLY FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
               WORLD_READ WORLD_EXECUTE)
add_executable(run_overhead_bench ${CMAKE_CURRENT_LIST_DIR}/run_overhead_bench.cc)
target_link_libraries(run_overhead_bench PRIVATE rs_campaigns rs_scenario rs_sim rs_warnings)
