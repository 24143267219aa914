# fdcosim: finite–discrete element co-simulation of buried pipes.
# One build of the whole tree; see DESIGN in README.md for the layout.
cmake_minimum_required(VERSION 3.16)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

project(fdcosim VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(FDCOSIM_OPENMP "Parallelise the DEM hot loops with OpenMP" ON)
option(FDCOSIM_MPI "Reserved: MPI-distributed runs (not used by any solver yet)" OFF)
option(FDCOSIM_SANITIZED_TESTS "Build the protocol fuzz test with AddressSanitizer/UBSan" ON)
option(FDCOSIM_NATIVE "Compile for the build machine's CPU (-march=native)" OFF)

if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O3)
endif()
if(FDCOSIM_NATIVE)
  add_compile_options(-march=native)
endif()
add_compile_options(-Wall -Wextra)

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(GTest REQUIRED)
# The solvers' summaries (fe_summary.json, dem_summary.json).
find_package(nlohmann_json 3.10 REQUIRED)
find_package(PkgConfig REQUIRED)
# libzmq: only zmq.h and the library. Its pkg-config file adds mit-krb5's
# include path, which CMake files under the include directories on the first
# configure and under the compile flags on every later one, so each build
# after the first configure recompiled everything.
find_path(ZMQ_INCLUDE_DIR zmq.h)
find_library(ZMQ_LIBRARY zmq)
if(NOT ZMQ_INCLUDE_DIR OR NOT ZMQ_LIBRARY)
  message(FATAL_ERROR "libzmq not found (zmq.h: ${ZMQ_INCLUDE_DIR}, library: ${ZMQ_LIBRARY}); "
                      "install libzmq3-dev (tools/setup-debian.sh)")
endif()
add_library(fdcosim_zmq INTERFACE IMPORTED)
set_target_properties(fdcosim_zmq PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${ZMQ_INCLUDE_DIR}"
                                             INTERFACE_LINK_LIBRARIES "${ZMQ_LIBRARY}")
find_package(cppzmq REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
if(FDCOSIM_OPENMP)
  find_package(OpenMP REQUIRED)
endif()
if(FDCOSIM_MPI)
  find_package(MPI REQUIRED)
endif()

# One HDF5 target for everybody (the FindHDF5 module gives variables only).
add_library(fdcosim_hdf5 INTERFACE)
target_include_directories(fdcosim_hdf5 INTERFACE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(fdcosim_hdf5 INTERFACE ${HDF5_C_LIBRARIES} ${HDF5_LIBRARIES})
target_compile_definitions(fdcosim_hdf5 INTERFACE ${HDF5_DEFINITIONS})

enable_testing()
include(GoogleTest)

# Dependencies point one way: protocol <- coupler, protocol <- fe_solver,
# protocol <- dem_solver. The DEM never sees deal.II.
add_subdirectory(protocol)
add_subdirectory(coupler)
add_subdirectory(dem_solver)
add_subdirectory(fe_solver)
add_subdirectory(tests)
add_subdirectory(bench)
