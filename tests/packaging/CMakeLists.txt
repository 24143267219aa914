# The installed package: `cmake --install` of this build into a fresh prefix,
# then example_participant/ (outside the tree: find_package(fdcosim) only)
# configured, built against it and run. Fails if any step does, and if the
# package found is not the one just installed.
add_test(NAME packaging.install_and_build_example
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${CMAKE_BINARY_DIR}
                 -DEXAMPLE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/example_participant
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_work
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -DBUILD_TYPE=$<CONFIG>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_build_example.cmake)
set_tests_properties(packaging.install_and_build_example PROPERTIES LABELS packaging TIMEOUT 120)
