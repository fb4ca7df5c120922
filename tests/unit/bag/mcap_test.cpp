// roachlab_bag's MCAP writer and reader: a written file reads back record for record, in chunks of
// the configured size, compressed or not; a file cut at any byte reads up to its last whole chunk
// and says why it stopped; corruption inside a chunk is caught by its CRC; and the playback clock
// keeps the recorded spacing. (tests/system/bag_test.sh checks the same files with Foxglove's
// @mcap/core reader.)
#include "roachlab/bag/mcap.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "roachlab/bag/playback.hpp"

namespace {

namespace bag = roachlab::bag;

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("roachlab_mcap_" + std::to_string(getpid()) + "_" + name))
      .string();
}

std::vector<std::uint8_t> payload(std::uint32_t i) {
  // Varying sizes and contents, so chunk boundaries and offsets differ from message to message.
  std::vector<std::uint8_t> p(8 + i % 37);
  for (std::size_t k = 0; k < p.size(); ++k)
    p[k] = static_cast<std::uint8_t>(i * 31 + k);
  return p;
}

struct Written {
  std::uint16_t a = 0, b = 0;
  std::size_t messages = 0;
};

Written write_file(const std::string& path, bag::McapWriterSettings s, std::size_t n) {
  bag::McapWriter w(path, s);
  Written out;
  const auto schema = w.add_schema("roach::MotorCommand", "omgidl", "module roach {};");
  out.a = w.add_channel(schema, "roach/motor_command", "cdr", {{"qos_role", "control_command"}});
  out.b = w.add_channel(schema, "roach/other", "cdr", {});
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto p = payload(i);
    w.write({i % 3 == 0 ? out.b : out.a, i, 1000 + 10ull * i, 999 + 10ull * i}, p.data(), p.size());
  }
  w.close();
  out.messages = n;
  return out;
}

std::vector<std::pair<bag::MessageHeader, std::vector<std::uint8_t>>> read_all(
    const std::string& path, bag::McapScan* scan) {
  std::vector<std::pair<bag::MessageHeader, std::vector<std::uint8_t>>> out;
  *scan = bag::read_mcap(path, [&](const bag::MessageView& m) {
    out.emplace_back(m.header, std::vector<std::uint8_t>(m.data, m.data + m.size));
    return true;
  });
  return out;
}

TEST(Mcap, WrittenFileReadsBackRecordForRecord) {
  for (auto compression : {bag::Compression::kZstd, bag::Compression::kNone}) {
    const std::string path = temp_path("roundtrip.mcap");
    bag::McapWriterSettings s;
    s.compression = compression;
    s.chunk_size = 512;  // many chunks
    const Written w = write_file(path, s, 300);
    bag::McapScan scan;
    const auto got = read_all(path, &scan);
    EXPECT_TRUE(scan.complete) << scan.stopped_because;
    EXPECT_TRUE(scan.has_summary);
    EXPECT_EQ(scan.valid_bytes, scan.file_bytes);
    EXPECT_EQ(scan.library, "roachlab");
    ASSERT_EQ(got.size(), w.messages);
    for (std::uint32_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].first.sequence, i);
      EXPECT_EQ(got[i].first.channel_id, i % 3 == 0 ? w.b : w.a);
      EXPECT_EQ(got[i].first.log_time_ns, 1000 + 10ull * i);
      EXPECT_EQ(got[i].first.publish_time_ns, 999 + 10ull * i);
      EXPECT_EQ(got[i].second, payload(i));
    }
    EXPECT_GT(scan.counts.chunks, 10u);
    EXPECT_EQ(scan.counts.per_channel.at(w.b), 100u);
    EXPECT_EQ(scan.counts.per_channel.at(w.a), 200u);
    EXPECT_EQ(scan.counts.per_channel_span.at(w.b).first, 1000u);
    EXPECT_EQ(scan.counts.per_channel_span.at(w.b).second, 1000u + 10 * 297);
    EXPECT_EQ(scan.counts.first_log_time_ns, 1000u);
    EXPECT_EQ(scan.counts.last_log_time_ns, 1000u + 10 * 299);
    ASSERT_EQ(scan.channels.size(), 2u);
    EXPECT_EQ(scan.channels.at(w.a).topic, "roach/motor_command");
    EXPECT_EQ(scan.channels.at(w.a).metadata.at("qos_role"), "control_command");
    EXPECT_EQ(scan.schemas.at(1).name, "roach::MotorCommand");
    EXPECT_EQ(scan.schemas.at(1).data, "module roach {};");
    std::filesystem::remove(path);
  }
}

TEST(Mcap, ZstdChunksAreSmallerThanTheirRecords) {
  const std::string zpath = temp_path("z.mcap"), npath = temp_path("n.mcap");
  bag::McapWriterSettings s;
  write_file(zpath, s, 2000);
  s.compression = bag::Compression::kNone;
  write_file(npath, s, 2000);
  EXPECT_LT(std::filesystem::file_size(zpath) * 2, std::filesystem::file_size(npath));
  std::filesystem::remove(zpath);
  std::filesystem::remove(npath);
}

