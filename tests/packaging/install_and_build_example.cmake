# cmake -DBUILD_DIR=... -DEXAMPLE_DIR=... -DWORK_DIR=... -DCXX_COMPILER=... -DBUILD_TYPE=...
#       -P install_and_build_example.cmake
# Installs BUILD_DIR into WORK_DIR/prefix, builds EXAMPLE_DIR against it in
# WORK_DIR/example and runs the example. Any failing step fails the script.
foreach(variable BUILD_DIR EXAMPLE_DIR WORK_DIR CXX_COMPILER)
  if(NOT ${variable})
    message(FATAL_ERROR "install_and_build_example.cmake: -D${variable}=... is required")
  endif()
endforeach()
if(NOT BUILD_TYPE)
  set(BUILD_TYPE Release)
endif()
set(prefix ${WORK_DIR}/prefix)
set(example_build ${WORK_DIR}/example)
file(REMOVE_RECURSE ${WORK_DIR})

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE output ERROR_VARIABLE output)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "${what} failed (${status}):\n${output}")
  endif()
  message(STATUS "${what}: done")
endfunction()

run("install into ${prefix}" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} --config ${BUILD_TYPE})
foreach(installed lib/cmake/fdcosim/fdcosim-config.cmake lib/cmake/fdcosim/fdcosim-config-version.cmake
                  include/fdcosim/dem/engine/simulation.hpp include/fdcosim/common/hdf5_file.hpp bin/fdcosim)
  if(NOT EXISTS ${prefix}/${installed})
    message(FATAL_ERROR "the install has no ${installed}")
  endif()
endforeach()

# fdcosim::fe brings deal.II's ~200 libraries onto the link line: GNU ld
# takes about a minute over them, gold a few seconds.
set(linker_flags)
find_program(GOLD_LINKER ld.gold)
if(GOLD_LINKER)
  set(linker_flags -DCMAKE_EXE_LINKER_FLAGS=-fuse-ld=gold)
endif()
# Only the prefix: no package registry, so no other fdcosim can be found.
run("configure the example" ${CMAKE_COMMAND} -S ${EXAMPLE_DIR} -B ${example_build}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=${BUILD_TYPE} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF ${linker_flags})
file(STRINGS ${example_build}/CMakeCache.txt found REGEX "^fdcosim_DIR:")
if(NOT found STREQUAL "fdcosim_DIR:PATH=${prefix}/lib/cmake/fdcosim")
  message(FATAL_ERROR "the example found another fdcosim package: ${found}")
endif()
run("build the example" ${CMAKE_COMMAND} --build ${example_build} --config ${BUILD_TYPE})
run("run the example" ${example_build}/example_participant)
