# nadine_topics: the topic table, vendor neutral (the Cyclone spy uses it too).
nadine_library(nadine_topics SOURCES src/topics.cpp src/environment.cpp DEPS nadine_common)
target_compile_definitions(nadine_topics PRIVATE NADINE_DDS_CONFIG_DIR="${NADINE_DDS_CONFIG_DIR}")

# nadine_dds: the DDS wrapper every service adapter uses, on Fast DDS or Cyclone DDS (src/cyclone/,
# chosen at run time by NADINE_DDS_VENDOR or dds.vendor).
# Cyclone's DDS Security plugins (Debian: libddsc0debian/, outside the linker's path).
find_path(NADINE_CYCLONE_SECURITY_DIR libdds_security_auth.so
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} NO_DEFAULT_PATH)
if(NOT NADINE_CYCLONE_SECURITY_DIR)
  message(FATAL_ERROR "Cyclone DDS security plugins (libdds_security_auth.so, package libddsc0debian) not found")
endif()
# nadine_cyclone_security: Cyclone's security plugins with a keystore identity, for the wrapper's
# Cyclone backend and the Cyclone spy (which must not see the Fast DDS types).
nadine_library(nadine_cyclone_security SOURCES src/cyclone_security.cpp DEPS nadine_keystore CycloneDDS::ddsc)
target_compile_definitions(nadine_cyclone_security PRIVATE NADINE_CYCLONE_SECURITY_DIR="${NADINE_CYCLONE_SECURITY_DIR}")
nadine_library(nadine_dds
  SOURCES src/participant.cpp src/qos.cpp src/endpoint.cpp src/service_node.cpp
          src/cyclone/fastcdr_sertype.cpp src/cyclone/cyclone_backend.cpp
  DEPS nadine_common nadine_topics nadine_keystore nadine_dds_types fastrtps fastcdr
  PRIVATE_DEPS CycloneDDS::ddsc nadine_cyclone_security)

# nadine_dds_testing: shared participants for DDS test binaries (link it into nadine_dds_test targets).
add_library(nadine_dds_testing STATIC testing/src/test_participants.cpp)
target_include_directories(nadine_dds_testing PUBLIC testing/include)
target_link_libraries(nadine_dds_testing PUBLIC nadine_dds Catch2::Catch2)

nadine_dds_test(dds_test
  SOURCES test/pubsub_test.cpp test/qos_test.cpp
  DEPS nadine_dds nadine_dds_testing)
nadine_dds_test_on_cyclone(dds_test)

# A Fast DDS and a Cyclone DDS participant in one process: every type, keys, history, each way.
nadine_dds_test(dds_vendor_interop_test
  SOURCES test/vendor_interop_test.cpp
  DEPS nadine_dds nadine_dds_testing)

# The topic table's access rows against the publishers/subscribers the sources create.
nadine_unit_test(topic_access_test SOURCES test/topic_access_test.cpp DEPS nadine_topics)
