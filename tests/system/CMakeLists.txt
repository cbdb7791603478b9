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
