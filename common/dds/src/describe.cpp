#include "roachlab/dds/describe.hpp"

#include <sstream>

namespace roachlab::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;

std::string duration(const eprosima::fastrtps::Duration_t& d) {
  const double ms = d.seconds * 1e3 + d.nanosec * 1e-6;
  std::ostringstream out;
  if (ms >= 1000.0) {
    out << ms / 1000.0 << " s";
  } else {
    out << ms << " ms";
  }
  return out.str();
}

template <class Qos>
std::string describe_common(const Qos& qos, const eprosima::fastrtps::Duration_t* lifespan) {
  std::ostringstream out;
  out << (qos.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS ? "RELIABLE" : "BEST_EFFORT");
  switch (qos.durability().kind) {
    case fdds::VOLATILE_DURABILITY_QOS:
      out << ", VOLATILE";
      break;
    case fdds::TRANSIENT_LOCAL_DURABILITY_QOS:
      out << ", TRANSIENT_LOCAL";
      break;
    case fdds::TRANSIENT_DURABILITY_QOS:
      out << ", TRANSIENT";
      break;
    case fdds::PERSISTENT_DURABILITY_QOS:
      out << ", PERSISTENT";
      break;
  }
  if (qos.history().kind == fdds::KEEP_LAST_HISTORY_QOS) {
    out << ", KEEP_LAST " << qos.history().depth;
  } else {
    out << ", KEEP_ALL";
  }
  if (qos.deadline().period != eprosima::fastrtps::c_TimeInfinite) {
    out << ", deadline " << duration(qos.deadline().period);
  }
  if (lifespan != nullptr && *lifespan != eprosima::fastrtps::c_TimeInfinite) {
    out << ", lifespan " << duration(*lifespan);
  }
  const auto& live = qos.liveliness();
  if (live.kind != fdds::AUTOMATIC_LIVELINESS_QOS ||
      live.lease_duration != eprosima::fastrtps::c_TimeInfinite) {
    out << ", liveliness "
        << (live.kind == fdds::AUTOMATIC_LIVELINESS_QOS         ? "AUTOMATIC"
            : live.kind == fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS ? "MANUAL_BY_TOPIC"
                                                                : "MANUAL_BY_PARTICIPANT");
    if (live.lease_duration != eprosima::fastrtps::c_TimeInfinite) {
      out << " " << duration(live.lease_duration);
    }
  }
  if (qos.ownership().kind == fdds::EXCLUSIVE_OWNERSHIP_QOS)
    out << ", ownership EXCLUSIVE";
  return out.str();
}

}  // namespace

std::string describe(const fdds::DataWriterQos& qos) {
  std::string s = describe_common(qos, &qos.lifespan().duration);
  if (qos.ownership().kind == fdds::EXCLUSIVE_OWNERSHIP_QOS)
    s += " (strength " + std::to_string(qos.ownership_strength().value) + ")";
  return s;
}
std::string describe(const fdds::DataReaderQos& qos) {
  return describe_common(qos, &qos.lifespan().duration);
}

}  // namespace roachlab::dds
