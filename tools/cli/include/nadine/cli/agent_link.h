#pragma once
// How `nadine say` and `nadine chat` talk to the agent itself, not to whoever else reads the
// topic: the agent is the participant whose heartbeat (system/heartbeat, service "agent") says
// active, which it does once its reader of perception/utterance exists. A line is sent only when
// this process's utterance writer has matched a reader of *that* participant, and its response
// reader a writer of that participant (and its presence writer a reader of it); a dashboard or a
// spy reading the topic does not count.
// (The agent's participant is known by the GUID prefix of its heartbeat writer.)
#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "nadine/common/result.h"
#include "nadine.h"  // the IDL types (generated)

namespace nadine::dds {
class Participant;
}

namespace nadine::cli {

class AgentLink {
 public:
  using ResponseCallback = std::function<void(const nadine::RobotResponse&)>;
  // `on_response` runs on a DDS thread for every response on dialogue/robot_response. With
  // `with_presence` it also writes perception/user_state (chat; say does not, and is not granted it).
  static Result<std::unique_ptr<AgentLink>> create(std::shared_ptr<dds::Participant> participant,
                                                   ResponseCallback on_response, bool with_presence);
  virtual ~AgentLink() = default;
  // True once the active agent is matched both ways (see above); false after `timeout`.
  virtual bool wait_for_agent(std::chrono::milliseconds timeout) = 0;
  virtual bool send(const nadine::Utterance& utterance) = 0;
  // perception/user_state (who is here, with the name given); then waits until every matched
  // reader, the agent's included, acknowledged it, so the agent knows the name before the first line.
  virtual bool send_presence(const nadine::UserState& presence, std::chrono::milliseconds timeout) = 0;
  // Until the matched readers acknowledged every line sent (or the timeout passed).
  virtual bool wait_for_acknowledgments(std::chrono::milliseconds timeout) = 0;
};

}  // namespace nadine::cli
