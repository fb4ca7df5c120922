#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <cerrno>
#include <cstring>

#include "records.hpp"
#include "roachlab/bag/mcap.hpp"

namespace roachlab::bag {
namespace {

using detail::Encoder;
using detail::Op;

std::uint32_t crc32_of(const void* p, std::size_t n, std::uint32_t crc = 0) {
  return static_cast<std::uint32_t>(
      ::crc32(crc, static_cast<const Bytef*>(p), static_cast<uInt>(n)));
}

std::string schema_record(const Schema& s) {
  Encoder e;
  e.u16(s.id);
  e.str(s.name);
  e.str(s.encoding);
  e.bytes32(s.data);
  return detail::record(Op::kSchema, e.out());
}

std::string channel_record(const Channel& c) {
  Encoder e;
  e.u16(c.id);
  e.u16(c.schema_id);
  e.str(c.topic);
  e.str(c.message_encoding);
  e.string_map(c.metadata);
  return detail::record(Op::kChannel, e.out());
}

std::string summary_offset(Op group, std::uint64_t start, std::uint64_t length) {
  Encoder e;
  e.u8(group);
  e.u64(start);
  e.u64(length);
  return detail::record(Op::kSummaryOffset, e.out());
}

}  // namespace

McapWriter::McapWriter(const std::string& path, McapWriterSettings settings)
    : settings_(std::move(settings)), path_(path) {
  if (settings_.chunk_size == 0)
    throw McapError("MCAP writer: chunk_size must be positive");
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw McapError("cannot create " + path + ": " + std::strerror(errno));
  if (settings_.compression == Compression::kZstd) {
    zstd_ = ZSTD_createCCtx();
    if (zstd_ == nullptr) {
      ::close(fd_);
      throw McapError("MCAP writer: cannot create a zstd context");
    }
  }
  Encoder header;
  header.str(settings_.profile);
  header.str(settings_.library);
  std::string start(kMagic);
  start += detail::record(Op::kHeader, header.out());
  write_bytes(start);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (const McapError&) {
    // The file keeps every chunk written before; the summary is lost, as after a kill.
  }
  if (fd_ >= 0)
    ::close(fd_);
  ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_));
}

void McapWriter::write_bytes(const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0) {
      const int err = errno;
      // Cut a partial record off, so the file ends on a whole one.
      if (::ftruncate(fd_, static_cast<off_t>(offset_)) == 0)
        ::lseek(fd_, static_cast<off_t>(offset_), SEEK_SET);
      throw McapError("writing " + path_ + ": " + std::strerror(n < 0 ? err : ENOSPC));
    }
    done += static_cast<std::size_t>(n);
  }
  offset_ += bytes.size();
}

