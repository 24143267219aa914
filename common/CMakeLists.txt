# common/: what every fdcosim process shares below the protocol: the HDF5
# helper (fdcosim/common/hdf5_file.hpp) that writes and reads the DEM's
# states and results, the FE results and the coupler's trace, and durable
# files with their checksums (durable_file.hpp: checkpoints). hdf5.h and
# zlib.h stay behind their headers, so both are link dependencies only.
add_library(fdcosim_common src/hdf5_file.cpp src/durable_file.cpp)
add_library(fdcosim::common ALIAS fdcosim_common)
target_include_directories(fdcosim_common PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(fdcosim_common PUBLIC cxx_std_17)
target_link_libraries(fdcosim_common PRIVATE hdf5::hdf5 ZLIB::ZLIB)
set_target_properties(fdcosim_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
fdcosim_build_options(fdcosim_common)
