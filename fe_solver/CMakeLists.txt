# fe_solver/: the deal.II pipe (library fdcosim_fe + process fdcosim-fe).
# deal.II is seen by fdcosim_fe_mesh only (one translation unit: the mesh and
# its precomputed element data); the explicit loop is plain C++.
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR})
if(NOT TARGET ${DEAL_II_TARGET_RELEASE})
  include(${DEAL_II_TARGET_CONFIG})  # the imported deal.II targets with their dependencies
endif()

add_library(fdcosim_fe_mesh STATIC src/pipe_model_builder.cpp)
target_include_directories(fdcosim_fe_mesh PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(fdcosim_fe_mesh SYSTEM PRIVATE ${DEAL_II_INCLUDE_DIRS})
target_link_libraries(fdcosim_fe_mesh PRIVATE ${DEAL_II_TARGET_RELEASE})
set_target_properties(fdcosim_fe_mesh PROPERTIES POSITION_INDEPENDENT_CODE ON)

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
  src/h5_file.cpp
  src/results_writer.cpp
  src/asce_axial_force.cpp
  src/pullout_summary.cpp
  src/run_recorder.cpp
  src/standalone_run.cpp
  src/coupled_run.cpp
)
target_include_directories(fdcosim_fe PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# fdcosim_hdf5 (serial HDF5) before deal.II, which drags in the MPI build of
# the same library: the serial one must be found first at run time.
target_link_libraries(fdcosim_fe PUBLIC fdcosim_case fdcosim_hdf5 fdcosim_fe_mesh nlohmann_json::nlohmann_json
                                  PRIVATE fdcosim_participant Eigen3::Eigen)

add_executable(fdcosim-fe app/main.cpp)
target_link_libraries(fdcosim-fe PRIVATE fdcosim_fe)
target_compile_definitions(fdcosim-fe PRIVATE FDCOSIM_VERSION="${PROJECT_VERSION}")
