# The DEM's domain decomposition under MPI: each test_*.cpp is one program
# (its own main, MPI initialised), run by ctest under mpirun on 1 to 4 ranks
# (oversubscribed: the tests check the answer, not the speed), one OpenMP
# thread per rank. Open MPI refuses to run as root unless told (CI runs as
# root), and its waiting ranks yield the core (more ranks than cores, and
# ctest runs other tests beside them).
# The chamber's performance model (bench/mpi/network_model.py) needs no MPI
# (fdcosim_python_test: tests/CMakeLists.txt).
fdcosim_python_test(dem_mpi.network_model mpi 60 test_network_model.py ${PROJECT_SOURCE_DIR}/bench)
if(NOT FDCOSIM_MPI)
  return()
endif()
file(GLOB FDCOSIM_DEM_MPI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${FDCOSIM_DEM_MPI_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(dem_mpi_${name} ${source})
  target_include_directories(dem_mpi_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/dem)  # dem_test_scenes.hpp
  target_link_libraries(dem_mpi_${name} PRIVATE fdcosim_dem GTest::gtest)
  foreach(ranks 1 2 3 4)
    add_test(NAME dem_mpi.${name}.ranks${ranks}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe ${MPIEXEC_PREFLAGS}
                     $<TARGET_FILE:dem_mpi_${name}> ${MPIEXEC_POSTFLAGS})
    set_tests_properties(dem_mpi.${name}.ranks${ranks} PROPERTIES LABELS "dem;mpi" TIMEOUT 300
                         ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_mpi_yield_when_idle=1;FDCOSIM_TEST_STATE_DIR=${CMAKE_CURRENT_BINARY_DIR}")
  endforeach()
  # the 4-rank run saves a state that the runs on 1 to 3 ranks continue
  set_tests_properties(dem_mpi.${name}.ranks4 PROPERTIES FIXTURES_SETUP dem_mpi_state_${name})
  foreach(ranks 1 2 3)
    set_tests_properties(dem_mpi.${name}.ranks${ranks} PROPERTIES FIXTURES_REQUIRED dem_mpi_state_${name})
  endforeach()
endforeach()
