# nadine-demo (`nadine demo`): the whole mesh offline, playing configs/demo/scenario.yaml as the world.
nadine_executable(nadine-demo SOURCES src/demo_main.cpp src/scenario.cpp src/world_sensors.cpp
  DEPS nadine_supervisor nadine_dds nadine_audio nadine_text yaml-cpp ${OpenCV_LIBS})
target_include_directories(nadine-demo PRIVATE src)
target_compile_definitions(nadine-demo PRIVATE NADINE_SOURCE_DIR="${NADINE_SOURCE_DIR}")
# nadine-bench-e2e (`nadine bench e2e`): utterance → first audio_out chunk, by stage, scripted LLM.
nadine_executable(nadine-bench-e2e SOURCES src/bench_e2e.cpp src/bench_child.cpp DEPS nadine_dds)
target_compile_definitions(nadine-bench-e2e PRIVATE NADINE_SOURCE_DIR="${NADINE_SOURCE_DIR}")
# nadine-bench-turn-taking (`nadine bench turn-taking`): end of speech → first robot audio and the
# cut-off rate, fixed vs adaptive end of turn, with and without the speculative start.
nadine_executable(nadine-bench-turn-taking SOURCES src/bench_turn_taking.cpp src/bench_child.cpp DEPS nadine_asr nadine_dds nadine_audio)
target_compile_definitions(nadine-bench-turn-taking PRIVATE NADINE_SOURCE_DIR="${NADINE_SOURCE_DIR}")
