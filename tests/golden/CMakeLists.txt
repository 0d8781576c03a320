# The examples' results, fingerprinted (issue 16): a refactor must leave every run file, summary and
# report.json of the templates and examples unchanged bit for bit. A change meant to alter results
# regenerates tests/golden/example_fingerprints.txt and says so in its commit (see the file's header).
if(NOT TARGET rotorsweep)
  return()
endif()
if(RS_PYTHON)
  add_test(NAME examples_fingerprint_test
           COMMAND ${CMAKE_COMMAND} -E env
                   bash -c "rm -rf \"$1\" && \"$2\" \"$3\" run \"$4\" \"$1\" --runs 4 --workers 2 && \"$2\" \"$3\" compare \"$5\" \"$1\""
                   fingerprint
                   ${CMAKE_CURRENT_BINARY_DIR}/examples_out ${RS_PYTHON}
                   ${PROJECT_SOURCE_DIR}/scripts/dev/example_fingerprints.py
                   $<TARGET_FILE:rotorsweep>
                   ${CMAKE_CURRENT_SOURCE_DIR}/example_fingerprints.txt)
  set_tests_properties(examples_fingerprint_test PROPERTIES TIMEOUT 300 PROCESSORS 2)
else()
  add_test(NAME examples_fingerprint_test COMMAND ${CMAKE_COMMAND} -E echo
           "SKIPPED: no python3 with h5py (configure with -DRS_PYTHON=/path/to/python3)")
  set_tests_properties(examples_fingerprint_test PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED")
endif()
