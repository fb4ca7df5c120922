#include "roachlab/monitor/monitor.hpp"

#include <algorithm>
#include <cmath>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "roachlab/core/time.hpp"

namespace roachlab::monitor {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

bool Monitor::is_monitor(const ParticipantInfo& p) {
  return p.roachlab && p.service == kMonitorService;
}

namespace {

template <class T>
std::string text(const T& v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Discovery callbacks -> graph. Runs on Fast DDS's discovery threads.
class GraphListener : public fdds::DomainParticipantListener {
 public:
  explicit GraphListener(DiscoveryGraph& graph) : graph_(graph) {}

  void on_participant_discovery(fdds::DomainParticipant* self,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    if (is_self(self, info.info.m_guid.guidPrefix))
      return;
    const std::string prefix = text(info.info.m_guid.guidPrefix);
    if (info.status == rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT ||
        info.status == rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT) {
      graph_.remove_participant(prefix);
      return;
    }
    ParticipantInfo p;
    p.guid_prefix = prefix;
    p.name = info.info.m_participantName.to_string();
    p.discovered_ns = wall_now_ns();
    std::string fast_host, fast_process;
    for (auto it = info.info.m_properties.begin(); it != info.info.m_properties.end(); ++it) {
      const std::string key = it->first(), value = it->second();
      if (key == dds::kPropertyService) {
        p.service = value;
        p.roachlab = true;
      } else if (key == dds::kPropertyHost) {
        p.host = value;
      } else if (key == dds::kPropertyPid) {
        p.pid = value;
      } else if (key == "fastdds.physical_data.host") {
        fast_host = value;
      } else if (key == "fastdds.physical_data.process") {
        fast_process = value;
      }
    }
    if (p.host.empty())
      p.host = fast_host;
    if (p.pid.empty())
      p.pid = fast_process;
    graph_.add_participant(p);
  }

  void on_publisher_discovery(fdds::DomainParticipant* self,
                              rtps::WriterDiscoveryInfo&& info) override {
    on_endpoint(self, info.info, true, info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER);
  }

  void on_subscriber_discovery(fdds::DomainParticipant* self,
                               rtps::ReaderDiscoveryInfo&& info) override {
    on_endpoint(self, info.info, false, info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER);
  }

 private:
  // A discovered (or removed) writer or reader: WriterProxyData / ReaderProxyData share these.
  template <class ProxyData>
  void on_endpoint(fdds::DomainParticipant* self, const ProxyData& data, bool is_writer,
                   bool removed) {
    if (is_self(self, data.guid().guidPrefix))
      return;
    const std::string guid = text(data.guid());
    if (removed) {
      graph_.remove_endpoint(guid);
      return;
    }
    EndpointInfo e;
    e.is_writer = is_writer;
    e.guid = guid;
    e.guid_prefix = text(data.guid().guidPrefix);
    e.topic = data.topicName().to_string();
    e.type = data.typeName().to_string();
    e.qos = summarize(data.m_qos);
    e.discovered_ns = wall_now_ns();
    graph_.add_endpoint(e);
  }

  // Fast DDS reports the monitor's own endpoints too; the graph holds only the others.
  static bool is_self(fdds::DomainParticipant* self, const rtps::GuidPrefix_t& prefix) {
    return self != nullptr && self->guid().guidPrefix == prefix;
  }

  DiscoveryGraph& graph_;
};

// Reader side of one subscribed topic.
struct Subscription {
  std::string topic;
  std::string role;
  std::shared_ptr<void> reader;  // dds::Reader<T>
  std::function<std::int32_t()> matched;
  std::function<std::int32_t()> alive;
  std::function<std::uint64_t()> incompatible;
};

}  // namespace

struct Monitor::Impl {
  MonitorSettings config;
  DiscoveryGraph graph;
  GraphListener listener{graph};
  std::unique_ptr<dds::Participant> participant;
  mutable std::mutex mutex;                 // guards stats
  std::map<std::string, TopicStats> stats;  // by topic
  std::vector<Subscription> subscriptions;  // destroyed before the participant

