// MCAP files (https://mcap.dev/spec): the container rosbag2 and Foxglove use for recorded pub/sub
// messages. roachlab writes its DDS topics into MCAP as the CDR bytes on the wire (channel
// message encoding "cdr") with the schema from idl/roach.idl (schema encoding "omgidl"), so the
// field's tools open a roachlab recording as it is.
//
//   bag::McapWriter w(path, {});                 // header written
//   auto s = w.add_schema("roach::RigidBodyPose", "omgidl", idl_text);
//   auto c = w.add_channel(s, "roach/rigid_body_pose", "cdr", {});
//   w.write({c, seq, log_ns, pub_ns}, bytes);    // buffered into the open chunk
//   w.close();                                   // last chunk, summary, footer
//
// Crash safety: messages go into chunks (zstd-compressed by default); a chunk, followed by its
// message indexes, is written with one write(2) once it holds chunk_size bytes or its first
// message is chunk_max_age old (poll() closes an idle one). A writer killed with -9 therefore
// leaves a file whose records are whole up to the last chunk it wrote, which McapReader (and any
// MCAP stream reader) reads; only the summary and footer are missing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace roachlab::bag {

// A file that cannot be created, written or read as MCAP; the message says which and why.
class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The 8 bytes at both ends of every MCAP file (major version 0).
inline constexpr std::string_view kMagic{"\x89MCAP0\r\n", 8};

struct Schema {
  std::uint16_t id = 0;  // 1.., unique in the file
  std::string name;      // e.g. "roach::MotorCommand"
  std::string encoding;  // e.g. "omgidl"
  std::string data;      // e.g. the IDL text
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  // e.g. "cdr"
  std::map<std::string, std::string> metadata;
};

// A message's record fields (its bytes travel beside it).
struct MessageHeader {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;      // when it was recorded
  std::uint64_t publish_time_ns = 0;  // when it was published (the writer's source timestamp)
};

enum class Compression { kNone, kZstd };

struct McapWriterSettings {
  Compression compression = Compression::kZstd;
  int zstd_level = 3;
  // A chunk is written once its records reach this many (uncompressed) bytes...
  std::size_t chunk_size = 1 << 20;
  // ... or, at poll(now), once its first message's log time is this long before now (poll takes
  // the clock of the log times): the most a killed recorder loses.
  std::int64_t chunk_max_age_ns = 1'000'000'000;
  std::string profile;  // the header's profile ("" = none of the well-known ones)
  std::string library = "roachlab";
};

// What a file holds, counted by the writer or found by the reader.
struct McapCounts {
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  std::uint64_t first_log_time_ns = 0;  // 0 when there are no messages
  std::uint64_t last_log_time_ns = 0;
  std::map<std::uint16_t, std::uint64_t> per_channel;  // channel id -> messages
  // channel id -> (first, last) log time of its messages (filled by the reader)
  std::map<std::uint16_t, std::pair<std::uint64_t, std::uint64_t>> per_channel_span;
};

class McapWriter {
 public:
  // Creates (or truncates) `path` and writes the magic and header. McapError on failure.
  McapWriter(const std::string& path, McapWriterSettings settings);
  ~McapWriter();  // close() if it was not called; never throws (a failure is lost, as with a kill)
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Ids are given in order from 1. The records go into the data section at once, so they precede
  // every chunk that uses them.
  std::uint16_t add_schema(std::string name, std::string encoding, std::string data);
  std::uint16_t add_channel(std::uint16_t schema_id, std::string topic,
                            std::string message_encoding,
                            std::map<std::string, std::string> metadata);

  // Adds a message to the open chunk; writes the chunk when it is full. McapError on an unknown
  // channel or a failed write (the file then holds every chunk written before).
  void write(const MessageHeader& header, const std::uint8_t* data, std::size_t size);
  // Writes the open chunk if its first message was logged chunk_max_age or more before `now_ns`
  // (same clock as the log times).
  void poll(std::int64_t now_ns);
  // Writes the open chunk now.
  void flush();
  // Last chunk, data end, summary (schemas, channels, statistics, chunk indexes, offsets), footer
  // and magic. Idempotent.
  void close();

  const McapCounts& counts() const { return counts_; }
  std::uint64_t bytes_written() const { return offset_; }

 private:
  void write_bytes(const std::string& bytes);
  void write_chunk();

  McapWriterSettings settings_;
  int fd_ = -1;
  std::string path_;
  std::uint64_t offset_ = 0;
  bool closed_ = false;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  McapCounts counts_;
  // the open chunk
  std::string chunk_records_;
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::uint64_t chunk_first_log_ns_ = 0;  // log time of the chunk's first message
  bool chunk_has_messages_ = false;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::vector<std::string> chunk_indexes_;  // encoded Chunk Index records for the summary
  void* zstd_ = nullptr;                    // ZSTD_CCtx*
};

// One message as the reader hands it out: its fields and a view of its bytes (valid during the
// callback only).
struct MessageView {
  MessageHeader header;
  const Channel* channel = nullptr;
  const Schema* schema = nullptr;  // nullptr when the channel has no schema
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

// What a read found.
struct McapScan {
  std::string profile, library;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  McapCounts counts;
  std::uint64_t file_bytes = 0;
  // Bytes from the start that hold whole, valid records (file_bytes when complete).
  std::uint64_t valid_bytes = 0;
  bool complete = false;     // data end, footer and trailing magic found
  bool has_summary = false;  // a summary section (statistics, chunk indexes) was written
  // Why reading stopped before the footer ("" when complete): a truncated record (a recorder
  // killed mid-write), a bad chunk CRC, an undecodable chunk, ...
  std::string stopped_because;
  bool stopped_early = false;  // the callback asked to stop
};

// Reads `path` from start to end, record by record, calling `on_message` (if set) for every
// message in file order, inside or outside chunks, until it returns false. A file cut short or
// corrupt at its tail is read up to its last whole, valid record: the scan says where and why it
// stopped. McapError only when the file cannot be opened or does not start as MCAP.
McapScan read_mcap(const std::string& path,
                   const std::function<bool(const MessageView&)>& on_message = {});

}  // namespace roachlab::bag
