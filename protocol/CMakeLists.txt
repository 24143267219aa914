# protocol/: the contract between the processes. The message schema
# (fdcosim_protocol, depends on ZeroMQ only) and the case-file reader
# (fdcosim_case, depends on toml++ only): the case file is the other half of
# what every process agrees on.

add_library(fdcosim_case src/case_reader.cpp src/solver_launch.cpp)
add_library(fdcosim::case ALIAS fdcosim_case)
target_include_directories(fdcosim_case PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(fdcosim_case PUBLIC cxx_std_17)
target_link_libraries(fdcosim_case PRIVATE PkgConfig::TOMLPP)
set_target_properties(fdcosim_case PROPERTIES POSITION_INDEPENDENT_CODE ON)
fdcosim_build_options(fdcosim_case)

# The wire protocol: header, typed messages, decoding that never trusts the peer.
set(FDCOSIM_PROTOCOL_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/wire_types.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/header.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/message.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/messages.cpp
  CACHE INTERNAL "protocol sources, also compiled into the sanitized fuzz test")
add_library(fdcosim_protocol ${FDCOSIM_PROTOCOL_SOURCES})
add_library(fdcosim::protocol ALIAS fdcosim_protocol)
target_include_directories(fdcosim_protocol PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(fdcosim_protocol PUBLIC cxx_std_17)
target_link_libraries(fdcosim_protocol PUBLIC cppzmq fdcosim::zmq)
target_compile_definitions(fdcosim_protocol PUBLIC FDCOSIM_VERSION="${PROJECT_VERSION}")
set_target_properties(fdcosim_protocol PROPERTIES POSITION_INDEPENDENT_CODE ON)
fdcosim_build_options(fdcosim_protocol)

# CurveZMQ keys of the coupling link: [coupling.security] and the key files.
add_library(fdcosim_link_security src/link_security.cpp)
add_library(fdcosim::link_security ALIAS fdcosim_link_security)
target_link_libraries(fdcosim_link_security PUBLIC fdcosim_protocol fdcosim_case)
set_target_properties(fdcosim_link_security PROPERTIES POSITION_INDEPENDENT_CODE ON)
fdcosim_build_options(fdcosim_link_security)

# What a solver links to take part in a coupled run (see participant_link.hpp).
set(FDCOSIM_PARTICIPANT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/participant_link.cpp
  CACHE INTERNAL "participant link sources")
add_library(fdcosim_participant ${FDCOSIM_PARTICIPANT_SOURCES})
add_library(fdcosim::participant ALIAS fdcosim_participant)
target_link_libraries(fdcosim_participant PUBLIC fdcosim_protocol fdcosim_link_security PRIVATE fdcosim_common)  # checkpoint parts' CRC
set_target_properties(fdcosim_participant PROPERTIES POSITION_INDEPENDENT_CODE ON)
fdcosim_build_options(fdcosim_participant)
