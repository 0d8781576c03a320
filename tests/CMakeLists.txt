# Tests mirror the source tree. A folder's tests are added once its CMakeLists.txt exists.
foreach(sub core dispersions campaigns reduce cli cluster docs validation golden)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
