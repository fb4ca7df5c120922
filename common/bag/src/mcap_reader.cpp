#include <zlib.h>
#include <zstd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "records.hpp"
#include "roachlab/bag/mcap.hpp"

namespace roachlab::bag {
namespace {

using detail::Decoder;
using detail::Op;

// The largest chunk the reader will inflate: a recorder's chunks are about 1 MiB; a corrupt size
// field must not make it allocate gigabytes.
constexpr std::uint64_t kMaxChunkBytes = 512ull << 20;

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

class Scanner {
 public:
  Scanner(McapScan& scan, const std::function<bool(const MessageView&)>& cb)
      : scan_(scan), cb_(cb) {}

  // Handles one record of the data section, or of a chunk's records. False: stop reading (the
  // reason is in scan_.stopped_because, or the callback said stop).
  bool record(std::uint8_t op, const std::uint8_t* p, std::size_t n, bool in_chunk) {
    Decoder d(p, n);
    switch (op) {
      case Op::kSchema: {
        Schema s;
        s.id = d.u16();
        s.name = d.str();
        s.encoding = d.str();
        s.data = d.str();
        if (!d.ok())
          return fail("a Schema record is malformed");
        if (s.id != 0)
          scan_.schemas[s.id] = std::move(s);
        return true;
      }
      case Op::kChannel: {
        Channel c;
        c.id = d.u16();
        c.schema_id = d.u16();
        c.topic = d.str();
        c.message_encoding = d.str();
        c.metadata = d.string_map();
        if (!d.ok())
          return fail("a Channel record is malformed");
        scan_.channels[c.id] = std::move(c);
        return true;
      }
      case Op::kMessage: {
        MessageView m;
        m.header.channel_id = d.u16();
        m.header.sequence = d.u32();
        m.header.log_time_ns = d.u64();
        m.header.publish_time_ns = d.u64();
        if (!d.ok())
          return fail("a Message record is malformed");
        auto ch = scan_.channels.find(m.header.channel_id);
        if (ch == scan_.channels.end())
          return fail("a message names channel " + std::to_string(m.header.channel_id) +
                      ", which no earlier record defines");
        m.channel = &ch->second;
        auto sc = scan_.schemas.find(ch->second.schema_id);
        m.schema = sc == scan_.schemas.end() ? nullptr : &sc->second;
        m.size = d.remaining();
        m.data = d.bytes(m.size);
        count(m.header);
        if (cb_ && !cb_(m)) {
          scan_.stopped_early = true;
          return false;
        }
        return true;
      }
      case Op::kChunk:
        if (in_chunk)
          return fail("a chunk inside a chunk");
        return chunk(d);
      case Op::kHeader:
      case Op::kFooter:
        return fail("a misplaced Header or Footer record");
      default:
        return true;  // indexes, attachments, metadata, unknown extensions: not needed here
    }
  }

  bool fail(std::string why) {
    scan_.stopped_because = std::move(why);
    return false;
  }

 private:
  void count(const MessageHeader& h) {
    auto& c = scan_.counts;
    if (c.messages == 0)
      c.first_log_time_ns = c.last_log_time_ns = h.log_time_ns;
    c.first_log_time_ns = std::min(c.first_log_time_ns, h.log_time_ns);
    c.last_log_time_ns = std::max(c.last_log_time_ns, h.log_time_ns);
    ++c.messages;
    ++c.per_channel[h.channel_id];
    auto span = c.per_channel_span.try_emplace(h.channel_id, h.log_time_ns, h.log_time_ns);
    span.first->second.first = std::min(span.first->second.first, h.log_time_ns);
    span.first->second.second = std::max(span.first->second.second, h.log_time_ns);
  }

