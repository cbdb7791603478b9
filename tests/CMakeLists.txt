# What crosses services: tests that link several services (integration/) and whole-mesh
# scenarios (system/). The shared fakes (support/) are added from the top, before the services.
add_subdirectory(integration)
add_subdirectory(system)
add_subdirectory(actuators)
# libFuzzer entries for the parsers that take outside bytes, built with clang by a ctest (fuzz/).
add_subdirectory(fuzz)