TEST(Mcap, AFileCutAtAnyByteReadsUpToItsLastWholeChunk) {
  const std::string path = temp_path("cut_src.mcap");
  bag::McapWriterSettings s;
  s.chunk_size = 256;
  write_file(path, s, 60);
  std::ifstream in(path, std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  bag::McapScan full;
  read_all(path, &full);
  const std::string cut = temp_path("cut.mcap");
  std::size_t previous = 0;
  for (std::size_t n = 40; n < all.size(); n += 7) {  // from just past the header
    {
      std::ofstream out(cut, std::ios::binary | std::ios::trunc);
      out.write(all.data(), static_cast<std::streamsize>(n));
    }
    bag::McapScan scan;
    const auto got = read_all(cut, &scan);
    EXPECT_FALSE(scan.complete) << "cut at " << n;
    EXPECT_FALSE(scan.stopped_because.empty());
    EXPECT_LE(scan.valid_bytes, n);
    // Messages arrive only whole and in order, and never fewer than at a shorter cut.
    EXPECT_GE(got.size(), previous) << "cut at " << n;
    previous = got.size();
    for (std::uint32_t i = 0; i < got.size(); ++i)
      ASSERT_EQ(got[i].second, payload(i)) << "cut at " << n;
  }
  EXPECT_EQ(previous, full.counts.messages);  // the last cut lies in the summary
  std::filesystem::remove(path);
  std::filesystem::remove(cut);
}

TEST(Mcap, ACorruptChunkStopsTheReadingAtThatChunk) {
  const std::string path = temp_path("corrupt.mcap");
  bag::McapWriterSettings s;
  s.compression = bag::Compression::kNone;  // flip a byte of a record, not of zstd's framing
  s.chunk_size = 400;
  write_file(path, s, 100);
  bag::McapScan clean;
  read_all(path, &clean);
  ASSERT_GT(clean.counts.chunks, 3u);
  // Flip one byte inside message 50's payload (inside a chunk's records).
  std::string all;
  {
    std::ifstream in(path, std::ios::binary);
    all.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  const auto p50 = payload(50);
  const std::size_t at = all.find(std::string(p50.begin(), p50.end()));
  ASSERT_NE(at, std::string::npos);
  all[at + 3] = static_cast<char>(all[at + 3] ^ 0x5a);
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(all.data(), static_cast<std::streamsize>(all.size()));
  }
  bag::McapScan scan;
  const auto got = read_all(path, &scan);
  EXPECT_FALSE(scan.complete);
  EXPECT_NE(scan.stopped_because.find("CRC"), std::string::npos) << scan.stopped_because;
  EXPECT_LE(got.size(), 50u);  // the chunks before the damaged one, no message after it
  EXPECT_GT(got.size(), 0u);
  std::filesystem::remove(path);
}

TEST(Mcap, NotAnMcapFileIsAClearError) {
  const std::string path = temp_path("not.mcap");
  {
    std::ofstream out(path);
    out << "steps.npy is not a recording\n";
  }
  try {
    bag::read_mcap(path);
    FAIL() << "no error";
  } catch (const bag::McapError& e) {
    EXPECT_NE(std::string(e.what()).find("not an MCAP file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(bag::read_mcap(temp_path("missing.mcap")), bag::McapError);
  std::filesystem::remove(path);
}

TEST(Mcap, PollWritesAChunkOnceItsFirstMessageIsOldEnough) {
  const std::string path = temp_path("poll.mcap");
  bag::McapWriterSettings s;
  s.chunk_max_age_ns = 500;
  bag::McapWriter w(path, s);
  const auto c = w.add_channel(w.add_schema("x", "omgidl", "x"), "t", "cdr", {});
  const std::uint8_t byte = 7;
  w.write({c, 0, 1000, 1000}, &byte, 1);
  w.poll(1400);
  EXPECT_EQ(w.counts().chunks, 0u);
  const auto before = w.bytes_written();
  w.poll(1500);  // 500 ns after the first message: written
  EXPECT_EQ(w.counts().chunks, 1u);
  EXPECT_GT(w.bytes_written(), before);
  // Readable now, before close: what a kill -9 at this point would leave.
  bag::McapScan scan;
  EXPECT_EQ(read_all(path, &scan).size(), 1u);
  EXPECT_FALSE(scan.complete);
  w.close();
  std::filesystem::remove(path);
}

TEST(Mcap, WriteErrorsAreMcapErrors) {
  EXPECT_THROW(bag::McapWriter("/nonexistent-dir/x.mcap", {}), bag::McapError);
  const std::string path = temp_path("bad.mcap");
  bag::McapWriter w(path, {});
  const std::uint8_t byte = 1;
  EXPECT_THROW(w.write({3, 0, 0, 0}, &byte, 1), bag::McapError);   // unknown channel
  EXPECT_THROW(w.add_channel(9, "t", "cdr", {}), bag::McapError);  // unknown schema
  w.close();
  EXPECT_THROW(w.write({1, 0, 0, 0}, &byte, 1), bag::McapError);  // after close
  std::filesystem::remove(path);
}

TEST(Playback, KeepsTheRecordedSpacingScaledByTheRate) {
  bag::PlaybackSettings s;
  s.rate = 2.0;
  s.start_offset_s = 1.0;
  const bag::PlaybackClock clock(s, 5'000'000'000, 100);
  EXPECT_FALSE(clock.in_range(5'500'000'000));
  EXPECT_TRUE(clock.in_range(6'000'000'000));
  EXPECT_EQ(clock.due_ns(6'000'000'000), 100);
  EXPECT_EQ(clock.due_ns(7'000'000'000), 100 + 500'000'000);
  s.rate = 0;
  EXPECT_THROW(bag::PlaybackClock(s, 0, 0), std::invalid_argument);
}

TEST(Playback, CommandsAreNeverPlayedUnlessNamed) {
  bag::PlaybackSettings s;
  const bag::PlaybackClock all(s, 0, 0);
  EXPECT_FALSE(all.plays("roach/motor_command"));
  EXPECT_FALSE(all.plays("roach/sim/control"));
  EXPECT_TRUE(all.plays("roach/rigid_body_pose"));
  s.topics = {"roach/motor_command"};
  const bag::PlaybackClock named(s, 0, 0);
  EXPECT_TRUE(named.plays("roach/motor_command"));
  EXPECT_FALSE(named.plays("roach/rigid_body_pose"));
}

}  // namespace
