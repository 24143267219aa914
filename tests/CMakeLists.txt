# A test that is a Python script of the calling folder, run with Debian's
# python3 (FDCOSIM_PYTHON, found by coupler/CMakeLists.txt): its name, ctest
# label, timeout (s), the script, then the script's arguments.
function(fdcosim_python_test name label timeout script)
  add_test(NAME ${name} COMMAND ${FDCOSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${script} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS ${label} TIMEOUT ${timeout})
endfunction()

# Each test folder registers its own GoogleTest executables with ctest.
# Every test is compiled with the build's own options, like the solvers
# (cmake/fdcosim_build_options.cmake).
add_compile_options(${FDCOSIM_BUILD_OPTIONS})

foreach(dir common case protocol coupler launcher dem dem_mpi fe end_to_end study calibrate packaging docs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
