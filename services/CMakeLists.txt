# One folder per service: a logic library (no DDS/gRPC), adapters, a thin main.cpp, tests.
# NADINE_SERVICES limits the build to some services (a ;-list of folder names, or "none").
set(NADINE_SERVICES "all" CACHE STRING "Services to build: all, none, or a ;-list of folder names")
file(GLOB _service_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _service_dirs)
foreach(_dir IN LISTS _service_dirs)
  if(NOT NADINE_SERVICES STREQUAL "all" AND NOT _dir IN_LIST NADINE_SERVICES)
    continue()
  endif()
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${_dir} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_dir}/CMakeLists.txt)
    add_subdirectory(${_dir})
  endif()
endforeach()
