// The discovery graph: every participant and endpoint the monitor's participant has discovered,
// filled from DomainParticipantListener callbacks (thread-safe), and the pure checks on it.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "roachlab/monitor/qos.hpp"

namespace roachlab::monitor {

struct ParticipantInfo {
  std::string guid_prefix;  // "01.0f.a3.…", the GUID prefix every endpoint of it shares
  std::string name;         // participant name (service@host for roachlab services)
  // From the roachlab.service / roachlab.host / roachlab.pid properties; for other DDS
  // participants from Fast DDS's fastdds.physical_data.* properties, or empty.
  std::string service;
  std::string host;
  std::string pid;
  bool roachlab = false;  // announced the roachlab.* properties
  std::int64_t discovered_ns = 0;
};

struct EndpointInfo {
  bool is_writer = false;
  std::string guid;         // full GUID text
  std::string guid_prefix;  // its participant's prefix
  std::string topic;
  std::string type;
  QosSummary qos;
  std::int64_t discovered_ns = 0;
};

// A writer and a reader on the same topic that cannot match, with every reason.
struct QosMismatch {
  EndpointInfo writer;
  EndpointInfo reader;
  std::vector<Incompatibility> reasons;  // never empty; a type mismatch is policy "TYPE"
};

// Every writer/reader pair on the same topic that the RxO rules (or differing type names)
// keep apart.
std::vector<QosMismatch> find_incompatible(const std::vector<EndpointInfo>& endpoints);

class DiscoveryGraph {
 public:
  void add_participant(const ParticipantInfo& p);           // discovered or changed
  void remove_participant(const std::string& guid_prefix);  // and every endpoint of it
  void add_endpoint(const EndpointInfo& e);                 // discovered or changed QoS
  void remove_endpoint(const std::string& guid);

  std::vector<ParticipantInfo> participants() const;  // sorted by name
  std::vector<EndpointInfo> endpoints() const;        // sorted by topic, writers first
  // The participant of an endpoint (a stub with only the prefix if not (yet) known).
  ParticipantInfo participant_of(const EndpointInfo& e) const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, ParticipantInfo> participants_;  // by GUID prefix
  std::map<std::string, EndpointInfo> endpoints_;        // by GUID
};

}  // namespace roachlab::monitor
