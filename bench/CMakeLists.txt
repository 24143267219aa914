# Benchmarks print figures (ratios against the bare floor or YADE); they are
# never timed tests. Each component adds its own folder.

# Every benchmark is compiled with the build's own options, like the solvers
# (cmake/fdcosim_build_options.cmake).
add_compile_options(${FDCOSIM_BUILD_OPTIONS})

foreach(dir coupler dem fe mpi)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
