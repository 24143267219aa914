# fdcosim::zmq: libzmq's zmq.h and library, nothing else. Its pkg-config file
# adds mit-krb5's include path, which CMake files under the include
# directories on the first configure and under the compile flags on every
# later one, so each build after the first configure recompiled everything.
# Included by the build and by the installed fdcosim-config.cmake.
if(NOT TARGET fdcosim::zmq)
  find_path(FDCOSIM_ZMQ_INCLUDE_DIR zmq.h)
  find_library(FDCOSIM_ZMQ_LIBRARY zmq)
  if(FDCOSIM_ZMQ_INCLUDE_DIR AND FDCOSIM_ZMQ_LIBRARY)
    add_library(fdcosim::zmq INTERFACE IMPORTED)
    set_target_properties(fdcosim::zmq PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${FDCOSIM_ZMQ_INCLUDE_DIR}"
                                                  INTERFACE_LINK_LIBRARIES "${FDCOSIM_ZMQ_LIBRARY}")
  endif()
endif()
