# memory-store: per-user episodic memory and domain knowledge (SQLite + FTS5 + hnswlib).

# Snowball stemmers (Debian libstemmer-dev) for BM25.
find_path(STEMMER_INCLUDE_DIR libstemmer.h REQUIRED)
find_library(STEMMER_LIBRARY stemmer REQUIRED)

# The logic library: no DDS, no gRPC. vector_index.cpp is the only file that includes hnswlib (P10).
nadine_library(nadine_memory
  SOURCES
    src/utf8.cpp
    src/text_splitter.cpp
    src/episode_windows.cpp
    src/text_tokenizer.cpp
    src/sha256.cpp
    src/hashed_embedder.cpp
    src/openai_embedder.cpp
    src/vector_index.cpp
    src/memory_config.cpp
    src/sqlite_db.cpp
    src/store_schema.cpp
    src/reader_pool.cpp
    src/space_registry.cpp
    src/memory_rows.cpp
    src/session_segmenter.cpp
    src/bm25_scorer.cpp
    src/stemmer.cpp
    src/thesaurus.cpp
    src/time_expressions.cpp
    src/lexical_ranker.cpp
    src/hybrid_retriever.cpp
    src/privacy.cpp
    src/memory_store.cpp
    src/document_text.cpp
  DEPS nadine_common nadine_http
  PRIVATE_DEPS nadine_text ${STEMMER_LIBRARY} hnswlib_headers SQLite::SQLite3 nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(nadine_memory SYSTEM PRIVATE ${STEMMER_INCLUDE_DIR})
set_source_files_properties(src/vector_index.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")

# gRPC adapter (Memory service) on top of the library.
nadine_library(nadine_memory_grpc
  SOURCES src/memory_grpc_service.cpp
  DEPS nadine_memory nadine_proto nadine_rpc)

nadine_unit_test(nadine_memory_test
  SOURCES
    test/text_splitter_test.cpp
    test/episode_windows_test.cpp
    test/embedder_test.cpp
    test/bm25_scorer_test.cpp
    test/lexical_ranker_test.cpp
    test/vector_index_test.cpp
    test/memory_store_test.cpp
    test/memory_durability_test.cpp
    test/document_text_test.cpp
  DEPS nadine_memory nlohmann_json::nlohmann_json PkgConfig::HTTPLIB Threads::Threads)

nadine_unit_test(nadine_memory_grpc_test
  SOURCES test/memory_grpc_service_test.cpp
  DEPS nadine_memory_grpc)

nadine_executable(nadine-memory
  SOURCES cli/nadine_memory_cli.cpp
  DEPS nadine_memory nadine_memory_grpc nadine_rpc nlohmann_json::nlohmann_json)

nadine_executable(nadine-bench-locomo
  SOURCES bench/bench_locomo.cpp
  DEPS nadine_memory nlohmann_json::nlohmann_json)

# Debian ships FAISS as a static library: it needs OpenMP, BLAS and LAPACK at link time.
find_package(OpenMP COMPONENTS CXX)
find_package(BLAS)
find_package(LAPACK)
if(FAISS_LIBRARY AND FAISS_INCLUDE_DIR AND OpenMP_CXX_FOUND AND BLAS_FOUND AND LAPACK_FOUND)
  nadine_executable(nadine-bench-memory-scale
    SOURCES bench/bench_memory_scale.cpp
    DEPS nadine_memory ${FAISS_LIBRARY} OpenMP::OpenMP_CXX ${LAPACK_LIBRARIES} ${BLAS_LIBRARIES})
  target_include_directories(nadine-bench-memory-scale SYSTEM PRIVATE ${FAISS_INCLUDE_DIR})
  target_compile_definitions(nadine-bench-memory-scale PRIVATE NADINE_HAVE_FAISS=1)
else()
  nadine_executable(nadine-bench-memory-scale
    SOURCES bench/bench_memory_scale.cpp
    DEPS nadine_memory)
endif()

# The service: gRPC server + DDS adapter (dialogue/turn in, memory/event out).
if(TARGET nadine_dds AND TARGET nadine_rpc)
  add_library(memory_store_adapter STATIC src/memory_dds_adapter.cpp)
  target_include_directories(memory_store_adapter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_options(memory_store_adapter PRIVATE ${NADINE_WARNINGS})
  target_link_libraries(memory_store_adapter PUBLIC nadine_memory nadine_dds PRIVATE nadine_text)
  nadine_executable(memory-store
    SOURCES main.cpp
    DEPS memory_store_adapter nadine_memory_grpc nadine_rpc)

  # dialogue/turn over DDS -> adapter -> store -> Memory.Retrieve over gRPC; catch-up after a restart.
  nadine_dds_test(nadine_memory_dds_test
    SOURCES test/memory_dds_test.cpp
    DEPS memory_store_adapter nadine_memory_grpc nadine_rpc nadine_dds_testing)
endif()
