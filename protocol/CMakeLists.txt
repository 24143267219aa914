# protocol/: the contract between the processes. The message schema
# (fdcosim_protocol, depends on ZeroMQ only) and the case-file reader
# (fdcosim_case, depends on toml++ only): the case file is the other half of
# what every process agrees on.

add_library(fdcosim_case src/case_reader.cpp)
target_include_directories(fdcosim_case PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fdcosim_case PRIVATE PkgConfig::TOMLPP)
set_target_properties(fdcosim_case PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The wire protocol: header, typed messages, decoding that never trusts the peer.
set(FDCOSIM_PROTOCOL_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/wire_types.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/header.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/message.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/messages.cpp
  CACHE INTERNAL "protocol sources, also compiled into the sanitized fuzz test")
add_library(fdcosim_protocol ${FDCOSIM_PROTOCOL_SOURCES})
target_include_directories(fdcosim_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fdcosim_protocol PUBLIC cppzmq fdcosim_zmq)
target_compile_definitions(fdcosim_protocol PUBLIC FDCOSIM_VERSION="${PROJECT_VERSION}")
set_target_properties(fdcosim_protocol PROPERTIES POSITION_INDEPENDENT_CODE ON)

# What a solver links to take part in a coupled run (see participant_link.hpp).
set(FDCOSIM_PARTICIPANT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/participant_link.cpp
  CACHE INTERNAL "participant link sources")
add_library(fdcosim_participant ${FDCOSIM_PARTICIPANT_SOURCES})
target_link_libraries(fdcosim_participant PUBLIC fdcosim_protocol)
set_target_properties(fdcosim_participant PROPERTIES POSITION_INDEPENDENT_CODE ON)
