# The `nadine` CLI: up (supervisor), status, chat, say, and dispatch to nadine-* programs.
nadine_library(nadine_supervisor SOURCES src/supervisor.cpp)
nadine_executable(nadine SOURCES src/main.cpp src/commands.cpp DEPS nadine_supervisor nadine_dds)
target_include_directories(nadine PRIVATE include)
nadine_unit_test(supervisor_test SOURCES test/supervisor_test.cpp DEPS nadine_supervisor)
