# nadine_video_source: camera / file / folder sources and the paced, encoding VideoFeed (no DDS).
nadine_library(nadine_video_source
  SOURCES src/video_source.cpp
  DEPS nadine_common ${OpenCV_LIBS}
  PRIVATE_DEPS Threads::Threads nlohmann_json::nlohmann_json)

nadine_unit_test(nadine_video_source_test
  SOURCES test/video_source_test.cpp
  DEPS nadine_video_source)
