# sensor-gateway: cameras, video files and image folders → sensor/video_frame; microphones and
# WAV files → sensor/audio_chunk. The sources are libraries (video/, audio/) with no DDS in them.
add_subdirectory(video)
add_subdirectory(audio)
nadine_executable(sensor-gateway SOURCES main.cpp DEPS nadine_video_source nadine_audio_source nadine_dds)
