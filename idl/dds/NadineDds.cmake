# DDS types, generated at build time (fastddsgen output is not deterministic: never commit it).

set(_gen ${CMAKE_CURRENT_BINARY_DIR}/fastdds_gen)   # not idlc's directory: both emit nadine.h
set(_gen_src ${_gen}/nadine.cxx ${_gen}/nadinePubSubTypes.cxx)
add_custom_command(
  OUTPUT ${_gen_src} ${_gen}/nadine.h ${_gen}/nadinePubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
  COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -cs -d ${_gen} ${NADINE_IDL}
  DEPENDS ${NADINE_IDL}
  COMMENT "fastddsgen nadine.idl"
  VERBATIM)
add_library(nadine_dds_types STATIC ${_gen_src})
target_include_directories(nadine_dds_types SYSTEM PUBLIC ${_gen})
target_link_libraries(nadine_dds_types PUBLIC fastrtps fastcdr)
set_target_properties(nadine_dds_types PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The same IDL through Cyclone's idlc, for the spy and the interop tests.
add_subdirectory(cyclone)
