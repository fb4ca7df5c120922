// Human-readable summaries of QoS, used by `roachlab topics` and checked against docs/topics.md.
#pragma once

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <string>

namespace roachlab::dds {

// "RELIABLE, VOLATILE, KEEP_LAST 1, deadline 120 ms, lifespan 200 ms, liveliness MANUAL_BY_TOPIC
// 300 ms" (infinite durations and automatic/infinite liveliness are left out).
std::string describe(const eprosima::fastdds::dds::DataWriterQos& qos);
std::string describe(const eprosima::fastdds::dds::DataReaderQos& qos);

}  // namespace roachlab::dds
