# Scripted test peers (tests only) and the coupler's tests.
add_library(fdcosim_test_peers STATIC scripted_peers.cpp coupled_run.cpp)
target_include_directories(fdcosim_test_peers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fdcosim_test_peers PUBLIC fdcosim_coupler fdcosim_participant fdcosim_common Threads::Threads)

add_executable(test_coupler test_coupler_lockstep.cpp test_interface_map.cpp test_settings.cpp test_trace_replay.cpp
  test_checkpoints.cpp)
target_link_libraries(test_coupler PRIVATE fdcosim_test_peers GTest::gtest_main)
gtest_discover_tests(test_coupler DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60 LABELS coupler)

add_executable(fdcosim-test-peer test_peer_main.cpp)
target_link_libraries(fdcosim-test-peer PRIVATE fdcosim_test_peers)

add_executable(test_coupler_failures test_coupler_failures.cpp test_coupler_security.cpp peer_process.cpp)
target_link_libraries(test_coupler_failures PRIVATE fdcosim_test_peers GTest::gtest_main)
target_compile_definitions(test_coupler_failures PRIVATE FDCOSIM_TEST_PEER="$<TARGET_FILE:fdcosim-test-peer>")
add_dependencies(test_coupler_failures fdcosim-test-peer)
gtest_discover_tests(test_coupler_failures DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60 LABELS coupler)

add_executable(test_launcher test_launcher.cpp test_launcher_parts.cpp test_resume_keys.cpp test_agent.cpp peer_process.cpp)
target_link_libraries(test_launcher PRIVATE fdcosim_launcher GTest::gtest_main)
target_compile_definitions(test_launcher PRIVATE FDCOSIM_TEST_PEER="$<TARGET_FILE:fdcosim-test-peer>"
  FDCOSIM_LAUNCHER="$<TARGET_FILE:fdcosim>" FDCOSIM_COUPLER="$<TARGET_FILE:fdcosim-coupler>")
add_dependencies(test_launcher fdcosim-test-peer fdcosim fdcosim-coupler fdcosim-agent fdcosim-dem)
gtest_discover_tests(test_launcher DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 LABELS coupler)
