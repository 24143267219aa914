# fe_solver/: the deal.II pipe (library fdcosim_fe + process fdcosim-fe).
# deal.II is seen by fdcosim_fe_mesh only (one translation unit: the mesh and
# its precomputed element data); the explicit loop is plain C++. deal.II is
# found by the top CMakeLists.txt, beside the other dependencies.

add_library(fdcosim_fe_mesh STATIC src/pipe_model_builder.cpp)
target_include_directories(fdcosim_fe_mesh PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(fdcosim_fe_mesh PUBLIC cxx_std_17)
target_include_directories(fdcosim_fe_mesh SYSTEM PRIVATE ${DEAL_II_INCLUDE_DIRS})
target_link_libraries(fdcosim_fe_mesh PRIVATE ${DEAL_II_TARGET_RELEASE})
set_target_properties(fdcosim_fe_mesh PROPERTIES POSITION_INDEPENDENT_CODE ON)
fdcosim_build_options(fdcosim_fe_mesh)

add_library(fdcosim_fe STATIC
  src/materials/linear_elastic.cpp
  src/materials/secant_modulus_law.cpp
  src/materials/kondner_hyperbolic.cpp
  src/materials/strain_stiffening.cpp
  src/materials/material_registry.cpp
  src/incompatible_modes.cpp
  src/internal_force.cpp
  src/tangent_stiffness.cpp
  src/explicit_solver.cpp
  src/fe_case.cpp
  src/pipe_loading.cpp
  src/pipe_monitors.cpp
  src/pipe_simulation.cpp
  src/step_benchmark.cpp
  src/results_writer.cpp
  src/asce_axial_force.cpp
  src/pullout_summary.cpp
  src/run_recorder.cpp
  src/standalone_run.cpp
  src/coupled_step.cpp
  src/coupled_checkpoint.cpp
  src/coupled_run.cpp
)
add_library(fdcosim::fe ALIAS fdcosim_fe)
target_include_directories(fdcosim_fe PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(fdcosim_fe PUBLIC cxx_std_17)
# The serial HDF5 (hdf5::hdf5, the one behind fdcosim_common) before deal.II,
# which drags in the MPI build of the same library: the serial one must be
# found first at run time.
# nlohmann_json: the run's summary (pullout_summary.hpp) is a JSON object.
target_link_libraries(fdcosim_fe PUBLIC fdcosim_case hdf5::hdf5 fdcosim_fe_mesh nlohmann_json::nlohmann_json
                                  PRIVATE fdcosim_common fdcosim_participant Eigen3::Eigen)
fdcosim_build_options(fdcosim_fe)

add_executable(fdcosim-fe app/main.cpp)
target_link_libraries(fdcosim-fe PRIVATE fdcosim_fe)
target_compile_definitions(fdcosim-fe PRIVATE FDCOSIM_VERSION="${PROJECT_VERSION}")
fdcosim_build_options(fdcosim-fe)