  bool chunk(Decoder& d) {
    d.u64();  // message_start_time
    d.u64();  // message_end_time
    const std::uint64_t uncompressed_size = d.u64();
    const std::uint32_t crc = d.u32();
    const std::string compression = d.str();
    const std::uint64_t size = d.u64();
    const std::uint8_t* body = d.ok() && size <= d.remaining() ? d.bytes(size) : nullptr;
    if (body == nullptr)
      return fail("a Chunk record is malformed");
    if (uncompressed_size > kMaxChunkBytes)
      return fail("a chunk claims " + std::to_string(uncompressed_size) + " bytes");
    const std::uint8_t* records = body;
    if (compression == "zstd") {
      inflated_.resize(uncompressed_size);
      const std::size_t n = ZSTD_decompress(inflated_.data(), inflated_.size(), body, size);
      if (ZSTD_isError(n) || n != uncompressed_size)
        return fail("a zstd chunk does not decompress to its stated size");
      records = reinterpret_cast<const std::uint8_t*>(inflated_.data());
    } else if (compression.empty()) {
      if (size != uncompressed_size)
        return fail("an uncompressed chunk's sizes disagree");
    } else {
      return fail("chunk compression '" + compression + "' is not supported (zstd or none)");
    }
    if (crc != 0 && ::crc32(0, records, static_cast<uInt>(uncompressed_size)) != crc)
      return fail("a chunk's CRC does not match its records");
    // Copy out: record() may re-enter inflated_ only for nested chunks, which it refuses.
    std::size_t at = 0;
    while (at < uncompressed_size) {
      if (uncompressed_size - at < detail::kRecordPrefix)
        return fail("a chunk ends inside a record prefix");
      Decoder prefix(records + at, detail::kRecordPrefix);
      const std::uint8_t op = prefix.u8();
      const std::uint64_t len = prefix.u64();
      at += detail::kRecordPrefix;
      if (len > uncompressed_size - at)
        return fail("a record inside a chunk runs past the chunk's end");
      if (!record(op, records + at, static_cast<std::size_t>(len), true))
        return false;
      at += static_cast<std::size_t>(len);
    }
    ++scan_.counts.chunks;
    return true;
  }

  McapScan& scan_;
  const std::function<bool(const MessageView&)>& cb_;
  std::string inflated_;
};

}  // namespace

McapScan read_mcap(const std::string& path,
                   const std::function<bool(const MessageView&)>& on_message) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f)
    throw McapError("cannot open " + path + ": " + std::strerror(errno));
  McapScan scan;
  if (std::fseek(f.get(), 0, SEEK_END) != 0)
    throw McapError(path + ": cannot seek");
  scan.file_bytes = static_cast<std::uint64_t>(std::ftell(f.get()));
  std::rewind(f.get());

  char magic[8];
  if (std::fread(magic, 1, 8, f.get()) != 8 || std::string_view(magic, 8) != kMagic)
    throw McapError(path + " is not an MCAP file (no MCAP magic at its start)");
  std::uint64_t at = 8;
  std::string content;
  // Reads the next record's prefix and content; false at a cut (the file ends inside it).
  auto next = [&](std::uint8_t* op) {
    std::uint8_t prefix[detail::kRecordPrefix];
    if (scan.file_bytes - at < detail::kRecordPrefix ||
        std::fread(prefix, 1, sizeof prefix, f.get()) != sizeof prefix)
      return false;
    Decoder d(prefix, sizeof prefix);
    *op = d.u8();
    const std::uint64_t len = d.u64();
    if (len > scan.file_bytes - at - detail::kRecordPrefix)
      return false;
    content.resize(static_cast<std::size_t>(len));
    if (len > 0 && std::fread(content.data(), 1, content.size(), f.get()) != content.size())
      return false;
    return true;
  };
  auto bytes = [&] { return reinterpret_cast<const std::uint8_t*>(content.data()); };

  std::uint8_t op = 0;
  if (!next(&op) || op != Op::kHeader)
    throw McapError(path + " is not an MCAP file (no Header record after the magic)");
  {
    Decoder d(bytes(), content.size());
    scan.profile = d.str();
    scan.library = d.str();
  }
  at += detail::kRecordPrefix + content.size();
  scan.valid_bytes = at;

  Scanner scanner(scan, on_message);
  bool in_summary = false;
  while (true) {
    const std::uint64_t record_at = at;
    if (!next(&op)) {
      scanner.fail(at == scan.file_bytes
                       ? "the file ends without a footer (the recorder did not close it)"
                       : "the file ends inside a record at byte " + std::to_string(record_at) +
                             " (the recorder was stopped mid-write)");
      break;
    }
    at += detail::kRecordPrefix + content.size();
    if (op == Op::kFooter) {
      char tail[8];
      if (content.size() < 20 || std::fread(tail, 1, 8, f.get()) != 8 ||
          std::string_view(tail, 8) != kMagic) {
        scanner.fail("the footer is not followed by the MCAP magic");
        break;
      }
      Decoder d(bytes(), content.size());
      scan.has_summary = d.u64() != 0;
      at += 8;
      scan.complete = true;
      scan.valid_bytes = at;
      break;
    }
    if (op == Op::kDataEnd) {
      in_summary = true;  // what follows repeats schemas and channels: not read again
      scan.valid_bytes = at;
      continue;
    }
    if (!in_summary && !scanner.record(op, bytes(), content.size(), false))
      break;
    scan.valid_bytes = at;
  }
  return scan;
}

}  // namespace roachlab::bag
