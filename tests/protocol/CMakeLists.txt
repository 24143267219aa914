add_executable(test_protocol_codec test_header_codec.cpp test_messages.cpp)
target_link_libraries(test_protocol_codec PRIVATE fdcosim_protocol GTest::gtest_main)
gtest_discover_tests(test_protocol_codec DISCOVERY_TIMEOUT 30 PROPERTIES LABELS protocol)

# The fuzz test, with the protocol and coupler sources compiled into it under
# AddressSanitizer + UBSan (option FDCOSIM_SANITIZED_TESTS).
set(fuzz_sources test_fuzz.cpp ${FDCOSIM_PROTOCOL_SOURCES} ${FDCOSIM_PARTICIPANT_SOURCES}
    ${PROJECT_SOURCE_DIR}/coupler/src/coupler.cpp ${PROJECT_SOURCE_DIR}/coupler/src/interface_map.cpp
    ${PROJECT_SOURCE_DIR}/coupler/src/timeline.cpp ${PROJECT_SOURCE_DIR}/coupler/src/trace.cpp
    ${PROJECT_SOURCE_DIR}/coupler/src/settings.cpp ${PROJECT_SOURCE_DIR}/coupler/src/endpoints.cpp
    ${PROJECT_SOURCE_DIR}/coupler/src/checkpoint_store.cpp ${PROJECT_SOURCE_DIR}/coupler/src/coupler_checkpoint.cpp
    ${PROJECT_SOURCE_DIR}/coupler/src/curve_guard.cpp ${PROJECT_SOURCE_DIR}/protocol/src/link_security.cpp)
add_executable(test_protocol_fuzz ${fuzz_sources})
target_include_directories(test_protocol_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/protocol/include ${PROJECT_SOURCE_DIR}/coupler/include)
target_compile_definitions(test_protocol_fuzz PRIVATE FDCOSIM_VERSION="${PROJECT_VERSION}")
target_link_libraries(test_protocol_fuzz PRIVATE cppzmq fdcosim::zmq fdcosim_case fdcosim_common nlohmann_json::nlohmann_json GTest::gtest_main Threads::Threads)
if(FDCOSIM_SANITIZED_TESTS)
  target_compile_options(test_protocol_fuzz PRIVATE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -O1)
  target_link_options(test_protocol_fuzz PRIVATE -fsanitize=address,undefined)
endif()
gtest_discover_tests(test_protocol_fuzz DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS fuzz)
