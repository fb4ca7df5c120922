#include "roachlab/monitor/graph.hpp"

#include <algorithm>
#include <tuple>

namespace roachlab::monitor {

std::vector<QosMismatch> find_incompatible(const std::vector<EndpointInfo>& endpoints) {
  std::vector<QosMismatch> out;
  for (const auto& w : endpoints) {
    if (!w.is_writer)
      continue;
    for (const auto& r : endpoints) {
      if (r.is_writer || r.topic != w.topic)
        continue;
      auto reasons = check_compatibility(w.qos, r.qos);
      if (w.type != r.type)
        reasons.push_back({"TYPE", "writer type " + w.type + " != reader type " + r.type});
      if (!reasons.empty())
        out.push_back({w, r, std::move(reasons)});
    }
  }
  return out;
}

void DiscoveryGraph::add_participant(const ParticipantInfo& p) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = participants_.find(p.guid_prefix);
  if (it == participants_.end()) {
    participants_.emplace(p.guid_prefix, p);
  } else {
    const std::int64_t first_seen = it->second.discovered_ns;
    it->second = p;
    it->second.discovered_ns = first_seen;
  }
}

void DiscoveryGraph::remove_participant(const std::string& guid_prefix) {
  std::lock_guard<std::mutex> lock(mutex_);
  participants_.erase(guid_prefix);
  for (auto it = endpoints_.begin(); it != endpoints_.end();) {
    it = it->second.guid_prefix == guid_prefix ? endpoints_.erase(it) : std::next(it);
  }
}

void DiscoveryGraph::add_endpoint(const EndpointInfo& e) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = endpoints_.find(e.guid);
  if (it == endpoints_.end()) {
    endpoints_.emplace(e.guid, e);
  } else {
    const std::int64_t first_seen = it->second.discovered_ns;
    it->second = e;
    it->second.discovered_ns = first_seen;
  }
}

void DiscoveryGraph::remove_endpoint(const std::string& guid) {
  std::lock_guard<std::mutex> lock(mutex_);
  endpoints_.erase(guid);
}

std::vector<ParticipantInfo> DiscoveryGraph::participants() const {
  std::vector<ParticipantInfo> out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [k, p] : participants_)
      out.push_back(p);
  }
  std::sort(out.begin(), out.end(), [](const ParticipantInfo& a, const ParticipantInfo& b) {
    return std::tie(a.name, a.guid_prefix) < std::tie(b.name, b.guid_prefix);
  });
  return out;
}

std::vector<EndpointInfo> DiscoveryGraph::endpoints() const {
  std::vector<EndpointInfo> out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [k, e] : endpoints_)
      out.push_back(e);
  }
  std::sort(out.begin(), out.end(), [](const EndpointInfo& a, const EndpointInfo& b) {
    return std::make_tuple(a.topic, !a.is_writer, a.guid) <
           std::make_tuple(b.topic, !b.is_writer, b.guid);
  });
  return out;
}

ParticipantInfo DiscoveryGraph::participant_of(const EndpointInfo& e) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = participants_.find(e.guid_prefix);
  if (it != participants_.end())
    return it->second;
  ParticipantInfo stub;
  stub.guid_prefix = e.guid_prefix;
  return stub;
}

}  // namespace roachlab::monitor