std::uint16_t McapWriter::add_schema(std::string name, std::string encoding, std::string data) {
  if (closed_)
    throw McapError("MCAP writer: add_schema after close");
  if (schemas_.size() >= 0xFFFF)
    throw McapError("MCAP writer: too many schemas");
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), std::move(name), std::move(encoding),
           std::move(data)};
  write_bytes(schema_record(s));
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, std::string topic,
                                      std::string message_encoding,
                                      std::map<std::string, std::string> metadata) {
  if (closed_)
    throw McapError("MCAP writer: add_channel after close");
  if (schema_id > schemas_.size())
    throw McapError("MCAP writer: channel " + topic + " names unknown schema " +
                    std::to_string(schema_id));
  if (channels_.size() >= 0xFFFF)
    throw McapError("MCAP writer: too many channels");
  // Channel ids start at 1, as schema ids must (0 is a valid channel id, but readers show it
  // oddly).
  Channel c{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, std::move(topic),
            std::move(message_encoding), std::move(metadata)};
  write_bytes(channel_record(c));
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

void McapWriter::write(const MessageHeader& h, const std::uint8_t* data, std::size_t size) {
  if (closed_)
    throw McapError("MCAP writer: write after close");
  if (h.channel_id == 0 || h.channel_id > channels_.size())
    throw McapError("MCAP writer: unknown channel " + std::to_string(h.channel_id));
  Encoder e;
  e.u8(Op::kMessage);
  e.u64(2 + 4 + 8 + 8 + size);
  e.u16(h.channel_id);
  e.u32(h.sequence);
  e.u64(h.log_time_ns);
  e.u64(h.publish_time_ns);
  chunk_index_[h.channel_id].emplace_back(h.log_time_ns, chunk_records_.size());
  chunk_records_ += e.out();
  chunk_records_.append(reinterpret_cast<const char*>(data), size);
  if (!chunk_has_messages_) {
    chunk_start_ns_ = chunk_end_ns_ = chunk_first_log_ns_ = h.log_time_ns;
    chunk_has_messages_ = true;
  }
  chunk_start_ns_ = std::min(chunk_start_ns_, h.log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, h.log_time_ns);
  if (counts_.messages == 0) {
    counts_.first_log_time_ns = counts_.last_log_time_ns = h.log_time_ns;
  }
  counts_.first_log_time_ns = std::min(counts_.first_log_time_ns, h.log_time_ns);
  counts_.last_log_time_ns = std::max(counts_.last_log_time_ns, h.log_time_ns);
  ++counts_.messages;
  ++counts_.per_channel[h.channel_id];
  if (chunk_records_.size() >= settings_.chunk_size)
    write_chunk();
}

void McapWriter::poll(std::int64_t now_ns) {
  if (chunk_has_messages_ &&
      now_ns - static_cast<std::int64_t>(chunk_first_log_ns_) >= settings_.chunk_max_age_ns)
    write_chunk();
}

void McapWriter::flush() {
  if (chunk_has_messages_)
    write_chunk();
}

void McapWriter::write_chunk() {
  const std::string& records = chunk_records_;
  std::string compressed;
  std::string compression;
  if (settings_.compression == Compression::kZstd) {
    compression = "zstd";
    compressed.resize(ZSTD_compressBound(records.size()));
    const std::size_t n =
        ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), compressed.data(), compressed.size(),
                          records.data(), records.size(), settings_.zstd_level);
    if (ZSTD_isError(n))
      throw McapError(std::string("MCAP writer: zstd: ") + ZSTD_getErrorName(n));
    compressed.resize(n);
  }
  const std::string& body = compression.empty() ? records : compressed;
  Encoder chunk;
  chunk.u64(chunk_start_ns_);
  chunk.u64(chunk_end_ns_);
  chunk.u64(records.size());
  chunk.u32(crc32_of(records.data(), records.size()));
  chunk.str(compression);
  chunk.u64(body.size());
  chunk.raw(body);
  std::string out = detail::record(Op::kChunk, chunk.out());
  const std::uint64_t chunk_start = offset_;
  const std::uint64_t chunk_length = out.size();

  // One Message Index record per channel in the chunk, right after it.
  Encoder offsets;
  const std::uint64_t index_start = chunk_start + chunk_length;
  for (const auto& [channel, entries] : chunk_index_) {
    Encoder mi;
    mi.u16(channel);
    mi.u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, at] : entries) {
      mi.u64(t);
      mi.u64(at);
    }
    offsets.u16(channel);
    offsets.u64(index_start + (out.size() - chunk_length));
    out += detail::record(Op::kMessageIndex, mi.out());
  }
  const std::uint64_t index_length = out.size() - chunk_length;

  Encoder ci;
  ci.u64(chunk_start_ns_);
  ci.u64(chunk_end_ns_);
  ci.u64(chunk_start);
  ci.u64(chunk_length);
  ci.str(offsets.out());  // Map<uint16, uint64>: uint32 byte length + entries
  ci.u64(index_length);
  ci.str(compression);
  ci.u64(body.size());
  ci.u64(records.size());

  write_bytes(out);  // the chunk and its indexes in one write: a kill leaves whole records
  chunk_indexes_.push_back(detail::record(Op::kChunkIndex, ci.out()));
  ++counts_.chunks;
  chunk_records_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

void McapWriter::close() {
  if (closed_)
    return;
  closed_ = true;
  flush();
  Encoder data_end;
  data_end.u32(0);  // data section CRC not computed (0 = not available)
  write_bytes(detail::record(Op::kDataEnd, data_end.out()));

  // Summary: each group of records with one opcode, then the offsets of the groups.
  const std::uint64_t summary_start = offset_;
  std::string summary;
  std::string offsets;
  auto group = [&](Op op, const std::string& bytes) {
    if (bytes.empty())
      return;
    offsets += summary_offset(op, summary_start + summary.size(), bytes.size());
    summary += bytes;
  };
  std::string schemas, channels, chunk_indexes;
  for (const auto& s : schemas_)
    schemas += schema_record(s);
  for (const auto& c : channels_)
    channels += channel_record(c);
  for (const auto& ci : chunk_indexes_)
    chunk_indexes += ci;
  Encoder stats;
  stats.u64(counts_.messages);
  stats.u16(static_cast<std::uint16_t>(schemas_.size()));
  stats.u32(static_cast<std::uint32_t>(channels_.size()));
  stats.u32(0);  // attachments
  stats.u32(0);  // metadata
  stats.u32(static_cast<std::uint32_t>(counts_.chunks));
  stats.u64(counts_.first_log_time_ns);
  stats.u64(counts_.last_log_time_ns);
  Encoder per_channel;
  for (const auto& [id, n] : counts_.per_channel) {
    per_channel.u16(id);
    per_channel.u64(n);
  }
  stats.str(per_channel.out());
  group(Op::kSchema, schemas);
  group(Op::kChannel, channels);
  group(Op::kStatistics, detail::record(Op::kStatistics, stats.out()));
  group(Op::kChunkIndex, chunk_indexes);
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  std::string tail = summary + offsets;

  // Footer; its CRC covers the summary and offset sections and the footer up to the CRC field.
  Encoder footer;
  footer.u8(Op::kFooter);
  footer.u64(8 + 8 + 4);
  footer.u64(summary_start);
  footer.u64(summary_offset_start);
  std::uint32_t crc = crc32_of(tail.data(), tail.size());
  crc = crc32_of(footer.out().data(), footer.out().size(), crc);
  footer.u32(crc);
  tail += footer.out();
  tail += kMagic;
  write_bytes(tail);
  if (::fsync(fd_) != 0 && errno != EINVAL)
    throw McapError("fsync " + path_ + ": " + std::strerror(errno));
  ::close(fd_);
  fd_ = -1;
}

}  // namespace roachlab::bag
