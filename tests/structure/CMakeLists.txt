# The one-way layering core ← dispersions ← campaigns ← reduce ← cli, on the tree's includes
# (issue 16; ARCHITECTURE.md §2). CMake's target links enforce the same for linking.
add_test(NAME structure_layering_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.sh ${PROJECT_SOURCE_DIR})
