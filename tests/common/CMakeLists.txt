# The shared HDF5 helper (common/): what is written reads back bit for bit.
add_executable(test_hdf5_file test_hdf5_file.cpp)
target_link_libraries(test_hdf5_file PRIVATE fdcosim_common GTest::gtest_main)
gtest_discover_tests(test_hdf5_file TEST_PREFIX "common." PROPERTIES LABELS common)
