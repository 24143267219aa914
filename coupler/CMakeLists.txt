# coupler/: the coupler process (fdcosim_coupler + fdcosim-coupler) and the
# fdcosim launcher that starts the coupler and the solvers.

add_library(fdcosim_coupler
  src/settings.cpp
  src/curve_guard.cpp
  src/interface_map.cpp
  src/timeline.cpp
  src/trace.cpp
  src/coupler.cpp
  src/checkpoint_store.cpp
  src/coupler_checkpoint.cpp
  src/replay.cpp)
target_include_directories(fdcosim_coupler PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fdcosim_coupler PUBLIC fdcosim_protocol fdcosim_case fdcosim_link_security PRIVATE fdcosim_common nlohmann_json::nlohmann_json)
target_sources(fdcosim_coupler PRIVATE src/endpoints.cpp)
fdcosim_build_options(fdcosim_coupler)

add_executable(fdcosim-coupler apps/coupler_main.cpp)
target_link_libraries(fdcosim-coupler PRIVATE fdcosim_coupler)
fdcosim_build_options(fdcosim-coupler)

# The launcher: process management, progress line, run/check commands, and
# the stage cache of multi-stage scenes.
add_library(fdcosim_launcher
  src/child_process.cpp
  src/progress.cpp
  src/supervisor.cpp
  src/stage_runs.cpp
  src/report.cpp
  src/case_check.cpp
  src/run_case.cpp
  src/ensemble.cpp
  src/delegated_commands.cpp
  src/stage_cache.cpp
  src/stage_pipeline.cpp
  src/case_overrides.cpp
  src/resume.cpp
  src/placement.cpp
  src/mpi_command.cpp
  src/agent.cpp
  src/agent_client.cpp)
target_include_directories(fdcosim_launcher PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fdcosim_launcher PUBLIC fdcosim_coupler fdcosim_case PRIVATE PkgConfig::TOMLPP fdcosim_common
  nlohmann_json::nlohmann_json)
fdcosim_build_options(fdcosim_launcher)

# The reports the launcher writes after a run ([report] command) and the study
# runner of `fdcosim study` (tools/study.py) and the interface calibration of
# `fdcosim calibrate` on a pull-out (tools/calibrate_interface.py) live beside the executables, in
# share/fdcosim/, with Debian's python3 (which has the
# python3-h5py and python3-matplotlib that tools/setup-debian.sh installs).
find_program(FDCOSIM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT FDCOSIM_PYTHON)
  find_program(FDCOSIM_PYTHON python3 REQUIRED)
endif()
target_compile_definitions(fdcosim_launcher PRIVATE FDCOSIM_PYTHON="${FDCOSIM_PYTHON}")
foreach(script pullout_report.py ensemble_report.py plot_triaxial.py paper_reference.py energy_balance.py shear_band.py study.py study_analysis.py calibrate_interface.py)
  configure_file(${PROJECT_SOURCE_DIR}/tools/${script} ${CMAKE_BINARY_DIR}/share/fdcosim/${script} COPYONLY)
endforeach()

add_executable(fdcosim-agent apps/agent_main.cpp)
target_link_libraries(fdcosim-agent PRIVATE fdcosim_launcher)
fdcosim_build_options(fdcosim-agent)

add_executable(fdcosim apps/launcher_main.cpp)
target_link_libraries(fdcosim PRIVATE fdcosim_launcher)
fdcosim_build_options(fdcosim)
