# Each test folder registers its own GoogleTest executables with ctest.
foreach(dir case protocol coupler launcher dem fe end_to_end study)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
