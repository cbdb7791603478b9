#pragma once
// QoS of a topic, from the table, for Fast DDS writers and readers.
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "nadine/dds/topics.h"

namespace nadine::dds {

eprosima::fastdds::dds::DataWriterQos writer_qos(const QosSpec& spec);
eprosima::fastdds::dds::DataReaderQos reader_qos(const QosSpec& spec);

}  // namespace nadine::dds
