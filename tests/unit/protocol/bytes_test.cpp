// Bounds-checked reader / writer used by every codec.
#include "roachlab/protocol/bytes.hpp"

#include <gtest/gtest.h>

#include "protocol_test_util.hpp"

namespace roachlab::protocol {
namespace {

using test::hex;

TEST(ProtocolReader, LittleAndBigEndian) {
  const auto b = hex("01 02 03 04 05 06 07 08 09 0A");
  Reader r(b);
  EXPECT_EQ(r.u16le("a"), 0x0201);
  EXPECT_EQ(r.u16be("b"), 0x0304);
  EXPECT_EQ(r.u32le("c"), 0x08070605U);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.remaining(), 2U);
  EXPECT_EQ(r.u32le("d"), 0U);  // only 2 bytes left
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Errc::truncated);
  EXPECT_EQ(r.error().offset, 8U);
  EXPECT_STREQ(r.error().context, "d");
  EXPECT_EQ(r.u8("e"), 0);  // sticky: nothing more is read
  EXPECT_EQ(r.offset(), 8U);
  EXPECT_EQ(r.error().to_string(), "truncated at byte 8 (d)");
}

TEST(ProtocolReader, Strings) {
  const auto b = hex("41 42 00 43 44 45 46");
  Reader r(b);
  EXPECT_EQ(r.cstring(10, "s"), "AB");
  EXPECT_EQ(r.offset(), 3U);
  EXPECT_EQ(r.cstring(10, "t"), "");
  EXPECT_EQ(r.error().code, Errc::unterminated_string);
  Reader r2(b);
  EXPECT_EQ(r2.cstring(1, "s"), "");
  EXPECT_EQ(r2.error().code, Errc::string_too_long);
  Reader r3(ByteSpan{});
  r3.cstring(5, "empty");
  EXPECT_EQ(r3.error().code, Errc::unterminated_string);
}

TEST(ProtocolReader, CountsAreBoundedByWhatRemains) {
  std::vector<std::uint8_t> b;
  test::put_i32(b, 3);
  b.resize(4 + 36);
  Reader ok(b);
  EXPECT_EQ(ok.count(12, "n"), 3U);
  EXPECT_TRUE(ok.ok());
  Reader too_many(b);
  EXPECT_EQ(too_many.count(13, "n"), 0U);
  EXPECT_EQ(too_many.error().code, Errc::count_too_large);
  EXPECT_EQ(too_many.error().offset, 0U);
  std::vector<std::uint8_t> huge;
  test::put_i32(huge, 0x7FFFFFFF);
  Reader h(huge);
  EXPECT_EQ(h.count(1, "n"), 0U);
  EXPECT_EQ(h.error().code, Errc::count_too_large);
  std::vector<std::uint8_t> neg;
  test::put_i32(neg, -1);
  Reader n(neg);
  EXPECT_EQ(n.count(1, "n"), 0U);
  EXPECT_EQ(n.error().code, Errc::bad_count);
}

TEST(ProtocolWriter, FieldsAndPatches) {
  std::vector<std::uint8_t> out;
  Writer w(out);
  w.u16le(0x0201);
  w.u16be(0x0304);
  w.i32le(-2);
  w.f32le(1.0F);
  w.cstring("hi");
  w.patch_u16le(0, 0xBEEF);
  w.patch_u32le(100, 1);  // out of range: ignored
  EXPECT_EQ(out, hex("EF BE 03 04 FE FF FF FF 00 00 80 3F 68 69 00"));
  Reader r(out);
  r.skip(8, "x");
  EXPECT_EQ(r.f32le("f"), 1.0F);
  EXPECT_FALSE(r.expect_end("end"));
  EXPECT_EQ(r.error().code, Errc::trailing_bytes);
}

TEST(ProtocolByteSpan, SubspanClamps) {
  const auto b = hex("01 02 03");
  const ByteSpan s(b);
  EXPECT_EQ(s.subspan(1).size(), 2U);
  EXPECT_EQ(s.subspan(5).size(), 0U);
  EXPECT_EQ(s.subspan(2, 100).size(), 1U);
  EXPECT_EQ(s.first(2).to_vector(), hex("01 02"));
  EXPECT_TRUE(ByteSpan(nullptr, 10).empty());
  EXPECT_STREQ(errc_name(Errc::section_size_mismatch), "section_size_mismatch");
}

}  // namespace
}  // namespace roachlab::protocol
