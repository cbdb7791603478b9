# nadine_recording: the spy's recording formats (JSON lines; MCAP written from its specification),
# without any DDS dependency. zstd or lz4 compress MCAP chunks, zlib gives the CRC-32.
find_package(PkgConfig REQUIRED)
pkg_check_modules(NADINE_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(NADINE_LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)

nadine_library(nadine_recording
  SOURCES src/json_lines.cpp src/mcap_writer.cpp src/mcap_reader.cpp
  DEPS nadine_common nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::NADINE_ZSTD PkgConfig::NADINE_LZ4 ZLIB::ZLIB)

nadine_unit_test(recording_test SOURCES test/json_lines_test.cpp test/mcap_test.cpp DEPS nadine_recording)
