# Tools around the mesh: the nadine CLI, the Cyclone spy, the actuator simulator, benchmarks.
foreach(_tool cli spy actuator-sim bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_tool}/CMakeLists.txt)
    add_subdirectory(${_tool})
  endif()
endforeach()
