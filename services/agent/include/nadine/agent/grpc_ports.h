#pragma once
// The agent's ports over gRPC: Llm.Chat (streaming), Tools.List/Invoke, Memory.Retrieve. Every
// call has a deadline; cancellation reaches the server (barge-in aborts the upstream LLM request).
#include <memory>
#include <string>

#include "nadine/agent/ports.h"

namespace nadine::agent {

std::unique_ptr<LlmPort> make_grpc_llm(const std::string& address);
std::unique_ptr<ToolsPort> make_grpc_tools(const std::string& address);
std::unique_ptr<MemoryPort> make_grpc_memory(const std::string& address);

}  // namespace nadine::agent
