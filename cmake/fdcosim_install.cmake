# What `cmake --install build --prefix PREFIX` puts under PREFIX:
#   bin/                       fdcosim, fdcosim-coupler, fdcosim-agent, fdcosim-dem, fdcosim-fe, fdcosim-calibrate
#   share/fdcosim/             the report, study and calibration scripts the launcher runs
#   include/fdcosim/...        the public headers (every include/ folder as a whole)
#   lib/                       the static libraries
#   lib/cmake/fdcosim/         the package: find_package(fdcosim) gives the
#                              targets fdcosim::dem, fdcosim::fe, fdcosim::protocol,
#                              fdcosim::participant, fdcosim::case, fdcosim::common
include(CMakePackageConfigHelpers)

set(FDCOSIM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/fdcosim)

# The exported libraries, by their name after fdcosim:: (fdcosim_fe_mesh is
# only there because the static fdcosim::fe links it).
set(fdcosim_exported_libraries
  fdcosim_common common
  fdcosim_case case
  fdcosim_protocol protocol
  fdcosim_link_security link_security
  fdcosim_participant participant
  fdcosim_dem dem
  fdcosim_fe_mesh fe_mesh
  fdcosim_fe fe)
set(fdcosim_library_targets)
while(fdcosim_exported_libraries)
  list(POP_FRONT fdcosim_exported_libraries target name)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  list(APPEND fdcosim_library_targets ${target})
endwhile()
install(TARGETS ${fdcosim_library_targets} EXPORT fdcosim-targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The executables (those of dem_solver/ exist when their sources do).
foreach(program fdcosim fdcosim-coupler fdcosim-agent fdcosim-fe fdcosim-dem fdcosim-calibrate)
  if(TARGET ${program})
    install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
# The launcher looks for its scripts in share/fdcosim/ beside bin/.
install(DIRECTORY ${CMAKE_BINARY_DIR}/share/fdcosim DESTINATION ${CMAKE_INSTALL_DATADIR})

# Headers: each include/ folder as it is, so a new header or subfolder is
# installed without a new rule.
foreach(component common protocol dem_solver fe_solver)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${component}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()

install(EXPORT fdcosim-targets NAMESPACE fdcosim:: FILE fdcosim-targets.cmake DESTINATION ${FDCOSIM_CMAKE_DIR})
get_target_property(FDCOSIM_HDF5_LIBRARY hdf5::hdf5 IMPORTED_LOCATION)
get_target_property(FDCOSIM_HDF5_INCLUDE_DIRS hdf5::hdf5 INTERFACE_INCLUDE_DIRECTORIES)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/fdcosim-config.cmake.in
                              ${PROJECT_BINARY_DIR}/fdcosim-config.cmake INSTALL_DESTINATION ${FDCOSIM_CMAKE_DIR})
# 0.x: a minor version may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/fdcosim-config-version.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/fdcosim-config.cmake ${PROJECT_BINARY_DIR}/fdcosim-config-version.cmake
              ${PROJECT_SOURCE_DIR}/cmake/fdcosim_zmq.cmake
        DESTINATION ${FDCOSIM_CMAKE_DIR})
