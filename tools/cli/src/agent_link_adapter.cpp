// AgentLink over Fast DDS: raw readers and a raw writer, because telling the agent's endpoints
// from anyone else's needs the GUIDs that the typed wrappers (nadine/dds/endpoint.h) keep inside.
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>

#include <condition_variable>
#include <mutex>
#include <set>

#include "nadine/cli/agent_link.h"
#include "nadine/common/lifecycle.h"
#include "nadine/dds/participant.h"
#include "nadine/dds/qos.h"
#include "nadine/dds/topics.h"
#include "nadine/dds/type_support.h"

namespace nadine::cli {

namespace {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::GuidPrefix_t;
using eprosima::fastrtps::types::ReturnCode_t;

GuidPrefix_t prefix_of(const InstanceHandle_t& handle) {
  eprosima::fastrtps::rtps::GUID_t guid;
  eprosima::fastrtps::rtps::iHandle2GUID(guid, handle);
  return guid.guidPrefix;
}

class FastDdsAgentLink final : public AgentLink,
                               private DataWriterListener,
                               private DataReaderListener {
 public:
  FastDdsAgentLink(std::shared_ptr<dds::Participant> participant, ResponseCallback on_response, bool with_presence)
      : participant_(std::move(participant)), on_response_(std::move(on_response)), with_presence_(with_presence) {}

  ~FastDdsAgentLink() override {
    for (DataWriter* writer : {utterance_writer_, presence_writer_}) {
      if (!writer) continue;
      writer->set_listener(nullptr);
      participant_->publisher()->delete_datawriter(writer);
    }
    for (DataReader* reader : {heartbeat_reader_, response_reader_}) {
      if (!reader) continue;
      reader->set_listener(nullptr);
      participant_->subscriber()->delete_datareader(reader);
    }
  }

  Status init() {
    auto heartbeat_topic = participant_->topic(dds::topics::kHeartbeat, TypeSupport(new nadine::HeartbeatPubSubType()));
    auto utterance_topic = participant_->topic(dds::topics::kUtterance, TypeSupport(new nadine::UtterancePubSubType()));
    auto response_topic =
        participant_->topic(dds::topics::kRobotResponse, TypeSupport(new nadine::RobotResponsePubSubType()));
    if (!heartbeat_topic) return heartbeat_topic.error();
    if (!utterance_topic) return utterance_topic.error();
    if (!response_topic) return response_topic.error();
    // The writer first: by the time the agent's heartbeat arrives, it has long been announced.
    utterance_writer_ = participant_->publisher()->create_datawriter(
        *utterance_topic, dds::writer_qos(dds::topics::kUtterance.qos), this, StatusMask::all());
    if (with_presence_) {
      auto presence_topic = participant_->topic(dds::topics::kUserState, TypeSupport(new nadine::UserStatePubSubType()));
      if (!presence_topic) return presence_topic.error();
      presence_writer_ = participant_->publisher()->create_datawriter(
          *presence_topic, dds::writer_qos(dds::topics::kUserState.qos), this, StatusMask::all());
      if (!presence_writer_) return make_error(ErrorCode::kInternal, "cannot create the presence writer");
    }
    response_reader_ = participant_->subscriber()->create_datareader(
        *response_topic, dds::reader_qos(dds::topics::kRobotResponse.qos), this,
        StatusMask::all());
    heartbeat_reader_ = participant_->subscriber()->create_datareader(
        *heartbeat_topic, dds::reader_qos(dds::topics::kHeartbeat.qos), this,
        StatusMask::all());
    if (!utterance_writer_ || !response_reader_ || !heartbeat_reader_)
      return make_error(ErrorCode::kInternal, "cannot create the agent link's DDS endpoints");
    return {};
  }

  bool wait_for_agent(std::chrono::milliseconds timeout) override {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] {
      return agent_ && utterance_readers_.count(*agent_) > 0 && (!with_presence_ || presence_readers_.count(*agent_) > 0) &&
             response_writers_.count(*agent_) > 0;
    });
  }

