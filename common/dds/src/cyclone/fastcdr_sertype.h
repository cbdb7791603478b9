#pragma once
// A Cyclone DDS sertype whose samples are the fastddsgen C++ classes every service uses. Its serdata
// holds the XCDR1 bytes (encapsulation header first) that the Fast DDS TopicDataType produces, so
// no per-type conversion exists, and a Cyclone participant and a Fast DDS participant exchange the
// very same bytes on the wire. Instances are identified by the 16-byte DDSI key hash the
// TopicDataType computes (the value Fast DDS sends as PID_KEY_HASH), which lets a dispose that
// carries only a key hash (as Fast DDS sends them) find its instance.
// Fast DDS first: Cyclone's ddsi headers define PID_* macros that break Fast DDS's enums.
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <dds/ddsi/ddsi_sertype.h>

namespace nadine::dds::cyclone {

// A new sertype with one reference, for dds_create_topic_sertype (which takes that reference).
ddsi_sertype* make_sertype(const eprosima::fastdds::dds::TypeSupport& type);

}  // namespace nadine::dds::cyclone
