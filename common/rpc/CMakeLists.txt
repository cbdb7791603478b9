# nadine_rpc: gRPC server/client plumbing (health, deadlines) and the one ErrorCode <-> status map.
nadine_library(nadine_rpc SOURCES src/grpc_server.cpp src/status_map.cpp src/call_access.cpp src/request_checks.cpp DEPS nadine_common nadine_keystore nadine_proto gRPC::grpc++)

nadine_unit_test(rpc_test SOURCES test/grpc_server_test.cpp test/status_map_test.cpp test/call_access_test.cpp test/request_checks_test.cpp DEPS nadine_rpc)
