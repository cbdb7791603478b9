# System tests: deployment files and whole-mesh scenarios.
nadine_dds_test(deploy_test SOURCES deploy_test.cpp DEPS nadine_common nadine_dds yaml-cpp TIMEOUT 300)
include(${CMAKE_CURRENT_LIST_DIR}/scenarios.cmake)
# tools/nadine up with a WAV source: spoken sentences answered, the robot's own voice (mixed into the
# microphone) never answered.
nadine_dds_test(system_wav_up_test SOURCES wav_up_test.cpp DEPS nadine_audio nadine_dds_testing TIMEOUT 180 LABELS system)
# tools/nadine up with the default launch list, then nadine status (a late joiner) lists every service.
nadine_dds_test(system_up_status_test SOURCES up_status_test.cpp DEPS nadine_common nadine_dds_testing TIMEOUT 180 LABELS system)
include(${CMAKE_CURRENT_LIST_DIR}/multihost.cmake)
# DDS Security and gRPC TLS with a keystore (tools/security): outsiders are refused, the spy's
# read-only identity reads. Each binary makes its keystores once.
nadine_dds_test(system_security_dds_test SOURCES security_dds_test.cpp
  DEPS nadine_security_tool nadine_dds nadine_dds_testing TIMEOUT 240 LABELS system)
# The same keystore files on the Cyclone DDS backend of nadine::dds, and with Fast DDS peers.
nadine_dds_test(system_security_cyclone_test SOURCES security_cyclone_test.cpp
  DEPS nadine_security_tool nadine_dds nadine_dds_testing TIMEOUT 180 LABELS system)
if(TARGET affect-engine)
  add_dependencies(system_security_cyclone_test affect-engine)
endif()
nadine_dds_test(system_security_grpc_test SOURCES security_grpc_test.cpp
  DEPS nadine_security_tool nadine_rpc nadine_proto nadine_dds_testing TIMEOUT 180 LABELS system)
foreach(_t actuator-bridge actuator-sim nadine-spy)
  if(TARGET ${_t})
    add_dependencies(system_security_dds_test ${_t})
  endif()
endforeach()
if(TARGET memory-store)
  add_dependencies(system_security_grpc_test memory-store)
endif()
# Issue #19: seeded hostile values on every subscribed topic and every gRPC method of a running mesh
# (mesh_fuzz/); every field of every IDL struct is filled by code generated from the IDL.
set(_mesh_fuzz_fill ${CMAKE_CURRENT_BINARY_DIR}/mesh_fuzz/mesh_fuzz_fill.h)
add_custom_command(OUTPUT ${_mesh_fuzz_fill}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/mesh_fuzz
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/mesh_fuzz/gen_fuzz_fill.py ${NADINE_IDL} ${_mesh_fuzz_fill}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mesh_fuzz/gen_fuzz_fill.py ${NADINE_IDL}
  COMMENT "mesh fuzz: filling code for every IDL struct")
nadine_dds_test(system_mesh_fuzz_test SOURCES mesh_fuzz/mesh_fuzz_test.cpp ${_mesh_fuzz_fill}
  DEPS nadine_supervisor nadine_dds nadine_dds_testing nadine_proto nadine_text nadine_common TIMEOUT 600 LABELS system)
if(TARGET system_mesh_fuzz_test)
  target_include_directories(system_mesh_fuzz_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/mesh_fuzz
                             ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/mesh_fuzz)
endif()
# Issue #19: a 64-byte user id (a URN around a UUID) through arrive -> say -> answer -> memory.
nadine_dds_test(system_long_user_id_test SOURCES long_user_id_test.cpp DEPS nadine_common TIMEOUT 300 LABELS system)
if(TARGET system_long_user_id_test)
  target_include_directories(system_long_user_id_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
# Every test that starts the whole mesh runs actuator-sim on the rig's serial-port links
# (/tmp/nadine-sim/*, configs/robots/nadine_joints.yaml), and a simulator that stops removes its
# links: two such tests side by side under `ctest -j2` (or the namespace hosts, which share /tmp)
# would take each other's ports away. One at a time.
foreach(_t system_demo_scenario_test system_demo_senses_test system_chaos_test system_dead_llm_test
    system_restart_recall_test system_wav_up_test system_up_status_test system_multihost_lan
    system_multihost_delay system_multihost_loss system_multihost_partition
    system_multihost_partition_standard system_mesh_fuzz_test system_long_user_id_test
    system_mixed_vendor_test)
  if(TEST ${_t})
    set_tests_properties(${_t} PROPERTIES RESOURCE_LOCK nadine_sim_ports)
  endif()
endforeach()
