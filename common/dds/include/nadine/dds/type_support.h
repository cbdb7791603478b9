#pragma once
// Maps each generated IDL type to its Fast DDS PubSubType, so Publisher<T> needs only T.
#include "nadinePubSubTypes.h"

namespace nadine::dds {

template <class T>
struct TypeSupportOf;  // undefined for types that are not topics

#define NADINE_DDS_TYPE(T, NAME)                              \
  template <>                                                 \
  struct TypeSupportOf<::nadine::T> {                         \
    using PubSub = ::nadine::T##PubSubType;                   \
    static constexpr const char* kName = NAME;                \
  };

NADINE_DDS_TYPE(VideoFrame, "nadine::VideoFrame")
NADINE_DDS_TYPE(AudioChunk, "nadine::AudioChunk")
NADINE_DDS_TYPE(FaceArray, "nadine::FaceArray")
NADINE_DDS_TYPE(UserState, "nadine::UserState")
NADINE_DDS_TYPE(VoiceActivity, "nadine::VoiceActivity")
NADINE_DDS_TYPE(Utterance, "nadine::Utterance")
NADINE_DDS_TYPE(RobotResponse, "nadine::RobotResponse")
NADINE_DDS_TYPE(DialogueTurn, "nadine::DialogueTurn")
NADINE_DDS_TYPE(AgentStatus, "nadine::AgentStatus")
NADINE_DDS_TYPE(MemoryEvent, "nadine::MemoryEvent")
NADINE_DDS_TYPE(AffectState, "nadine::AffectState")
NADINE_DDS_TYPE(RobotSpeech, "nadine::RobotSpeech")
NADINE_DDS_TYPE(AnimationFrame, "nadine::AnimationFrame")
NADINE_DDS_TYPE(ActuatorState, "nadine::ActuatorState")
NADINE_DDS_TYPE(EmergencyStop, "nadine::EmergencyStop")
NADINE_DDS_TYPE(Heartbeat, "nadine::Heartbeat")

#undef NADINE_DDS_TYPE

}  // namespace nadine::dds
