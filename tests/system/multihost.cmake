# The robot across three hosts on this machine (tools/hosts/): network namespaces joined by veth
# pairs on a bridge, and the three-host docker compose layout. Included from
# tests/system/CMakeLists.txt. Each needs root (skipped with code 77 otherwise), the services,
# nadine-demo and nadine-memory built in <build>/bin; each creates what it uses and removes it,
# also when it fails. A subnet of its own per test, so they can run side by side.
set(_multihost ${NADINE_SOURCE_DIR}/tools/hosts/multihost_scenario.sh)
set(_multihost_env "NADINE_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
function(nadine_multihost_test name subnet domain)
  # Security on: the scenario makes a keystore (nadine security init, every host's address in the
  # certificates) and every process on every host runs with NADINE_KEYSTORE.
  add_test(NAME ${name} COMMAND ${_multihost} --bin-dir ${CMAKE_BINARY_DIR}/bin --domain ${domain}
    --subnet ${subnet} --prefix ${name} --keystore auto ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "system;multihost" TIMEOUT 600 SKIP_RETURN_CODE 77
    ENVIRONMENT "${_multihost_env}")
endfunction()
# The demo scenario through the senses across perception, brain and body over the LAN profile
# (unicast discovery to the three hosts: deploy/dds/fastdds_lan.xml says why not multicast).
# Discovery-server mode is not run here: Fast DDS 2.9 cannot secure it (secure discovery servers
# came with 2.10), so a secured participant on that profile is refused with a ConfigError
# (system_security_dds_test), and without a keystore the gRPC servers may not listen on brain's
# LAN address.
nadine_multihost_test(system_multihost_lan 10.213.71 101 --dds lan)
# The whole mesh hears and sees in real time: given both cores under `ctest -j2`, as one test.
set_tests_properties(system_multihost_lan PROPERTIES PROCESSORS 2)
# Faults on the links while the visitors type: every step holds and no turn is lost.
nadine_multihost_test(system_multihost_delay 10.213.73 103 --text --fault delay)
nadine_multihost_test(system_multihost_loss 10.213.74 104 --text --fault loss)
# Body cut off for 5 s: with body as the bare servo controller (thin-body) the actuator bridge
# reaches its safe pose and comes back; with the animation engine on body (standard) it stays active.
nadine_multihost_test(system_multihost_partition 10.213.75 105 --text --fault partition --layout thin-body)
nadine_multihost_test(system_multihost_partition_standard 10.213.76 106 --text --fault partition --layout standard)
# docker compose, three-host profile: image from build/bin, conversation, down.
add_test(NAME system_multihost_compose COMMAND ${NADINE_SOURCE_DIR}/tests/system/multihost_compose_test.sh
  ${CMAKE_BINARY_DIR}/bin ${NADINE_SOURCE_DIR})
set_tests_properties(system_multihost_compose PROPERTIES LABELS "system;multihost" TIMEOUT 1500 SKIP_RETURN_CODE 77
  PROCESSORS 2)
