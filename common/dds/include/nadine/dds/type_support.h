#pragma once
// Maps each generated IDL type to its Fast DDS PubSubType, so Publisher<T> needs only T.
#include "nadinePubSubTypes.h"

namespace nadine::dds {

template <class T>
struct TypeSupportOf;  // undefined for types that are not topics

#define NADINE_DDS_TYPE(T)            \
  template <>                         \
  struct TypeSupportOf<::nadine::T> { \
    using PubSub = ::nadine::T##PubSubType; \
  };

NADINE_DDS_TYPE(VideoFrame)
NADINE_DDS_TYPE(AudioChunk)
NADINE_DDS_TYPE(FaceArray)
NADINE_DDS_TYPE(UserState)
NADINE_DDS_TYPE(VoiceActivity)
NADINE_DDS_TYPE(Utterance)
NADINE_DDS_TYPE(RobotResponse)
NADINE_DDS_TYPE(DialogueTurn)
NADINE_DDS_TYPE(AgentStatus)
NADINE_DDS_TYPE(MemoryEvent)
NADINE_DDS_TYPE(AffectState)
NADINE_DDS_TYPE(RobotSpeech)
NADINE_DDS_TYPE(AnimationFrame)
NADINE_DDS_TYPE(ActuatorState)
NADINE_DDS_TYPE(EmergencyStop)
NADINE_DDS_TYPE(Heartbeat)

#undef NADINE_DDS_TYPE

}  // namespace nadine::dds
