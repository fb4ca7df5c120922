// The wire format of every topic type is a recorded fact: a sample of each type filled from fixed
// seeds (every field set, by tests/support/gen_samples.py's generated code) serialises to the
// bytes whose length and FNV-1a hash wire_golden.txt records, and deserialises to a sample that
// prints field for field like the original. A change to roach.idl that changes the bytes on the
// wire (a field's type, order or bound, a new field) fails here: deployed hosts, other vendors
// and recorded data would no longer read the new bytes. If the change is intended, the failure
// prints the new table for wire_golden.txt; say in the commit why the wire format changes.
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "samples_fastdds.hpp"

namespace {

namespace ri = roachlab::interop;

constexpr std::uint64_t kSeeds[] = {1, 2, 3};

std::uint64_t fnv1a(const unsigned char* data, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= data[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

struct Wire {
  std::uint32_t length = 0;
  std::uint64_t hash = 0;
};

// "<Type> <seed>" -> length and hash of the serialised sample, for every topic type.
std::map<std::string, Wire> current_table() {
  std::map<std::string, Wire> table;
  ri::for_each_topic([&](const auto& topic, const char* type, auto fill, auto print) {
    using T = typename std::decay_t<decltype(topic)>::Type;
    typename roachlab::dds::PubSubTypeOf<T>::type pubsub;
    for (std::uint64_t seed : kSeeds) {
      T sample{};
      fill(&sample, seed);
      eprosima::fastrtps::rtps::SerializedPayload_t payload(pubsub.m_typeSize);
      EXPECT_TRUE(pubsub.serialize(&sample, &payload)) << type << " seed " << seed;
      T back{};
      EXPECT_TRUE(pubsub.deserialize(&payload, &back)) << type << " seed " << seed;
      ri::interop_buf a, b;
      print(&a, &sample);
      print(&b, &back);
      EXPECT_EQ(a.text, b.text) << type << " seed " << seed << " changed in a CDR round trip";
      table[std::string(type) + " " + std::to_string(seed)] = {payload.length,
                                                               fnv1a(payload.data, payload.length)};
    }
  });
  return table;
}

std::map<std::string, Wire> golden_table(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::map<std::string, Wire> table;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#')
      continue;
    std::istringstream fields(line);
    std::string type, hash;
    std::uint64_t seed = 0;
    Wire w;
    fields >> type >> seed >> w.length >> hash;
    EXPECT_FALSE(fields.fail()) << "bad line in " << path << ": " << line;
    w.hash = std::stoull(hash, nullptr, 16);
    table[type + " " + std::to_string(seed)] = w;
  }
  return table;
}

std::string format_table(const std::map<std::string, Wire>& table) {
  std::string out;
  for (const auto& [key, w] : table) {
    char line[128];
    std::snprintf(line, sizeof(line), "%s %u %016llx\n", key.c_str(), w.length,
                  static_cast<unsigned long long>(w.hash));
    out += line;
  }
  return out;
}

TEST(WireGolden, EveryTopicTypeSerialisesToTheRecordedBytes) {
  const auto now = current_table();
  const auto golden = golden_table(ROACHLAB_WIRE_GOLDEN_PATH);
  ASSERT_EQ(now.size(), static_cast<std::size_t>(ri::kTopicCount) * std::size(kSeeds));
  bool same = now.size() == golden.size();
  for (const auto& [key, w] : now) {
    const auto it = golden.find(key);
    if (it == golden.end()) {
      ADD_FAILURE() << key << ": not in wire_golden.txt (a new topic type?)";
      same = false;
    } else if (it->second.length != w.length || it->second.hash != w.hash) {
      ADD_FAILURE() << key << ": " << w.length << " bytes, hash " << std::hex << w.hash
                    << "; recorded " << std::dec << it->second.length << " bytes, hash " << std::hex
                    << it->second.hash;
      same = false;
    }
  }
  if (!same)
    ADD_FAILURE() << "the wire format changed. If intended, wire_golden.txt becomes:\n"
                  << format_table(now);
}

}  // namespace
