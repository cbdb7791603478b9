# animation-engine: speech with visemes, lip sync, face, gestures, gaze and idle life on one
# timeline. The logic library has no DDS; the adapter and main.cpp bind it to the mesh.
nadine_library(nadine_animation
  SOURCES
    src/viseme.cpp
    src/rig.cpp
    src/timeline.cpp
    src/espeak_synthesizer.cpp
    src/lip_sync.cpp
    src/expression.cpp
    src/gesture.cpp
    src/gaze.cpp
    src/idle.cpp
    src/animation_config.cpp
    src/animation_engine.cpp
  DEPS nadine_common nadine_realtime Threads::Threads
  PRIVATE_DEPS PkgConfig::ESPEAK)

nadine_unit_test(animation_test
  SOURCES
    test/viseme_test.cpp
    test/thinking_test.cpp
    test/timeline_test.cpp
    test/speech_test.cpp
    test/lip_sync_test.cpp
    test/expression_test.cpp
    test/gesture_test.cpp
    test/gaze_test.cpp
    test/idle_test.cpp
    test/config_test.cpp
    test/engine_test.cpp
  DEPS nadine_animation)

nadine_executable(nadine-bench-animation
  SOURCES bench/animation_bench.cpp
  DEPS nadine_animation Threads::Threads)
# The benchmark finds the rig and gesture files here unless --root says otherwise.
target_compile_definitions(nadine-bench-animation PRIVATE NADINE_SOURCE_DIR="${NADINE_SOURCE_DIR}")

# --- DDS binding (adapter + main); only the adapter includes vendor headers ---
if(TARGET nadine_dds)
  add_library(animation_engine_adapter STATIC src/animation_adapter.cpp)
  target_include_directories(animation_engine_adapter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_options(animation_engine_adapter PRIVATE ${NADINE_WARNINGS})
  target_link_libraries(animation_engine_adapter PUBLIC nadine_animation nadine_dds)

  nadine_executable(animation-engine SOURCES main.cpp DEPS animation_engine_adapter)
  target_compile_definitions(animation-engine PRIVATE NADINE_SOURCE_DIR="${NADINE_SOURCE_DIR}")

  # dialogue/robot_response (+ user, affect) in → frames, audio and speech events out, over DDS.
  nadine_dds_test(animation_dds_test
    SOURCES test/animation_dds_test.cpp
    DEPS animation_engine_adapter nadine_dds_testing)
endif()
