# Tests of the deal.II pipe solver (fe_solver/). Each test file states the
# physics it checks and why its tolerance is what it is.
set(fe_tests
  test_pipe_mesh
  test_materials
  test_patch
  test_static_relaxation
  test_ring_bending
  test_local_damping
  test_stable_step
  test_energy
  test_standalone_run
  test_deferred_step
  test_pullout_summary
)
foreach(name ${fe_tests})
  add_executable(fe_${name} ${name}.cpp)
  target_link_libraries(fe_${name} PRIVATE fdcosim_fe GTest::gtest_main)
  gtest_discover_tests(fe_${name} TEST_PREFIX "fe." DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fe)
endforeach()

# fdcosim-fe as a participant of the real coupler (with a stand-in DEM).
add_executable(fe_test_coupled_run test_coupled_run.cpp)
target_link_libraries(fe_test_coupled_run PRIVATE fdcosim_fe fdcosim_coupler fdcosim_participant GTest::gtest_main)
gtest_discover_tests(fe_test_coupled_run TEST_PREFIX "fe." DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fe)

# The FE's part of a coupled checkpoint (it edits a part's HDF5 attributes
# through fdcosim_common to check the refusals).
add_executable(fe_test_coupled_checkpoint test_coupled_checkpoint.cpp)
target_link_libraries(fe_test_coupled_checkpoint PRIVATE fdcosim_fe fdcosim_common GTest::gtest_main)
gtest_discover_tests(fe_test_coupled_checkpoint TEST_PREFIX "fe." DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fe)
