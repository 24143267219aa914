# DEM tests: one GoogleTest executable per test_*.cpp file. Each test states
# the physics it checks and why its tolerance is what it is.
file(GLOB FDCOSIM_DEM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${FDCOSIM_DEM_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(dem_${name} ${source})
  # the library's private headers (the pair kernel's block, pair_lanes.hpp),
  # compiled as the library compiles them (with its OpenMP)
  target_include_directories(dem_${name} PRIVATE ${PROJECT_SOURCE_DIR}/dem_solver/src/engine)
  if(FDCOSIM_OPENMP)
    target_link_libraries(dem_${name} PRIVATE OpenMP::OpenMP_CXX)
    target_compile_definitions(dem_${name} PRIVATE FDCOSIM_HAVE_OPENMP=1)
  endif()
  target_link_libraries(dem_${name} PRIVATE fdcosim_dem GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
  # compares HDF5 files object by object (HDF5 stamps objects with the wall
  # clock) and stands in for the coupler (the protocol's messages)
  if(name STREQUAL "test_pullout_checkpoint")
    target_link_libraries(dem_${name} PRIVATE hdf5::hdf5 fdcosim_participant)
  endif()
  gtest_discover_tests(dem_${name} TEST_PREFIX "dem." DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dem)
endforeach()
