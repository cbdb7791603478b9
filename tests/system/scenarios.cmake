# Whole-mesh system scenarios driven by nadine-demo (tools/demo); included from
# tests/system/CMakeLists.txt. Each binary runs in its own network namespace and DDS domain and
# needs the service executables and nadine-demo built in <build>/bin.
set(_scenario_deps nadine_common)
# mixed_vendor_test: the demo scenario with the services split between Fast DDS and Cyclone DDS.
foreach(_t demo_scenario_test demo_senses_test chaos_test dead_llm_test restart_recall_test mixed_vendor_test)
  nadine_dds_test(system_${_t} SOURCES ${CMAKE_CURRENT_LIST_DIR}/${_t}.cpp DEPS ${_scenario_deps} TIMEOUT 600)
  if(TARGET system_${_t})
    target_include_directories(system_${_t} PRIVATE ${CMAKE_CURRENT_LIST_DIR})
    set_tests_properties(system_${_t} PROPERTIES LABELS system)
  endif()
endforeach()
