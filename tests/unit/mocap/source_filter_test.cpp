// Which datagrams the mocap service reads: its server's only.
#include "roachlab/mocap/source_filter.hpp"

#include <gtest/gtest.h>

namespace rm = roachlab::mocap;

TEST(MocapSourceFilter, CommandSocketNeedsTheServersAddressAndPort) {
  const rm::SourceFilter f("192.168.1.10", 1510);
  EXPECT_TRUE(f.accept("192.168.1.10", 1510, rm::Channel::kCommand));
  EXPECT_FALSE(f.accept("192.168.1.10", 40000, rm::Channel::kCommand));
  EXPECT_FALSE(f.accept("192.168.1.11", 1510, rm::Channel::kCommand));
  EXPECT_FALSE(f.accept("10.0.0.1", 1510, rm::Channel::kCommand));
  EXPECT_FALSE(f.accept("", 1510, rm::Channel::kCommand));
  EXPECT_FALSE(f.accept("not-an-ip", 1510, rm::Channel::kCommand));
}

TEST(MocapSourceFilter, DataSocketNeedsTheServersAddressFromAnyPort) {
  const rm::SourceFilter f("127.0.0.1", 1510);
  EXPECT_TRUE(f.accept("127.0.0.1", 1511, rm::Channel::kData));
  EXPECT_TRUE(f.accept("127.0.0.1", 53211, rm::Channel::kData));
  EXPECT_FALSE(f.accept("127.0.0.2", 1511, rm::Channel::kData));
}

TEST(MocapSourceFilter, TheServerMustBeAnIpv4Address) {
  EXPECT_TRUE(rm::is_ipv4_address("10.1.2.3"));
  EXPECT_TRUE(rm::is_ipv4_address("255.255.255.255"));
  for (const char* bad :
       {"", "not-an-ip", "motive.lab", "1.2.3", "1.2.3.4.5", "256.1.1.1", "1.2.3.4 ", "::1"})
    EXPECT_FALSE(rm::is_ipv4_address(bad)) << bad;
  EXPECT_THROW(rm::SourceFilter("motive.lab", 1510), std::invalid_argument);
  try {
    rm::SourceFilter("not-an-ip", 1510);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not-an-ip"), std::string::npos);
  }
}
