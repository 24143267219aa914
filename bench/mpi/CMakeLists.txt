# bench/mpi: strong and weak scaling of the DEM's MPI domain decomposition
# (scaling_bench.py), then the performance model of the whole test chamber
# from its figures (network_model.py). Nothing to build: the benchmark drives
# fdcosim-dem under the MPI launcher. `make bench-mpi` runs both; the figures
# go to BUILD/bench-mpi/.
if(NOT FDCOSIM_MPI)
  return()
endif()
add_custom_target(bench-mpi
  COMMAND ${FDCOSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scaling_bench.py $<TARGET_FILE_DIR:fdcosim-dem>
          --mpirun ${MPIEXEC_EXECUTABLE} --out ${CMAKE_BINARY_DIR}/bench-mpi
  COMMAND ${FDCOSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/network_model.py
          --measured ${CMAKE_BINARY_DIR}/bench-mpi/scaling.json --json ${CMAKE_BINARY_DIR}/bench-mpi/model.json
  DEPENDS fdcosim-dem
  USES_TERMINAL
  COMMENT "DEM MPI scaling on the anchor scene and the model of the test chamber")
