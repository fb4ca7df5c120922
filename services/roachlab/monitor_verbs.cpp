// `roachlab monitor participants|topics|rates|echo|health`: the DDS monitor (docs/monitor.md).
// The logic is in roachlab_monitor; this file parses flags, waits and prints.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "learning_verbs.hpp"
#include "roachlab/core/time.hpp"
#include "roachlab/monitor/monitor.hpp"
#include "roachlab/runtime/cli_checks.hpp"

namespace roachlab::cli {
namespace {

namespace mon = roachlab::monitor;
using mon::json_number;
using mon::json_string;

struct MonitorOptions {
  double wait_s = 2.0;    // discovery wait (participants, topics)
  double window_s = 2.0;  // statistics window (rates, health)
  bool json = false;
  bool all = false;   // topics: also the ones nobody uses
  bool live = false;  // rates: a report every window until stopped
  std::vector<std::string> topics;
  std::string echo_topic;
  int count = 0;         // echo: 0 = until stopped / timeout
  double timeout_s = 0;  // echo: 0 = none
  bool full = false;     // echo: CameraImage pixels too
  std::vector<std::string> expect, ignore;
};

std::int64_t ns(double s) {
  return static_cast<std::int64_t>(s * 1e9);
}

mon::MonitorSettings config_for(const runtime::ServiceApp& app, bool subscribe,
                                std::vector<std::string> topics = {}) {
  mon::MonitorSettings c;
  c.participant = app.participant_config();
  c.subscribe = subscribe;
  c.topics = std::move(topics);
  return c;
}

std::string who(const mon::ParticipantInfo& p) {
  if (p.name.empty())
    return "?" + p.guid_prefix;
  return p.pid.empty() ? p.name : p.name + " pid " + p.pid;
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v))
    return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// ------------------------------------------------------------------------------ participants

int participants(runtime::ServiceApp& app, const MonitorOptions& o) {
  mon::Monitor monitor(config_for(app, false));
  app.sleep_for(std::chrono::nanoseconds(ns(o.wait_s)));
  const auto ps = monitor.graph().participants();
  const auto eps = monitor.graph().endpoints();
  std::map<std::string, std::pair<int, int>> counts;  // prefix -> writers, readers
  for (const auto& e : eps)
    ++(e.is_writer ? counts[e.guid_prefix].first : counts[e.guid_prefix].second);
  if (o.json) {
    std::cout << "{\"domain\":" << app.participant_config().domain_id << ",\"participants\":[";
    bool first = true;
    for (const auto& p : ps) {
      std::cout << (first ? "" : ",") << "{\"name\":" << json_string(p.name)
                << ",\"service\":" << json_string(p.service) << ",\"host\":" << json_string(p.host)
                << ",\"pid\":" << json_string(p.pid)
                << ",\"guid_prefix\":" << json_string(p.guid_prefix)
                << ",\"roachlab\":" << (p.roachlab ? "true" : "false")
                << ",\"writers\":" << counts[p.guid_prefix].first
                << ",\"readers\":" << counts[p.guid_prefix].second << "}";
      first = false;
    }
    std::cout << "]}\n";
    return 0;
  }
  std::printf("%-28s %-16s %-16s %-8s %-38s %7s %7s\n", "PARTICIPANT", "SERVICE", "HOST", "PID",
              "GUID PREFIX", "WRITERS", "READERS");
  for (const auto& p : ps) {
    std::printf("%-28s %-16s %-16s %-8s %-38s %7d %7d\n", p.name.c_str(),
                p.service.empty() ? "-" : p.service.c_str(), p.host.empty() ? "-" : p.host.c_str(),
                p.pid.empty() ? "-" : p.pid.c_str(), p.guid_prefix.c_str(),
                counts[p.guid_prefix].first, counts[p.guid_prefix].second);
  }
  if (ps.empty()) {
    std::fprintf(stderr, "no participant discovered on domain %d within %g s\n",
                 app.participant_config().domain_id, o.wait_s);
  }
  return 0;
}

// ------------------------------------------------------------------------------ topics

std::string endpoint_json(const mon::EndpointInfo& e, const mon::ParticipantInfo& p) {
  return "{\"guid\":" + json_string(e.guid) + ",\"participant\":" + json_string(p.name) +
         ",\"host\":" + json_string(p.host) + ",\"pid\":" + json_string(p.pid) +
         ",\"type\":" + json_string(e.type) + ",\"qos\":" + json_string(mon::describe(e.qos)) + "}";
}

int topics(runtime::ServiceApp& app, const MonitorOptions& o) {
  mon::Monitor monitor(config_for(app, false));
  app.sleep_for(std::chrono::nanoseconds(ns(o.wait_s)));
  const auto& graph = monitor.graph();
  const auto eps = graph.endpoints();
  const auto bad = monitor.incompatible();
  const auto reports = monitor.report(wall_now_ns(), ns(o.window_s));
  if (o.json) {
    std::cout << "{\"domain\":" << app.participant_config().domain_id << ",\"topics\":[";
    bool first_topic = true;
    for (const auto& t : reports) {
      std::string w, r;
      for (const auto& e : eps) {
        if (e.topic != t.topic)
          continue;
        std::string& s = e.is_writer ? w : r;
        s += (s.empty() ? "" : ",") + endpoint_json(e, graph.participant_of(e));
      }
      if (w.empty() && r.empty() && !o.all)
        continue;
      std::cout << (first_topic ? "" : ",") << "{\"topic\":" << json_string(t.topic)
                << ",\"type\":" << json_string(t.type) << ",\"role\":" << json_string(t.role)
                << ",\"writers\":[" << w << "],\"readers\":[" << r << "]}";
      first_topic = false;
    }
    std::cout << "],\"incompatible\":[";
    bool first = true;
    for (const auto& m : bad) {
      std::string reasons;
      for (const auto& x : m.reasons) {
        reasons += (reasons.empty() ? "" : ",") + std::string("{\"policy\":") +
                   json_string(x.policy) + ",\"detail\":" + json_string(x.detail) + "}";
      }
      std::cout << (first ? "" : ",") << "{\"topic\":" << json_string(m.writer.topic)
                << ",\"writer\":" << endpoint_json(m.writer, graph.participant_of(m.writer))
                << ",\"reader\":" << endpoint_json(m.reader, graph.participant_of(m.reader))
                << ",\"reasons\":[" << reasons << "]}";
      first = false;
    }
    std::cout << "]}\n";
    return 0;
  }
  for (const auto& t : reports) {
    bool any = false;
    for (const auto& e : eps)
      any = any || e.topic == t.topic;
    if (!any && !o.all)
      continue;
    std::printf("%s  %s%s%s\n", t.topic.c_str(), t.type.c_str(), t.role.empty() ? "" : "  role ",
                t.role.c_str());
    if (!any)
      std::printf("  (no writer, no reader)\n");
    for (const auto& e : eps) {
      if (e.topic != t.topic)
        continue;
      const auto p = graph.participant_of(e);
      std::printf("  %s %-34s %s%s%s\n", e.is_writer ? "writer" : "reader", who(p).c_str(),
                  mon::describe(e.qos).c_str(), e.type == t.type ? "" : "  type ",
                  e.type == t.type ? "" : e.type.c_str());
    }
    for (const auto& m : bad) {
      if (m.writer.topic != t.topic)
        continue;
      std::printf(
          "  INCOMPATIBLE writer %s -> reader %s:", who(graph.participant_of(m.writer)).c_str(),
          who(graph.participant_of(m.reader)).c_str());
      for (const auto& x : m.reasons)
        std::printf(" %s (%s);", x.policy.c_str(), x.detail.c_str());
      std::printf("\n");
    }
  }
  if (eps.empty()) {
    std::fprintf(stderr, "no endpoint discovered on domain %d within %g s\n",
                 app.participant_config().domain_id, o.wait_s);
  }
  return 0;
}

// ------------------------------------------------------------------------------ rates

std::string report_json(const mon::TopicReport& t) {
  const auto& s = t.stats;
  std::string j =
      "{\"topic\":" + json_string(t.topic) + ",\"writers\":" + std::to_string(t.writers) +
      ",\"readers\":" + std::to_string(t.readers) +
      ",\"matched_writers\":" + std::to_string(t.matched_writers) +
      ",\"alive_writers\":" + std::to_string(t.alive_writers) +
      ",\"samples\":" + std::to_string(s.samples) +
      ",\"total_samples\":" + std::to_string(s.total_samples) +
      ",\"rate_hz\":" + json_number(s.rate_hz) +
      ",\"interval_mean_ms\":" + json_number(s.interval_mean_ms) +
      ",\"jitter_ms\":" + json_number(s.jitter_ms) +
      ",\"interval_max_ms\":" + json_number(s.interval_max_ms) +
      ",\"latency_p50_ms\":" + json_number(s.latency_p50_ms) +
      ",\"latency_p99_ms\":" + json_number(s.latency_p99_ms) +
      ",\"latency_max_ms\":" + json_number(s.latency_max_ms) + ",\"deadline_ms\":" +
      (s.deadline_ns == mon::kInfinite ? std::string("null") : json_number(s.deadline_ns * 1e-6)) +
      ",\"deadline_missed\":" + std::to_string(s.deadline_missed) +
      ",\"gaps_over_deadline\":" + std::to_string(s.gaps_over_deadline) +
      ",\"liveliness_lost\":" + std::to_string(s.liveliness_lost) +
      ",\"liveliness_recovered\":" + std::to_string(s.liveliness_recovered) +
      ",\"last_age_ms\":" + json_number(s.last_age_ms) +
      ",\"incompatible_qos_events\":" + std::to_string(t.incompatible_events) + "}";
  return j;
}

void print_rates(const std::vector<mon::TopicReport>& reports, const MonitorOptions& o) {
  if (!o.json) {
    std::printf("%-24s %3s %6s %8s %8s %7s %8s %8s %8s %8s %5s %5s %7s %8s\n", "TOPIC", "W",
                "SAMPLES", "RATE_HZ", "IVL_MS", "JIT_MS", "LAT50_MS", "LAT99_MS", "MAXGAP",
                "DEADLINE", "MISS", "GAPS", "LIVE-/+", "AGE_MS");
  }
  for (const auto& t : reports) {
    if (!t.subscribed || (o.topics.empty() && t.writers == 0 && t.stats.total_samples == 0))
      continue;
    if (o.json) {
      std::cout << report_json(t) << "\n";
      continue;
    }
    const auto& s = t.stats;
    const std::string live =
        std::to_string(s.liveliness_lost) + "/" + std::to_string(s.liveliness_recovered);
    std::printf("%-24s %3d %6llu %8s %8s %7s %8s %8s %8s %8s %5llu %5llu %7s %8s\n",
                t.topic.c_str(), t.writers, static_cast<unsigned long long>(s.samples),
                fixed(s.rate_hz, 1).c_str(), fixed(s.interval_mean_ms, 1).c_str(),
                fixed(s.jitter_ms, 2).c_str(), fixed(s.latency_p50_ms, 2).c_str(),
                fixed(s.latency_p99_ms, 2).c_str(), fixed(s.interval_max_ms, 1).c_str(),
                mon::duration_text(s.deadline_ns).c_str(),
                static_cast<unsigned long long>(s.deadline_missed),
                static_cast<unsigned long long>(s.gaps_over_deadline), live.c_str(),
                fixed(s.last_age_ms, 0).c_str());
  }
  std::fflush(stdout);
}

int rates(runtime::ServiceApp& app, const MonitorOptions& o) {
  mon::Monitor monitor(config_for(app, true, o.topics));
  const auto window = std::chrono::nanoseconds(ns(o.window_s));
  do {
    if (!app.sleep_for(window))
      break;
    print_rates(monitor.report(wall_now_ns(), ns(o.window_s)), o);
    if (o.live && !o.json)
      std::printf("\n");
  } while (o.live && !app.stop_requested());
  return 0;
}

// ------------------------------------------------------------------------------ echo

int echo(runtime::ServiceApp& app, const MonitorOptions& o) {
  std::mutex m;
  int printed = 0;
  auto cfg = config_for(app, true, {o.echo_topic});
  cfg.json.full = o.full;
  cfg.keep_ns = 1'000'000'000;
  cfg.on_sample = [&](const std::string& topic, const dds::SampleMeta& meta,
                      const std::string& json) {
    std::lock_guard<std::mutex> lock(m);
    if (o.count > 0 && printed >= o.count)
      return;
    std::string line =
        "{\"topic\":" + json_string(topic) + ",\"writer\":" + json_string(meta.writer_guid) +
        ",\"source_timestamp_ns\":" + std::to_string(meta.source_timestamp_ns) +
        ",\"reception_timestamp_ns\":" + std::to_string(meta.reception_timestamp_ns) +
        ",\"data\":" + json + "}\n";
    std::fwrite(line.data(), 1, line.size(), stdout);
    std::fflush(stdout);
    if (o.count > 0 && ++printed >= o.count)
      app.request_stop();
  };
  mon::Monitor monitor(std::move(cfg));
  if (o.timeout_s > 0) {
    app.sleep_for(std::chrono::nanoseconds(ns(o.timeout_s)));
  } else {
    app.wait_for_stop();
  }
  std::lock_guard<std::mutex> lock(m);
  if (o.count > 0 && printed < o.count) {
    std::fprintf(stderr, "roachlab monitor echo: %d of %d samples on %s within %g s\n", printed,
                 o.count, o.echo_topic.c_str(), o.timeout_s);
    return 1;
  }
  return 0;
}

// ------------------------------------------------------------------------------ health

int health(runtime::ServiceApp& app, const MonitorOptions& o) {
  mon::HealthOptions h;
  h.expect = o.expect;
  h.ignore = o.ignore;
  try {
    mon::Monitor monitor(config_for(app, true));
    app.sleep_for(std::chrono::nanoseconds(ns(o.window_s)));
    auto evaluate = [&] {
      const std::int64_t now = wall_now_ns();
      auto reports = monitor.report(now, ns(o.window_s));
      auto problems = mon::assess_health(reports, monitor.incompatible(), now, h);
      return std::make_pair(std::move(reports), std::move(problems));
    };
    auto [reports, problems] = evaluate();
    // A deadline that looks missed is confirmed one deadline later (a late sample under load
    // is a counted miss, not a deadline "being missed").
    std::int64_t confirm = 0;
    for (const auto& p : problems) {
      if (p.kind != "deadline")
        continue;
      for (const auto& t : reports) {
        if (t.topic == p.topic)
          confirm = std::max(confirm, std::min<std::int64_t>(t.stats.deadline_ns, 1'000'000'000));
      }
    }
    if (confirm > 0) {
      app.sleep_for(std::chrono::nanoseconds(confirm));
      std::tie(reports, problems) = evaluate();
    }
    const bool healthy = problems.empty();
    int flowing = 0;
    for (const auto& t : reports)
      flowing += t.subscribed && t.writers > 0 && t.stats.samples > 0;
    if (o.json) {
      std::cout << "{\"healthy\":" << (healthy ? "true" : "false")
                << ",\"window_s\":" << json_number(o.window_s) << ",\"problems\":[";
      bool first = true;
      for (const auto& p : problems) {
        std::cout << (first ? "" : ",") << "{\"topic\":" << json_string(p.topic)
                  << ",\"kind\":" << json_string(p.kind) << ",\"detail\":" << json_string(p.detail)
                  << "}";
        first = false;
      }
      std::cout << "],\"topics\":[";
      first = true;
      for (const auto& t : reports) {
        if (!t.subscribed || (t.writers == 0 && t.readers == 0))
          continue;
        std::cout << (first ? "" : ",") << report_json(t);
        first = false;
      }
      std::cout << "]}\n";
    } else {
      std::printf("%s: %d topic(s) flowing, %zu problem(s) over %g s on domain %d\n",
                  healthy ? "healthy" : "UNHEALTHY", flowing, problems.size(), o.window_s,
                  app.participant_config().domain_id);
      for (const auto& p : problems) {
        std::printf("  %-24s %-16s %s\n", p.topic.c_str(), p.kind.c_str(), p.detail.c_str());
      }
    }
    return healthy ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "roachlab monitor health: error: %s\n", e.what());
    return 3;
  }
}

}  // namespace

void add_monitor_verbs(CLI::App& app, runtime::ServiceApp& service, std::vector<Verb>& verbs) {
  auto o = std::make_shared<MonitorOptions>();
  std::vector<std::string> names;
  for (const auto& t : dds::kAllTopics)
    names.emplace_back(t.name);
  auto* cmd = app.add_subcommand(
      "monitor", "Inspect the live DDS system: participants, topics and QoS, rates, echo, health");
  cmd->require_subcommand(1);
  cmd->fallthrough();

  auto* p = cmd->add_subcommand("participants",
                                "List the discovered participants with service, host and pid");
  p->add_option("--wait", o->wait_s, "Listen this long for discovery [s]")
      ->check(roachlab::cli_checks::Range(0.1, 600.0))
      ->capture_default_str();
  p->add_flag("--json", o->json, "Print one JSON document");
  p->fallthrough();
  verbs.push_back({p, [o, &service] { return participants(service, *o); }});

  auto* t = cmd->add_subcommand(
      "topics", "List topics with their types, writers and readers with QoS, incompatible pairs");
  t->add_option("--wait", o->wait_s, "Listen this long for discovery [s]")
      ->check(roachlab::cli_checks::Range(0.1, 600.0))
      ->capture_default_str();
  t->add_flag("--json", o->json, "Print one JSON document");
  t->add_flag("--all", o->all, "Also list roachlab topics nobody writes or reads");
  t->fallthrough();
  verbs.push_back({t, [o, &service] { return topics(service, *o); }});

  auto* r = cmd->add_subcommand(
      "rates", "Per-topic rate, jitter, latency, deadline misses and liveliness over a window");
  r->add_option("--window", o->window_s, "Statistics window [s]")
      ->check(roachlab::cli_checks::Range(0.2, 600.0))
      ->capture_default_str();
  r->add_option("--topic", o->topics, "Only this topic (repeatable)")->check(CLI::IsMember(names));
  r->add_flag("--live", o->live, "Print a report every window until stopped (Ctrl-C)");
  r->add_flag("--json", o->json, "One JSON object per topic and window");
  r->fallthrough();
  verbs.push_back({r, [o, &service] { return rates(service, *o); }});

  auto* e = cmd->add_subcommand("echo", "Print a topic's samples as JSON lines");
  e->add_option("topic", o->echo_topic, "Topic name, e.g. roach/rigid_body_pose")
      ->required()
      ->check(CLI::IsMember(names));
  e->add_option("--count", o->count, "Stop after this many samples (0: until stopped)")
      ->check(roachlab::cli_checks::NonNegativeNumber)
      ->capture_default_str();
  e->add_option("--timeout", o->timeout_s,
                "Give up after this long [s] (exit 1 if fewer than --count arrived; 0: never)")
      ->check(roachlab::cli_checks::NonNegativeNumber)
      ->capture_default_str();
  e->add_flag("--full", o->full, "CameraImage: print the pixel bytes too");
  e->fallthrough();
  verbs.push_back({e, [o, &service] { return echo(service, *o); }});

  auto* h = cmd->add_subcommand(
      "health",
      "One-shot health summary: exit 0 healthy, 1 a deadline is being missed, a writer is "
      "missing or a QoS pair is incompatible, 2 usage error, 3 the monitor could not start");
  h->add_option("--window", o->window_s, "Listen this long before judging [s]")
      ->check(roachlab::cli_checks::Range(0.2, 600.0))
      ->capture_default_str();
  h->add_option("--expect", o->expect, "Topic that must have a writer (repeatable)")
      ->check(CLI::IsMember(names));
  h->add_option("--ignore", o->ignore, "Topic left out of every check (repeatable)");
  h->add_flag("--json", o->json, "Print one JSON document");
  h->fallthrough();
  verbs.push_back({h, [o, &service] { return health(service, *o); }});
}

}  // namespace roachlab::cli
