# The build's own compiler choices: optimisation, the optional -march=native
# and the warnings. Each fdcosim target takes them PRIVATE
# (fdcosim_build_options(target)); tests/ and bench/ take them for every
# target of their folders. None of them reaches a project that uses the
# installed package. A Release build is -O3 even when CMAKE_CXX_FLAGS_RELEASE
# says less.
set(FDCOSIM_BUILD_OPTIONS $<$<CONFIG:Release>:-O3> $<$<BOOL:${FDCOSIM_NATIVE}>:-march=native> -Wall -Wextra)

function(fdcosim_build_options)
  foreach(target ${ARGN})
    target_compile_options(${target} PRIVATE ${FDCOSIM_BUILD_OPTIONS})
  endforeach()
endfunction()