  bool send(const nadine::Utterance& utterance) override {
    return utterance_writer_->write(const_cast<nadine::Utterance*>(&utterance));
  }

  bool send_presence(const nadine::UserState& presence, std::chrono::milliseconds timeout) override {
    if (!presence_writer_ || !presence_writer_->write(const_cast<nadine::UserState*>(&presence))) return false;
    return presence_writer_->wait_for_acknowledgments(duration(timeout)) == ReturnCode_t::RETCODE_OK;
  }

  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) override {
    return utterance_writer_->wait_for_acknowledgments(duration(timeout)) == ReturnCode_t::RETCODE_OK;
  }

 private:
  static eprosima::fastrtps::Duration_t duration(std::chrono::milliseconds timeout) {
    return {static_cast<int32_t>(timeout.count() / 1000), static_cast<uint32_t>((timeout.count() % 1000) * 1000000)};
  }

  void on_publication_matched(DataWriter* writer, const PublicationMatchedStatus& status) override {
    std::lock_guard lock(mutex_);
    // The listener may run before create_datawriter() returned: the topic tells the writers apart.
    const bool presence = writer->get_topic()->get_name() == dds::topics::kUserState.name;
    update(presence ? presence_readers_ : utterance_readers_, prefix_of(status.last_subscription_handle),
           status.current_count_change);
  }

  void on_subscription_matched(DataReader* reader, const SubscriptionMatchedStatus& status) override {
    if (reader->get_topicdescription()->get_name() != dds::topics::kRobotResponse.name) return;
    std::lock_guard lock(mutex_);
    update(response_writers_, prefix_of(status.last_publication_handle), status.current_count_change);
  }

  void on_data_available(DataReader* reader) override {
    SampleInfo info;
    if (reader->get_topicdescription()->get_name() == dds::topics::kHeartbeat.name) {
      nadine::Heartbeat beat;
      while (reader->take_next_sample(&beat, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data || beat.service().to_string() != "agent") continue;
        std::lock_guard lock(mutex_);
        const GuidPrefix_t from = prefix_of(info.publication_handle);
        if (beat.state() == static_cast<uint8_t>(LifecycleState::kActive)) {
          agent_ = from;
        } else if (agent_ && *agent_ == from) {
          agent_.reset();  // stopping or restarting: wait for the next one
        }
        changed_.notify_all();
      }
      return;
    }
    nadine::RobotResponse response;
    while (reader->take_next_sample(&response, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data && on_response_) on_response_(response);
    }
  }

  void update(std::multiset<GuidPrefix_t>& set, const GuidPrefix_t& prefix, int change) {
    if (change > 0) set.insert(prefix);
    if (change < 0) {
      if (auto it = set.find(prefix); it != set.end()) set.erase(it);
    }
    changed_.notify_all();
  }

  std::shared_ptr<dds::Participant> participant_;
  ResponseCallback on_response_;
  bool with_presence_ = false;
  DataWriter* utterance_writer_ = nullptr;
  DataWriter* presence_writer_ = nullptr;
  DataReader* response_reader_ = nullptr;
  DataReader* heartbeat_reader_ = nullptr;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<GuidPrefix_t> agent_;
  std::multiset<GuidPrefix_t> utterance_readers_;  // participants whose readers matched our writer
  std::multiset<GuidPrefix_t> presence_readers_;   // ... our presence writer
  std::multiset<GuidPrefix_t> response_writers_;   // participants whose writers matched our reader
};

}  // namespace

Result<std::unique_ptr<AgentLink>> AgentLink::create(std::shared_ptr<dds::Participant> participant,
                                                     ResponseCallback on_response, bool with_presence) {
  auto link = std::make_unique<FastDdsAgentLink>(std::move(participant), std::move(on_response), with_presence);
  if (Status status = link->init(); !status) return status.error();
  return std::unique_ptr<AgentLink>(std::move(link));
}

}  // namespace nadine::cli
