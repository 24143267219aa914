# The coupled pull-out end to end: launcher, coupler, FE and DEM processes.
# Debian's python3 is the one with python3-h5py (tools/setup-debian.sh); a
# python3 earlier on PATH (a pyenv, a venv) may not have it.
find_program(FDCOSIM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT FDCOSIM_PYTHON)
  find_program(FDCOSIM_PYTHON python3 REQUIRED)
endif()
add_test(NAME end_to_end.pullout_tiny
         COMMAND ${FDCOSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_pullout_end_to_end.py
                 ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_SOURCE_DIR}/pullout_tiny.toml
                 ${CMAKE_CURRENT_BINARY_DIR}/pullout_tiny_work)
set_tests_properties(end_to_end.pullout_tiny PROPERTIES LABELS end_to_end TIMEOUT 1200)

# Every coupling scheme the coupler accepts meets serial's answer on the tiny
# case within the stated 2 %; the lagged ones are refused with their error.
add_test(NAME end_to_end.coupling_schemes
         COMMAND ${FDCOSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_coupling_schemes.py
                 ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_SOURCE_DIR}/pullout_tiny.toml
                 ${CMAKE_CURRENT_BINARY_DIR}/coupling_schemes_work)
set_tests_properties(end_to_end.coupling_schemes PROPERTIES LABELS end_to_end TIMEOUT 600)

# Coupled checkpoints: a run killed (SIGKILL) at a random moment in its
# coupler, FE, DEM or launcher, then resumed with `fdcosim run --resume`,
# ends with the same summary numbers and time series, bit for bit, as the
# run left alone (tools/kill_and_resume.py; 4 trials here, one per victim,
# and the full-disk trial; 20 in bench/checkpoint/README.md).
add_test(NAME end_to_end.kill_and_resume
         COMMAND ${FDCOSIM_PYTHON} ${PROJECT_SOURCE_DIR}/tools/kill_and_resume.py
                 ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_SOURCE_DIR}/pullout_tiny.toml
                 --work ${CMAKE_CURRENT_BINARY_DIR}/kill_and_resume_work --trials 4 --seed 7 --full-disk)
set_tests_properties(end_to_end.kill_and_resume PROPERTIES LABELS end_to_end TIMEOUT 900)

# The tiny case with the coupler, the FE and the DEM in three network
# namespaces over tcp: bitwise the local run's results, and a clean stop of
# every process when the DEM host's link is cut. Needs root (skipped otherwise).
add_test(NAME end_to_end.tcp_namespaces
         COMMAND ${FDCOSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_tcp_namespaces.py
                 ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_SOURCE_DIR}/pullout_tiny.toml
                 ${CMAKE_CURRENT_BINARY_DIR}/tcp_namespaces_work)
set_tests_properties(end_to_end.tcp_namespaces PROPERTIES LABELS end_to_end TIMEOUT 600 SKIP_RETURN_CODE 77)

# The tiny case with its DEM on 2 MPI ranks ([dem] ranks = 2) against one
# rank: round-off until the flow amplifies it, the peak within 8 %, every
# output written (test_dem_ranks.py says why these bounds). Skipped without mpirun.
add_test(NAME end_to_end.dem_ranks
         COMMAND ${FDCOSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_dem_ranks.py
                 ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_SOURCE_DIR}/pullout_tiny.toml
                 ${CMAKE_CURRENT_BINARY_DIR}/dem_ranks_work)
set_tests_properties(end_to_end.dem_ranks PROPERTIES LABELS "end_to_end;mpi" TIMEOUT 600 SKIP_RETURN_CODE 77
                     ENVIRONMENT "OMPI_MCA_mpi_yield_when_idle=1")  # its ranks yield the cores the other tests use

# The tiny case over two packings ([ensemble]): each seed its own run and
# packing, the case's answer their mean; a bad seed list refused first.
add_test(NAME end_to_end.ensemble
         COMMAND ${FDCOSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_ensemble.py
                 ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_SOURCE_DIR}/pullout_tiny.toml
                 ${CMAKE_CURRENT_BINARY_DIR}/ensemble_work)
set_tests_properties(end_to_end.ensemble PROPERTIES LABELS end_to_end TIMEOUT 600)