  template <class T>
  void subscribe(const dds::Topic<T>& topic) {
    const std::string name(topic.name);
    const bool selected =
        config.topics.empty() ||
        std::find(config.topics.begin(), config.topics.end(), name) != config.topics.end();
    if (!config.subscribe || !selected)
      return;
    const auto qos = participant->reader_qos(topic.role);
    {
      std::lock_guard<std::mutex> lock(mutex);
      stats.emplace(name, TopicStats(summarize(qos).deadline_ns, config.keep_ns));
    }
    auto reader = participant->create_reader(
        topic, [this, name](const T& sample, const dds::SampleMeta& meta) {
          {
            std::lock_guard<std::mutex> lock(mutex);
            stats.at(name).add_sample(meta.source_timestamp_ns, meta.reception_timestamp_ns);
          }
          if (config.on_sample)
            config.on_sample(name, meta, to_json(sample, config.json));
        });
    dds::Reader<T>* raw = reader.get();
    Subscription s;
    s.topic = name;
    s.role = std::string(topic.role);
    s.matched = [raw] { return raw->matched(); };
    s.alive = [raw] { return raw->counters().alive_writers.load(); };
    s.incompatible = [raw] { return raw->counters().incompatible_qos.load(); };
    s.reader = std::shared_ptr<void>(reader.release(),
                                     [](void* p) { delete static_cast<dds::Reader<T>*>(p); });
    subscriptions.push_back(std::move(s));
  }

