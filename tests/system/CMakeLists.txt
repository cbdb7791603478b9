# System tests: deployment files and whole-mesh scenarios.
nadine_dds_test(deploy_test SOURCES deploy_test.cpp DEPS nadine_common yaml-cpp TIMEOUT 300)
include(${CMAKE_CURRENT_LIST_DIR}/scenarios.cmake)
