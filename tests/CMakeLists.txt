# What crosses services: shared fakes (tests/support) and system tests (tests/system).
foreach(_dir support/replay_http support/scripted_llm system)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_dir}/CMakeLists.txt)
    add_subdirectory(${_dir})
  endif()
endforeach()
