# Benchmarks of the foundation. Programs, never tests: run them as `nadine bench NAME`.
nadine_executable(nadine-bench-dds SOURCES dds_bench.cpp DEPS nadine_dds)