  void on_event(const dds::Event& e) {
    if (e.is_writer)
      return;
    const std::int64_t now = wall_now_ns();
    std::lock_guard<std::mutex> lock(mutex);
    auto it = stats.find(e.topic);
    if (it == stats.end())
      return;
    switch (e.kind) {
      case dds::EventKind::kDeadlineMissed:
        it->second.add_deadline_miss(now);
        break;
      case dds::EventKind::kLivelinessLost:
        it->second.add_liveliness_change(now, false);
        break;
      case dds::EventKind::kLivelinessRecovered:
        it->second.add_liveliness_change(now, true);
        break;
      default:
        break;
    }
  }
};

Monitor::Monitor(MonitorSettings config) : impl_(std::make_unique<Impl>()) {
  for (const auto& t : config.topics) {
    if (dds::find_topic(t) == nullptr)
      throw std::invalid_argument("unknown topic '" + t + "'");
  }
  impl_->config = std::move(config);
  dds::ParticipantSettings pc = impl_->config.participant;
  pc.service = kMonitorService;
  pc.listener = &impl_->listener;
  pc.super_client = true;  // through a discovery server, see every participant
  impl_->participant = std::make_unique<dds::Participant>(pc);
  Impl* impl = impl_.get();
  impl_->participant->set_event_callback([impl](const dds::Event& e) { impl->on_event(e); });
  // Every topic of the table (dds/topics.hpp).
#define ROACHLAB_MONITOR_SUBSCRIBE(constant, Type, name, role) \
  impl_->subscribe(dds::topics::constant);
  ROACHLAB_DDS_TOPICS(ROACHLAB_MONITOR_SUBSCRIBE)
#undef ROACHLAB_MONITOR_SUBSCRIBE
}

Monitor::~Monitor() {
  // Readers first (their callbacks use the stats), then the participant; the listener (a member
  // of Impl) outlives both.
  impl_->subscriptions.clear();
  impl_->participant.reset();
}

const std::string& Monitor::name() const {
  return impl_->participant->name();
}
const DiscoveryGraph& Monitor::graph() const {
  return impl_->graph;
}
std::vector<QosMismatch> Monitor::incompatible() const {
  return find_incompatible(impl_->graph.endpoints());
}

std::vector<TopicReport> Monitor::report(std::int64_t now_ns, std::int64_t window_ns) const {
  std::vector<TopicReport> out;
  std::map<std::string, std::size_t> index;
  for (const auto& t : dds::kAllTopics) {
    TopicReport r;
    r.topic = std::string(t.name);
    r.type = std::string(t.type);
    r.role = std::string(t.role);
    r.known = true;
    index[r.topic] = out.size();
    out.push_back(r);
  }
  std::set<std::string> monitors;
  for (const auto& p : impl_->graph.participants()) {
    if (is_monitor(p))
      monitors.insert(p.guid_prefix);
  }
  for (const auto& e : impl_->graph.endpoints()) {
    auto it = index.find(e.topic);
    if (it == index.end()) {
      TopicReport r;
      r.topic = e.topic;
      r.type = e.type;
      it = index.emplace(e.topic, out.size()).first;
      out.push_back(r);
    }
    if (monitors.count(e.guid_prefix) != 0)
      continue;
    TopicReport& r = out[it->second];
    if (e.is_writer) {
      ++r.writers;
      if (r.oldest_writer_ns == 0 || e.discovered_ns < r.oldest_writer_ns)
        r.oldest_writer_ns = e.discovered_ns;
    } else {
      ++r.readers;
    }
  }
  for (const auto& s : impl_->subscriptions) {
    TopicReport& r = out[index.at(s.topic)];
    r.subscribed = true;
    r.matched_writers = s.matched();
    r.alive_writers = s.alive();
    r.incompatible_events = s.incompatible();
  }
  std::lock_guard<std::mutex> lock(impl_->mutex);
  for (auto& r : out) {
    auto it = impl_->stats.find(r.topic);
    if (it != impl_->stats.end())
      r.stats = it->second.summarize(now_ns, window_ns);
  }
  return out;
}

std::vector<HealthProblem> assess_health(const std::vector<TopicReport>& topics,
                                         const std::vector<QosMismatch>& mismatches,
                                         std::int64_t now_ns, const HealthOptions& o) {
  auto listed = [](const std::vector<std::string>& v, const std::string& t) {
    return std::find(v.begin(), v.end(), t) != v.end();
  };
  std::vector<HealthProblem> out;
  for (const auto& t : topics) {
    if (listed(o.ignore, t.topic))
      continue;
    const std::int64_t deadline = t.stats.deadline_ns;
    const bool has_deadline = t.subscribed && deadline != kInfinite;
    if (t.writers == 0) {
      if (listed(o.expect, t.topic)) {
        out.push_back({t.topic, "no-writer", "expected, but no writer is discovered"});
      } else if (has_deadline && t.readers > 0) {
        out.push_back({t.topic, "no-writer",
                       std::to_string(t.readers) + " reader(s) with a " + duration_text(deadline) +
                           " deadline, no writer"});
      }
      continue;
    }
    if (!has_deadline)
      continue;
    const bool known_long_enough = now_ns - t.oldest_writer_ns > deadline + o.grace_ns;
    if (std::isnan(t.stats.last_age_ms)) {
      if (known_long_enough) {
        out.push_back({t.topic, "deadline",
                       "no sample from " + std::to_string(t.writers) + " writer(s) in " +
                           duration_text(now_ns - t.oldest_writer_ns) + " (deadline " +
                           duration_text(deadline) + ")"});
      }
    } else if (t.stats.deadline_being_missed) {
      out.push_back({t.topic, "deadline",
                     "newest sample " +
                         duration_text(static_cast<std::int64_t>(t.stats.last_age_ms * 1e6)) +
                         " old > deadline " + duration_text(deadline)});
    }
  }
  for (const auto& m : mismatches) {
    if (listed(o.ignore, m.writer.topic))
      continue;
    std::string why;
    for (const auto& r : m.reasons)
      why += (why.empty() ? "" : "; ") + r.policy + ": " + r.detail;
    out.push_back({m.writer.topic, "incompatible-qos",
                   "writer " + m.writer.guid + " / reader " + m.reader.guid + ": " + why});
  }
  return out;
}

}  // namespace roachlab::monitor
