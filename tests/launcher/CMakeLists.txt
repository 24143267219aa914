add_executable(test_launcher_stages test_stage_cache.cpp test_stage_pipeline.cpp test_case_overrides.cpp
  test_ensemble.cpp)
target_link_libraries(test_launcher_stages PRIVATE fdcosim_launcher GTest::gtest_main)
gtest_discover_tests(test_launcher_stages TEST_PREFIX "launcher." PROPERTIES LABELS launcher)

# --set overrides end to end: the real launcher, coupler and DEM solver, the
# scripted peer (tests/coupler) standing in for the solvers of a coupled run.
add_executable(test_launcher_overrides test_launcher_overrides.cpp)
target_link_libraries(test_launcher_overrides PRIVATE GTest::gtest_main)
target_compile_definitions(test_launcher_overrides PRIVATE FDCOSIM_TEST_PEER="$<TARGET_FILE:fdcosim-test-peer>"
  FDCOSIM_LAUNCHER="$<TARGET_FILE:fdcosim>" FDCOSIM_COUPLER="$<TARGET_FILE:fdcosim-coupler>"
  FDCOSIM_DEM="$<TARGET_FILE:fdcosim-dem>")
add_dependencies(test_launcher_overrides fdcosim-test-peer fdcosim fdcosim-coupler fdcosim-dem)
gtest_discover_tests(test_launcher_overrides TEST_PREFIX "launcher." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 LABELS launcher)

# The DEM on several MPI ranks: the command line, the agent's reading of it,
# the check's errors, and a real mpirun stopped through the launcher.
add_executable(test_launcher_mpi test_mpi_command.cpp)
target_link_libraries(test_launcher_mpi PRIVATE fdcosim_launcher GTest::gtest_main)
target_compile_definitions(test_launcher_mpi PRIVATE FDCOSIM_LAUNCHER="$<TARGET_FILE:fdcosim>")
add_dependencies(test_launcher_mpi fdcosim)
gtest_discover_tests(test_launcher_mpi TEST_PREFIX "launcher." PROPERTIES TIMEOUT 120 LABELS launcher)
