// `roachlab bag record | play | info`: MCAP recordings of the live topics (docs/recording.md).
// record subscribes to topics by name and writes each sample's CDR bytes with the IDL as its
// schema; play republishes them with their recorded spacing; info says what a file holds.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include "learning_verbs.hpp"
#include "roach_idl_text.hpp"
#include "roachlab/bag/mcap.hpp"
#include "roachlab/bag/playback.hpp"
#include "roachlab/core/time.hpp"
#include "roachlab/dds/serialized.hpp"
#include "roachlab/runtime/cli_checks.hpp"
#include "roachlab/runtime/progress.hpp"

namespace roachlab::cli {
namespace {

std::vector<std::string> split_topics(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  std::string t;
  while (std::getline(in, t, ','))
    if (!t.empty())
      out.push_back(t);
  return out;
}

// Every name must be a roachlab topic: a typo would otherwise record or play nothing, silently.
void check_topics(const std::vector<std::string>& names) {
  for (const auto& n : names)
    if (dds::find_topic(n) == nullptr)
      throw std::invalid_argument("--topics: '" + n +
                                  "' is not a roachlab topic (`roachlab topics` lists them)");
}

struct RecordOptions {
  std::string out;
  std::string topics;  // comma-separated; empty: every topic
  double duration_s = 0;
  std::string compression = "zstd";
  std::size_t chunk_kib = 1024;
  int chunk_age_ms = 1000;
  bool overwrite = false;
  std::size_t queue_mib = 256;
};

struct Pending {
  std::size_t topic;  // index into the recorded topic names
  std::uint64_t log_ns, publish_ns;
  std::vector<std::uint8_t> bytes;
};

int record(runtime::ServiceApp& app, const RecordOptions& o) {
  std::vector<std::string> names = split_topics(o.topics);
  check_topics(names);
  if (names.empty())
    for (const auto& t : dds::kAllTopics)
      names.emplace_back(t.name);
  if (std::filesystem::exists(o.out) && !o.overwrite)
    throw std::invalid_argument("--out " + o.out + " exists (--overwrite replaces it)");

  bag::McapWriterSettings ws;
  ws.compression = o.compression == "none" ? bag::Compression::kNone : bag::Compression::kZstd;
  ws.chunk_size = o.chunk_kib * 1024;
  ws.chunk_max_age_ns = static_cast<std::int64_t>(o.chunk_age_ms) * kNsPerMs;
  ws.library = "roachlab " ROACHLAB_VERSION;
  bag::McapWriter writer(o.out, ws);

  // Samples wait in a queue for the main thread, which writes and compresses: a DDS listener
  // thread never blocks on the disk. Past queue_mib the newest are dropped (and counted).
  std::mutex m;
  std::deque<Pending> queue;
  std::size_t queued_bytes = 0;
  std::uint64_t dropped = 0;
  const std::size_t queue_limit = o.queue_mib << 20;

  // Schemas and channels are added when a topic's first sample arrives, so the file describes
  // only what it holds (each schema carries the whole IDL text, about 17 kB).
  std::vector<std::uint16_t> channel_of(names.size(), 0);
  auto channel = [&](std::size_t topic) {
    if (channel_of[topic] == 0) {
      const dds::TopicInfo* info = dds::find_topic(names[topic]);
      const std::uint16_t schema =
          writer.add_schema(std::string(info->type), "omgidl", std::string(idl::kRoachIdl));
      channel_of[topic] = writer.add_channel(
          schema, names[topic], "cdr",
          {{"dds_type", std::string(info->type)}, {"qos_role", std::string(info->role)}});
    }
    return channel_of[topic];
  };
  dds::Participant participant(app.participant_config());
  std::vector<std::unique_ptr<dds::SerializedReader>> readers;
  for (std::size_t topic = 0; topic < names.size(); ++topic) {
    readers.push_back(dds::create_serialized_reader(
        participant, names[topic],
        [&, topic](const std::uint8_t* data, std::size_t size, const dds::SampleMeta& meta) {
          const std::int64_t now = wall_now_ns();
          Pending p{topic,
                    static_cast<std::uint64_t>(
                        meta.reception_timestamp_ns > 0 ? meta.reception_timestamp_ns : now),
                    static_cast<std::uint64_t>(
                        meta.source_timestamp_ns > 0 ? meta.source_timestamp_ns : now),
                    std::vector<std::uint8_t>(data, data + size)};
          std::lock_guard<std::mutex> lock(m);
          if (queued_bytes + size > queue_limit) {
            ++dropped;
            return;
          }
          queued_bytes += size;
          queue.push_back(std::move(p));
        }));
  }
  std::map<std::uint16_t, std::uint32_t> sequence;
  const auto end = std::chrono::steady_clock::now() +
                   std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                       std::chrono::duration<double>(o.duration_s > 0 ? o.duration_s : 1e9));
  auto drain = [&] {
    std::deque<Pending> batch;
    {
      std::lock_guard<std::mutex> lock(m);
      batch.swap(queue);
      queued_bytes = 0;
    }
    for (const auto& p : batch) {
      const std::uint16_t c = channel(p.topic);
      writer.write({c, sequence[c]++, p.log_ns, p.publish_ns}, p.bytes.data(), p.bytes.size());
    }
    writer.poll(wall_now_ns());
  };
  std::fprintf(stderr, "roachlab bag record: %zu topics -> %s\n", names.size(), o.out.c_str());
  while (!app.stop_requested() && std::chrono::steady_clock::now() < end) {
    app.sleep_for(std::chrono::milliseconds(50));
    drain();
  }
  readers.clear();  // no more callbacks
  drain();
  writer.close();
  const auto& c = writer.counts();
  std::printf("%llu messages on %zu topics, %llu chunks, %llu bytes -> %s",
              static_cast<unsigned long long>(c.messages), c.per_channel.size(),
              static_cast<unsigned long long>(c.chunks),
              static_cast<unsigned long long>(writer.bytes_written()), o.out.c_str());
  if (dropped > 0)
    std::printf(" (%llu dropped: the disk fell behind)", static_cast<unsigned long long>(dropped));
  std::printf("\n");
  return 0;
}

struct PlayOptions {
  std::string file;
  double rate = 1.0;
  double start_s = 0;
  bool loop = false;
  std::string topics;
  bool no_retime = false;
  int settle_ms = 1000;
};

int play(runtime::ServiceApp& app, const PlayOptions& o) {
  bag::PlaybackSettings ps;
  ps.rate = o.rate;
  ps.start_offset_s = o.start_s;
  for (const auto& t : split_topics(o.topics)) {
    check_topics({t});
    ps.topics.insert(t);
  }
  // What the file holds (channels, time range) before anything is sent.
  const bag::McapScan scan = bag::read_mcap(o.file);
  if (scan.counts.messages == 0) {
    std::fprintf(stderr, "roachlab bag play: %s holds no messages%s%s\n", o.file.c_str(),
                 scan.stopped_because.empty() ? "" : ": ", scan.stopped_because.c_str());
    return 1;
  }
  if (!scan.complete)
    std::fprintf(stderr, "roachlab bag play: %s: %s; playing the %llu messages before it\n",
                 o.file.c_str(), scan.stopped_because.c_str(),
                 static_cast<unsigned long long>(scan.counts.messages));

  dds::Participant participant(app.participant_config());
  std::map<std::uint16_t, std::unique_ptr<dds::SerializedWriter>> writers;
  std::uint64_t skipped_unknown = 0;
  {
    const bag::PlaybackClock probe(ps, scan.counts.first_log_time_ns, 0);
    for (const auto& [id, ch] : scan.channels) {
      if (!probe.plays(ch.topic))
        continue;
      if (ch.message_encoding != "cdr" || dds::find_topic(ch.topic) == nullptr) {
        std::fprintf(stderr,
                     "roachlab bag play: channel %s (%s) is not a roachlab topic: skipped\n",
                     ch.topic.c_str(), ch.message_encoding.c_str());
        continue;
      }
      writers[id] = dds::create_serialized_writer(participant, ch.topic);
    }
  }
  if (writers.empty()) {
    std::fprintf(stderr, "roachlab bag play: none of the file's topics is to be played\n");
    return 1;
  }
  // Let subscribers discover the writers, so the first messages are not lost.
  app.sleep_for(std::chrono::milliseconds(o.settle_ms));

  std::uint64_t played = 0, undecodable = 0;
  const auto t_start = std::chrono::steady_clock::now();
  runtime::Progress progress("play " + o.file, static_cast<std::size_t>(scan.counts.messages),
                             stderr);
  do {
    const std::int64_t start = mono_now_ns();
    const bag::PlaybackClock clock(ps, scan.counts.first_log_time_ns, start);
    bag::read_mcap(o.file, [&](const bag::MessageView& m) {
      if (app.stop_requested())
        return false;
      auto w = writers.find(m.header.channel_id);
      if (w == writers.end()) {
        ++skipped_unknown;
        return true;
      }
      if (!clock.in_range(m.header.log_time_ns))
        return true;
      const std::int64_t due = clock.due_ns(m.header.log_time_ns);
      const std::int64_t wait = due - mono_now_ns();
      if (wait > 0 && !app.sleep_for(std::chrono::nanoseconds(wait)))
        return false;
      // Host-clock fields move to now, so consumers see live ages (--no-retime keeps them).
      const std::int64_t shift =
          o.no_retime ? 0 : wall_now_ns() - static_cast<std::int64_t>(m.header.log_time_ns);
      if (w->second->write(m.data, m.size, shift))
        ++played;
      else
        ++undecodable;
      progress.update(static_cast<std::size_t>(played + undecodable + skipped_unknown));
      return true;
    });
  } while (o.loop && !app.stop_requested());
  progress.finish();
  // The last samples must reach their readers before the writers go: reliable ones are waited
  // for, and every writer stays a moment longer (a best-effort sample still in flight when its
  // writer is deleted is lost).
  for (auto& [id, w] : writers)
    w->wait_for_acknowledgments(std::chrono::seconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::printf("played %llu messages on %zu topics in %.1f s",
              static_cast<unsigned long long>(played), writers.size(), took);
  if (undecodable > 0)
    std::printf(" (%llu did not decode as their topic's type)",
                static_cast<unsigned long long>(undecodable));
  std::printf("\n");
  return undecodable > 0 ? 1 : 0;
}

int info(const std::string& file) {
  const bag::McapScan s = bag::read_mcap(file);
  const double duration =
      s.counts.messages > 0
          ? static_cast<double>(s.counts.last_log_time_ns - s.counts.first_log_time_ns) * 1e-9
          : 0.0;
  std::printf("file:      %s\n", file.c_str());
  std::printf("size:      %llu bytes\n", static_cast<unsigned long long>(s.file_bytes));
  std::printf("library:   %s\n", s.library.c_str());
  if (s.complete) {
    std::printf("state:     complete%s\n", s.has_summary ? " (summary and indexes)" : "");
  } else {
    std::printf("state:     incomplete: %s; %llu of %llu bytes readable\n",
                s.stopped_because.c_str(), static_cast<unsigned long long>(s.valid_bytes),
                static_cast<unsigned long long>(s.file_bytes));
  }
  std::printf("duration:  %.3f s\n", duration);
  std::printf("messages:  %llu in %llu chunks\n",
              static_cast<unsigned long long>(s.counts.messages),
              static_cast<unsigned long long>(s.counts.chunks));
  std::printf("topics:\n");
  for (const auto& [id, ch] : s.channels) {
    const auto n = s.counts.per_channel.count(id) ? s.counts.per_channel.at(id) : 0;
    const auto sc = s.schemas.find(ch.schema_id);
    // The topic's rate over its own span (a topic that ran for part of the file is not diluted).
    double span = 0;
    if (auto sp = s.counts.per_channel_span.find(id); sp != s.counts.per_channel_span.end())
      span = static_cast<double>(sp->second.second - sp->second.first) * 1e-9;
    std::printf("  %-28s %-22s %8llu msgs  %7.2f Hz\n", ch.topic.c_str(),
                sc == s.schemas.end() ? "-" : sc->second.name.c_str(),
                static_cast<unsigned long long>(n),
                span > 0 && n > 1 ? static_cast<double>(n - 1) / span : 0.0);
  }
  return s.complete ? 0 : 1;
}

}  // namespace

void add_bag_verb(CLI::App& app, runtime::ServiceApp& service, std::vector<Verb>& verbs) {
  auto* bag =
      app.add_subcommand("bag", "Record live topics into MCAP files, play them, inspect them");
  bag->require_subcommand(1);

  auto ro = std::make_shared<RecordOptions>();
  auto* rec =
      bag->add_subcommand("record", "Record topics (default: every roachlab topic) to MCAP");
  rec->add_option("--out", ro->out, "MCAP file to write")->required();
  rec->add_option("--topics", ro->topics, "Comma-separated topics (default: all)");
  rec->add_option("--duration", ro->duration_s, "Stop after this many seconds (0: at Ctrl-C)")
      ->check(roachlab::cli_checks::Range(0.0, 86400.0))
      ->capture_default_str();
  rec->add_option("--compression", ro->compression, "Chunk compression")
      ->check(CLI::IsMember({"zstd", "none"}))
      ->capture_default_str();
  rec->add_option("--chunk-kib", ro->chunk_kib, "Chunk size before compression [KiB]")
      ->check(roachlab::cli_checks::Range(1, 65536))
      ->capture_default_str();
  rec->add_option("--chunk-age-ms", ro->chunk_age_ms,
                  "Write a chunk at least this often: the most a killed recorder loses")
      ->check(roachlab::cli_checks::Range(50, 60000))
      ->capture_default_str();
  rec->add_flag("--overwrite", ro->overwrite, "Replace an existing file");
  rec->add_option("--queue-mib", ro->queue_mib, "Samples held for the disk before dropping [MiB]")
      ->check(roachlab::cli_checks::Range(1, 4096))
      ->capture_default_str();
  verbs.push_back({rec, [ro, &service] { return record(service, *ro); }});

  auto po = std::make_shared<PlayOptions>();
  auto* pl = bag->add_subcommand(
      "play",
      "Publish a recording with its original timing (motor commands and sim control only when "
      "named in --topics)");
  pl->add_option("file", po->file, "MCAP file")->required()->check(CLI::ExistingFile);
  pl->add_option("--rate", po->rate, "Playback speed (2: twice as fast)")
      ->check(roachlab::cli_checks::Range(0.01, 100.0))
      ->capture_default_str();
  pl->add_option("--start", po->start_s, "Skip the recording's first seconds")
      ->check(roachlab::cli_checks::Range(0.0, 1e6))
      ->capture_default_str();
  pl->add_flag("--loop", po->loop, "Play again from the start until stopped");
  pl->add_option("--topics", po->topics,
                 "Comma-separated topics to play (default: all but motor_command and sim/control)");
  pl->add_flag("--no-retime", po->no_retime,
               "Publish the recorded host-clock times as they are (default: moved to now)");
  pl->add_option("--settle-ms", po->settle_ms, "Wait this long for subscribers before playing")
      ->check(roachlab::cli_checks::Range(0, 60000))
      ->capture_default_str();
  verbs.push_back({pl, [po, &service] { return play(service, *po); }});

  auto file = std::make_shared<std::string>();
  auto* in =
      bag->add_subcommand("info", "Topics, counts, rates, duration and state of a recording");
  in->add_option("file", *file, "MCAP file")->required()->check(CLI::ExistingFile);
  verbs.push_back({in, [file] { return info(*file); }});
}

}  // namespace roachlab::cli
