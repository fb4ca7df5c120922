// NatNet codec against the real Motive captures in ../shared/data/natnet-captures (values from
// EXPECTED.md there), plus round trips, a hand-made 2.x frame and hostile inputs.
#include "roachlab/protocol/natnet.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>

#include "protocol_test_util.hpp"
#include "shared_data.hpp"

namespace roachlab::protocol::natnet {
namespace {

using test::Bytes;

constexpr Version kV30{3, 0, 0, 0};
constexpr Version kV41{4, 1, 0, 0};

Bytes capture(const std::string& name) {
  const auto raw = roachlab::test::read_shared_bytes("data/natnet-captures/" + name);
  return Bytes(raw.begin(), raw.end());
}

// Relative tolerance 1e-6 (EXPECTED.md).
void expect_rel(double actual, double expected) {
  EXPECT_NEAR(actual, expected, std::abs(expected) * 1e-6) << "expected " << expected;
}

Message message_of(const Bytes& packet, MessageId id) {
  const auto m = split_message(packet);
  EXPECT_TRUE(m.ok()) << m.error().to_string();
  if (!m.ok()) {
    return {};
  }
  EXPECT_EQ(m->id, static_cast<std::uint16_t>(id));
  return *m;
}

TEST(NatNetCapture, ServerInfo) {
  const Bytes packet = capture("serverinfo_packet_v3.bin");
  const Message m = message_of(packet, MessageId::server_info);
  const auto info = decode_server_info(m.payload);
  ASSERT_TRUE(info.ok()) << info.error().to_string();
  EXPECT_EQ(info->app_name, "Motive");
  EXPECT_EQ(info->app_version.major, 2);
  EXPECT_EQ(info->app_version.minor, 1);
  EXPECT_EQ(info->natnet_version.major, 3);
  EXPECT_EQ(info->natnet_version.minor, 0);
  EXPECT_TRUE(info->has_connection_info);
  EXPECT_EQ(info->clock_frequency, 3312787U);
  EXPECT_EQ(info->data_port, 1511);
  EXPECT_TRUE(info->multicast);
  EXPECT_EQ(info->multicast_address, (std::array<std::uint8_t, 4>{{239, 255, 42, 99}}));
  // Re-encoding gives a packet that decodes to the same values (the capture's name field has
  // stale bytes after the NUL, so the bytes themselves differ).
  const auto again = encode_server_info(*info);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->size(), packet.size());
  const auto back = decode_server_info(message_of(*again, MessageId::server_info).payload);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->clock_frequency, info->clock_frequency);
  EXPECT_EQ(back->app_name, "Motive");
}

TEST(NatNetCapture, ConnectAndDiscovery) {
  for (const auto& [file, id] : {std::pair{"connect_packet_v3.bin", MessageId::connect},
                                 std::pair{"discovery_packet_v3.bin", MessageId::discovery}}) {
    const Bytes packet = capture(file);
    const auto c = decode_connect(message_of(packet, id).payload);
    ASSERT_TRUE(c.ok()) << c.error().to_string();
    EXPECT_EQ(c->style, ConnectStyle::sender);
    EXPECT_EQ(c->client_name, "NatNetLib");
    EXPECT_EQ(c->app_version, (Version{3, 0, 0, 0}));
    EXPECT_EQ(c->natnet_version, (Version{3, 0, 0, 0}));
    const auto again = encode_connect(*c, id);
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(*again, packet) << file;
  }
}

TEST(NatNetCapture, Echo) {
  const Bytes req_packet = capture("echorequest_packet_v3.bin");
  const auto req = decode_echo_request(message_of(req_packet, MessageId::echo_request).payload);
  ASSERT_TRUE(req.ok());
  EXPECT_EQ(req->timestamp, 278554190U);
  EXPECT_EQ(encode_echo_request(*req), req_packet);

  const Bytes resp_packet = capture("echoresponse_packet_v3.bin");
  const auto resp = decode_echo_response(message_of(resp_packet, MessageId::echo_response).payload);
  ASSERT_TRUE(resp.ok());
  EXPECT_EQ(resp->request_timestamp, 278554190U);
  EXPECT_EQ(resp->received_timestamp, 1416498545924U);
  EXPECT_EQ(encode_echo_response(*resp), resp_packet);
}

TEST(NatNetCapture, RequestModelDefIsHeaderOnly) {
  const Bytes packet = capture("requestmodeldef_packet_v3.bin");
  const Message m = message_of(packet, MessageId::request_modeldef);
  EXPECT_TRUE(m.payload.empty());
  EXPECT_EQ(encode_empty(MessageId::request_modeldef), packet);
  EXPECT_STREQ(message_name(m.id), "REQUEST_MODELDEF");
}

TEST(NatNetCapture, ModelDef) {
  const Bytes packet = capture("modeldef_packet_v3.bin");
  const auto model = decode_modeldef(message_of(packet, MessageId::modeldef).payload, kV30);
  ASSERT_TRUE(model.ok()) << model.error().to_string();
  ASSERT_EQ(model->datasets.size(), 3U);

  const auto* rb = std::get_if<RigidBodyDescription>(&model->datasets[0]);
  ASSERT_NE(rb, nullptr);
  EXPECT_EQ(rb->name, "RaceQuad");
  EXPECT_EQ(rb->id, 2);
  EXPECT_EQ(rb->parent_id, -1);
  EXPECT_EQ(rb->offset.x, 0.0F);
  EXPECT_EQ(rb->offset.y, 0.0F);
  EXPECT_EQ(rb->offset.z, 0.0F);
  ASSERT_EQ(rb->markers.size(), 5U);
  expect_rel(rb->markers.front().offset.x, 0.16115899);
  expect_rel(rb->markers.front().offset.y, 0.0350516);
  expect_rel(rb->markers.front().offset.z, -0.0321813);
  expect_rel(rb->markers.back().offset.x, -0.0580382);
  expect_rel(rb->markers.back().offset.y, -0.0319419);
  expect_rel(rb->markers.back().offset.z, -0.136807);
  EXPECT_EQ(model->find_rigid_body(2), rb);
  EXPECT_EQ(model->find_rigid_body(3), nullptr);

  const auto sets = model->marker_sets();
  ASSERT_EQ(sets.size(), 2U);
  EXPECT_EQ(sets[0]->name, "RaceQuad");
  EXPECT_EQ(sets[0]->marker_names,
            (std::vector<std::string>{"Marker1", "Marker2", "Marker3", "Marker4", "Marker5"}));
  EXPECT_EQ(sets[1]->name, "all");
  ASSERT_EQ(sets[1]->marker_names.size(), 5U);
  EXPECT_EQ(sets[1]->marker_names[0], "RaceQuad_1");
  EXPECT_EQ(sets[1]->marker_names[4], "RaceQuad_5");

  const auto again = encode_modeldef(*model, kV30);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*again, packet);
}

TEST(NatNetCapture, MocapFrame) {
  const Bytes packet = capture("mocapframe_packet_v3.bin");
  ASSERT_EQ(packet.size(), 336U);
  const auto f = decode_frame_of_data(message_of(packet, MessageId::frame_of_data).payload, kV30);
  ASSERT_TRUE(f.ok()) << f.error().to_string();
  EXPECT_EQ(f->frame_number, 162734);
  EXPECT_TRUE(f->marker_sets.empty());
  // EXPECTED.md says "0 legacy markers", but the packet's legacy-marker count (payload offset 8)
  // is 5, and the five positions are those of labelled markers 0..4: the rigid body's markers
  // streamed again in the deprecated "other markers" list. The bytes win; see the report.
  ASSERT_EQ(f->unlabeled_markers.size(), 5U);
  EXPECT_EQ(test::get_i32(packet, 4 + 8), 5);

  ASSERT_EQ(f->rigid_bodies.size(), 1U);
  const RigidBodyData& rb = f->rigid_bodies[0];
  EXPECT_EQ(rb.id, 2);
  expect_rel(rb.position.x, 0.1744466);
  expect_rel(rb.position.y, 1.4471314);
  expect_rel(rb.position.z, -0.7343040);
  expect_rel(rb.orientation.x, -0.05459423);
  expect_rel(rb.orientation.y, 0.5099482);
  expect_rel(rb.orientation.z, 0.04370357);
  expect_rel(rb.orientation.w, -0.8573577);
  expect_rel(rb.mean_error, 0.0005152203);
  EXPECT_EQ(rb.params, 1);
  EXPECT_TRUE(rb.tracking_valid());
  EXPECT_TRUE(rb.marker_positions.empty());  // 3.0 sends no per-body marker list
  EXPECT_TRUE(f->skeletons.empty());

  ASSERT_EQ(f->labeled_markers.size(), 6U);
  const LabeledMarker& m0 = f->labeled_markers[0];
  EXPECT_EQ(m0.model_id(), 2);
  EXPECT_EQ(m0.marker_id(), 1);
  expect_rel(m0.position.x, 0.1272162);
  expect_rel(m0.position.y, 1.5050275);
  expect_rel(m0.position.z, -0.8858284);
  expect_rel(m0.size, 0.02143982);
  EXPECT_EQ(m0.params, 10);
  expect_rel(m0.residual, 0.0002074828);
  const LabeledMarker& m5 = f->labeled_markers[5];
  EXPECT_EQ(m5.model_id(), 0);
  EXPECT_EQ(m5.marker_id(), 50007);
  expect_rel(m5.position.x, 0.1708117);
  expect_rel(m5.position.y, 1.5076591);
  expect_rel(m5.position.z, -0.8402346);
  expect_rel(m5.size, 0.02015734);
  EXPECT_EQ(m5.params, 18);
  expect_rel(m5.residual, 0.0005593782);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(f->unlabeled_markers[i].x, f->labeled_markers[i].position.x);
  }

  EXPECT_TRUE(f->force_plates.empty());
  EXPECT_TRUE(f->devices.empty());
  EXPECT_EQ(f->timecode, 0U);
  EXPECT_EQ(f->timecode_subframe, 0U);
  EXPECT_NEAR(f->timestamp, 1356.1166666666666, 1e-9);
  EXPECT_EQ(f->camera_mid_exposure, 1416497730518U);
  EXPECT_EQ(f->camera_data_received, 1416497745808U);
  EXPECT_EQ(f->transmit_timestamp, 1416497748722U);
  EXPECT_EQ(f->params, 0);
  EXPECT_FALSE(f->recording());
  EXPECT_FALSE(f->tracked_models_changed());

  // System latency with the clock frequency from the SERVERINFO capture: 5.495 ms.
  const Bytes info_packet = capture("serverinfo_packet_v3.bin");
  const auto info = decode_server_info(message_of(info_packet, MessageId::server_info).payload);
  ASSERT_TRUE(info.ok());
  const auto latency = system_latency_seconds(*f, info->clock_frequency);
  ASSERT_TRUE(latency.has_value());
  EXPECT_NEAR(*latency * 1e3, 5.495, 0.0005);
  EXPECT_FALSE(system_latency_seconds(*f, 0).has_value());

  // The 3.0 encoder reproduces Motive's bytes exactly.
  const auto again = encode_frame_of_data(*f, kV30);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*again, packet);
}

TEST(NatNetCapture, OccludedFrame) {
  const Bytes packet = capture("mocapframe_packet_occluded_v3.bin");
  ASSERT_EQ(packet.size(), 365U);
  const auto f = decode_frame_of_data(message_of(packet, MessageId::frame_of_data).payload, kV30);
  ASSERT_TRUE(f.ok()) << f.error().to_string();
  EXPECT_EQ(f->frame_number, test::get_i32(packet, 4));
  ASSERT_EQ(f->marker_sets.size(), 2U);
  EXPECT_EQ(f->marker_sets[0].name, "FakeTree");
  EXPECT_EQ(f->marker_sets[0].markers.size(), 5U);
  EXPECT_EQ(f->marker_sets[1].name, "all");
  EXPECT_TRUE(f->unlabeled_markers.empty());
  ASSERT_EQ(f->rigid_bodies.size(), 1U);
  // As the packet gives them (rigid body at byte 0xA1: id, pos, quat, mean error at 0xC1,
  // params at 0xC5).
  EXPECT_EQ(f->rigid_bodies[0].id, test::get_i32(packet, 0xA1));
  EXPECT_EQ(f->rigid_bodies[0].mean_error, test::get_f32(packet, 0xC1));
  EXPECT_EQ(f->rigid_bodies[0].params, packet[0xC5] | (packet[0xC6] << 8));
  EXPECT_EQ(f->rigid_bodies[0].tracking_valid(), (packet[0xC5] & 1) != 0);
  EXPECT_EQ(f->labeled_markers.size(), 4U);
  const auto again = encode_frame_of_data(*f, kV30);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*again, packet);
}

// Every prefix of every capture is rejected by split_message; with the header's size patched
// to the prefix, the payload decoder rejects it. Nothing crashes (run under the sanitizers).
TEST(NatNetCapture, EveryTruncationIsAnError) {
  const char* files[] = {"connect_packet_v3.bin",
                         "discovery_packet_v3.bin",
                         "echorequest_packet_v3.bin",
                         "echoresponse_packet_v3.bin",
                         "mocapframe_packet_occluded_v3.bin",
                         "mocapframe_packet_v3.bin",
                         "modeldef_packet_v3.bin",
                         "requestmodeldef_packet_v3.bin",
                         "serverinfo_packet_v3.bin"};
  const Version versions[] = {{2, 0, 0, 0}, {2, 5, 0, 0}, {2, 9, 0, 0}, {3, 0, 0, 0},
                              {3, 1, 0, 0}, {4, 0, 0, 0}, {4, 1, 0, 0}};
  std::size_t checked = 0;
  for (const char* file : files) {
    const Bytes packet = capture(file);
    const std::uint16_t id = static_cast<std::uint16_t>(packet[0] | (packet[1] << 8));
    for (std::size_t len = 0; len < packet.size(); ++len) {
      Bytes cut(packet.begin(), packet.begin() + static_cast<long>(len));
      EXPECT_FALSE(split_message(cut).ok()) << file << " " << len;
      if (len < kHeaderSize) {
        continue;
      }
      test::Bytes patched = cut;
      patched[2] = static_cast<std::uint8_t>((len - 4) & 0xFF);
      patched[3] = static_cast<std::uint8_t>((len - 4) >> 8);
      const auto m = split_message(patched);
      ASSERT_TRUE(m.ok());
      bool failed = false;
      switch (static_cast<MessageId>(id)) {
        case MessageId::connect:
        case MessageId::discovery:
          failed = !decode_connect(m->payload).ok();
          break;
        case MessageId::server_info:
          failed = !decode_server_info(m->payload).ok();
          break;
        case MessageId::echo_request:
          failed = !decode_echo_request(m->payload).ok();
          break;
        case MessageId::echo_response:
          failed = !decode_echo_response(m->payload).ok();
          break;
        case MessageId::modeldef:
          failed = !decode_modeldef(m->payload, kV30).ok();
          break;
        case MessageId::frame_of_data:
          failed = !decode_frame_of_data(m->payload, kV30).ok();
          for (const Version v : versions) {  // other versions: must not crash
            (void)decode_frame_of_data(m->payload, v);
            (void)decode_modeldef(m->payload, v);
          }
          break;
        default:
          failed = true;
          break;
      }
      EXPECT_TRUE(failed) << file << " truncated to " << len;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1500U);
}

TEST(NatNetHostile, HugeCountsFailFast) {
  const Bytes packet = capture("mocapframe_packet_v3.bin");
  const auto t0 = std::chrono::steady_clock::now();
  for (const std::size_t at : {std::size_t{4 + 4}, std::size_t{4 + 8}, std::size_t{4 + 72}}) {
    Bytes p = packet;
    test::set_i32(p, at, 0x7FFFFFFF);
    const auto m = split_message(p);
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(decode_frame_of_data(m->payload, kV30).code(), Errc::count_too_large) << at;
    test::set_i32(p, at, static_cast<std::int32_t>(0x80000000U));  // 2^31 as int32: negative
    EXPECT_EQ(decode_frame_of_data(split_message(p)->payload, kV30).code(), Errc::bad_count);
  }
  Bytes model = capture("modeldef_packet_v3.bin");
  test::set_i32(model, 4, 0x7FFFFFFF);
  EXPECT_EQ(decode_modeldef(split_message(model)->payload, kV30).code(), Errc::count_too_large);
  const auto elapsed = std::chrono::steady_clock::now() - t0;
  EXPECT_LT(std::chrono::duration_cast<std::chrono::milliseconds>(elapsed).count(), 500);
}

TEST(NatNetHostile, WrongVersionAndHeaders) {
  const Bytes packet = capture("mocapframe_packet_v3.bin");
  const ByteSpan payload = split_message(packet)->payload;
  EXPECT_FALSE(decode_frame_of_data(payload, kV41).ok());
  EXPECT_FALSE(decode_frame_of_data(payload, Version{2, 9, 0, 0}).ok());
  EXPECT_EQ(decode_frame_of_data(payload, Version{1, 9, 0, 0}).code(), Errc::unsupported_version);
  EXPECT_EQ(decode_frame_of_data(payload, Version{4, 2, 0, 0}).code(), Errc::unsupported_version);
  EXPECT_EQ(encode_frame_of_data(FrameOfData{}, Version{5, 0, 0, 0}).code(),
            Errc::unsupported_version);
  Bytes longer = packet;
  longer.push_back(0);
  EXPECT_EQ(split_message(longer).code(), Errc::trailing_bytes);
  EXPECT_EQ(decode_header(test::hex("07")).code(), Errc::truncated);
  EXPECT_FALSE(is_known_message(99));
  EXPECT_TRUE(is_known_message(100));
  // A payload with its end-of-data tag removed is not a complete frame.
  Bytes no_tag(payload.begin(), payload.end() - 4);
  EXPECT_EQ(decode_frame_of_data(no_tag, kV30).code(), Errc::truncated);
  // A marker-set name with no NUL before the end.
  Bytes name_only;
  test::put_i32(name_only, 1);  // frame number
  test::put_i32(name_only, 1);  // one marker set
  name_only.insert(name_only.end(), {'a', 'b', 'c', 'd', 'e', 'f'});
  EXPECT_EQ(decode_frame_of_data(name_only, kV30).code(), Errc::unterminated_string);
}

// ---- hand-made 2.5 frame
// -------------------------------------------------------------------------- 2.5: rigid bodies
// carry marker lists with ids and sizes and a mean error but no params (2.6); skeletons (2.1) and
// labelled markers (2.3, no params, no residual) are present; no force plates (2.9); the suffix has
// a float software latency and a float timestamp (double from 2.7).
TEST(NatNetFrame, HandMadeVersion25) {
  using test::put_f32;
  using test::put_i32;
  Bytes p;
  put_i32(p, 42);  // frame number
  put_i32(p, 1);   // marker sets
  test::put_str(p, "ms");
  put_i32(p, 1);
  put_f32(p, 1.0F);
  put_f32(p, 2.0F);
  put_f32(p, 3.0F);
  put_i32(p, 1);  // legacy markers
  put_f32(p, 4.0F);
  put_f32(p, 5.0F);
  put_f32(p, 6.0F);
  put_i32(p, 1);  // rigid bodies
  auto rigid_body = [&](std::int32_t id, int markers) {
    put_i32(p, id);
    for (float v : {0.1F, 0.2F, 0.3F, 0.0F, 0.0F, 0.0F, 1.0F}) {
      put_f32(p, v);
    }
    put_i32(p, markers);
    for (int i = 0; i < markers; ++i) {
      put_f32(p, 10.0F + static_cast<float>(i));
      put_f32(p, 20.0F);
      put_f32(p, 30.0F);
    }
    for (int i = 0; i < markers; ++i) {
      put_i32(p, 100 + i);
    }
    for (int i = 0; i < markers; ++i) {
      put_f32(p, 0.014F);
    }
    put_f32(p, 0.001F);  // mean error
  };
  rigid_body(3, 2);
  put_i32(p, 1);  // skeletons
  put_i32(p, 9);
  put_i32(p, 1);
  rigid_body(11, 0);
  put_i32(p, 1);  // labelled markers
  put_i32(p, 0x00030005);
  put_f32(p, 7.0F);
  put_f32(p, 8.0F);
  put_f32(p, 9.0F);
  put_f32(p, 0.02F);
  put_f32(p, 0.004F);        // software latency
  put_i32(p, 7);             // timecode
  put_i32(p, 1);             // subframe
  put_f32(p, 12.5F);         // timestamp (float before 2.7)
  test::put_u16(p, 0x0001);  // params: recording
  put_i32(p, 0);             // end-of-data tag

  const Version v25{2, 5, 0, 0};
  const auto f = decode_frame_of_data(p, v25);
  ASSERT_TRUE(f.ok()) << f.error().to_string();
  EXPECT_EQ(f->frame_number, 42);
  ASSERT_EQ(f->marker_sets.size(), 1U);
  EXPECT_EQ(f->marker_sets[0].name, "ms");
  EXPECT_EQ(f->marker_sets[0].markers[0].z, 3.0F);
  ASSERT_EQ(f->unlabeled_markers.size(), 1U);
  EXPECT_EQ(f->unlabeled_markers[0].y, 5.0F);
  ASSERT_EQ(f->rigid_bodies.size(), 1U);
  const auto& rb = f->rigid_bodies[0];
  EXPECT_EQ(rb.id, 3);
  EXPECT_EQ(rb.orientation.w, 1.0F);
  ASSERT_EQ(rb.marker_positions.size(), 2U);
  EXPECT_EQ(rb.marker_positions[1].x, 11.0F);
  EXPECT_EQ(rb.marker_ids, (std::vector<std::int32_t>{100, 101}));
  EXPECT_EQ(rb.marker_sizes[1], 0.014F);
  EXPECT_EQ(rb.mean_error, 0.001F);
  EXPECT_TRUE(rb.tracking_valid());  // no params before 2.6: reported valid
  ASSERT_EQ(f->skeletons.size(), 1U);
  EXPECT_EQ(f->skeletons[0].id, 9);
  ASSERT_EQ(f->skeletons[0].rigid_bodies.size(), 1U);
  EXPECT_EQ(f->skeletons[0].rigid_bodies[0].id, 11);
  ASSERT_EQ(f->labeled_markers.size(), 1U);
  EXPECT_EQ(f->labeled_markers[0].model_id(), 3);
  EXPECT_EQ(f->labeled_markers[0].marker_id(), 5);
  EXPECT_EQ(f->labeled_markers[0].size, 0.02F);
  EXPECT_EQ(f->software_latency, 0.004F);
  EXPECT_EQ(f->timecode, 7U);
  EXPECT_EQ(f->timecode_subframe, 1U);
  EXPECT_EQ(f->timestamp, 12.5);
  EXPECT_TRUE(f->recording());
  EXPECT_EQ(f->camera_mid_exposure, 0U);

  // The encoder writes the same bytes for 2.5.
  const auto again = encode_frame_of_data(*f, v25);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(Bytes(again->begin() + 4, again->end()), p);
  // Read with the wrong version, the same bytes do not parse.
  EXPECT_FALSE(decode_frame_of_data(p, Version{2, 6, 0, 0}).ok());
  EXPECT_FALSE(decode_frame_of_data(p, kV30).ok());
}

// ---- encode / decode round trips
// --------------------------------------------------------------------

FrameOfData rich_frame() {
  FrameOfData f;
  f.frame_number = 123456;
  f.marker_sets.push_back({"roach", {{0.1F, 0.2F, 0.3F}, {0.4F, 0.5F, 0.6F}}});
  f.marker_sets.push_back({"all", {{1.0F, 2.0F, 3.0F}}});
  f.unlabeled_markers = {{-1.0F, -2.0F, -3.0F}};
  RigidBodyData rb;
  rb.id = 1;
  rb.position = {0.5F, 0.05F, -0.25F};
  rb.orientation = {0.0F, 0.7071068F, 0.0F, 0.7071068F};
  rb.mean_error = 0.0003F;
  rb.params = 0x01;
  f.rigid_bodies.push_back(rb);
  rb.id = 2;
  rb.params = 0x00;  // not tracked
  f.rigid_bodies.push_back(rb);
  SkeletonData sk;
  sk.id = 4;
  sk.rigid_bodies.push_back(rb);
  f.skeletons.push_back(sk);
  AssetData asset;
  asset.id = 8;
  asset.rigid_bodies.push_back(rb);
  LabeledMarker lm;
  lm.id = (2U << 16) | 3U;
  lm.position = {0.1F, 1.5F, -0.9F};
  lm.size = 0.021F;
  lm.params = 0x0A;
  lm.residual = 0.0002F;
  asset.markers.push_back(lm);
  f.assets.push_back(asset);
  f.labeled_markers = {lm, lm};
  f.labeled_markers[1].id = 50007;
  f.force_plates.push_back({5, {{1.0F, 2.0F}, {3.0F}}});
  f.devices.push_back({6, {{4.0F}}});
  f.software_latency = 0.0F;
  f.timecode = 0x12345678;
  f.timecode_subframe = 3;
  f.timestamp = 1356.1166666666666;
  f.camera_mid_exposure = 1416497730518ULL;
  f.camera_data_received = 1416497745808ULL;
  f.transmit_timestamp = 1416497748722ULL;
  f.precision_timestamp_seconds = 1700000000U;
  f.precision_timestamp_fraction = 0x80000000U;
  f.params = 0x02;
  return f;
}

void expect_same_frame(const FrameOfData& a, const FrameOfData& b, Version v) {
  EXPECT_EQ(a.frame_number, b.frame_number);
  ASSERT_EQ(a.marker_sets.size(), b.marker_sets.size());
  EXPECT_EQ(a.marker_sets[0].name, b.marker_sets[0].name);
  EXPECT_EQ(a.marker_sets[0].markers[1].y, b.marker_sets[0].markers[1].y);
  EXPECT_EQ(a.unlabeled_markers.size(), b.unlabeled_markers.size());
  ASSERT_EQ(a.rigid_bodies.size(), b.rigid_bodies.size());
  for (std::size_t i = 0; i < a.rigid_bodies.size(); ++i) {
    EXPECT_EQ(a.rigid_bodies[i].id, b.rigid_bodies[i].id);
    EXPECT_EQ(a.rigid_bodies[i].position.z, b.rigid_bodies[i].position.z);
    EXPECT_EQ(a.rigid_bodies[i].orientation.w, b.rigid_bodies[i].orientation.w);
    EXPECT_EQ(a.rigid_bodies[i].mean_error, b.rigid_bodies[i].mean_error);
    if (v.at_least(2, 6)) {
      EXPECT_EQ(a.rigid_bodies[i].tracking_valid(), b.rigid_bodies[i].tracking_valid());
    }
  }
  EXPECT_EQ(a.skeletons.size(), v.at_least(2, 1) ? b.skeletons.size() : 0U);
  EXPECT_EQ(a.assets.size(), v.at_least(4, 1) ? b.assets.size() : 0U);
  if (v.at_least(4, 1)) {
    EXPECT_EQ(a.assets[0].markers[0].residual, b.assets[0].markers[0].residual);
    EXPECT_EQ(a.assets[0].rigid_bodies[0].params, b.assets[0].rigid_bodies[0].params);
  }
  if (v.at_least(2, 3)) {
    ASSERT_EQ(a.labeled_markers.size(), b.labeled_markers.size());
    EXPECT_EQ(a.labeled_markers[1].marker_id(), 50007);
    EXPECT_EQ(a.labeled_markers[0].model_id(), 2);
    if (v.at_least(3, 0)) {
      EXPECT_EQ(a.labeled_markers[0].residual, b.labeled_markers[0].residual);
    }
  }
  EXPECT_EQ(a.force_plates.size(), v.at_least(2, 9) ? b.force_plates.size() : 0U);
  EXPECT_EQ(a.devices.size(), v.at_least(2, 11) ? b.devices.size() : 0U);
  if (v.at_least(2, 9)) {
    EXPECT_EQ(a.force_plates[0].channels, b.force_plates[0].channels);
  }
  EXPECT_EQ(a.timecode, b.timecode);
  EXPECT_EQ(a.timecode_subframe, b.timecode_subframe);
  if (v.at_least(2, 7)) {
    EXPECT_EQ(a.timestamp, b.timestamp);
  } else {
    EXPECT_EQ(a.timestamp, static_cast<double>(static_cast<float>(b.timestamp)));
  }
  if (v.at_least(3, 0)) {
    EXPECT_EQ(a.camera_mid_exposure, b.camera_mid_exposure);
    EXPECT_EQ(a.camera_data_received, b.camera_data_received);
    EXPECT_EQ(a.transmit_timestamp, b.transmit_timestamp);
  }
  if (v.at_least(4, 1)) {
    EXPECT_EQ(a.precision_timestamp_seconds, b.precision_timestamp_seconds);
    EXPECT_EQ(a.precision_timestamp_fraction, b.precision_timestamp_fraction);
  }
  EXPECT_EQ(a.params, b.params);
}

TEST(NatNetFrame, RoundTrip30And41) {
  const FrameOfData f = rich_frame();
  for (const Version v : {kV30, kV41}) {
    const auto packet = encode_frame_of_data(f, v);
    ASSERT_TRUE(packet.ok()) << packet.error().to_string();
    const auto m = split_message(*packet);
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(m->id, static_cast<std::uint16_t>(MessageId::frame_of_data));
    const auto back = decode_frame_of_data(m->payload, v);
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    expect_same_frame(*back, f, v);
    const auto latency = system_latency_seconds(*back, 3312787);
    ASSERT_TRUE(latency.has_value());
    EXPECT_NEAR(*latency * 1e3, 5.495, 0.0005);
    // A 3.0 reader cannot read 4.1 bytes and vice versa.
    const Version other = v == kV30 ? kV41 : kV30;
    EXPECT_FALSE(decode_frame_of_data(m->payload, other).ok());
  }
}

TEST(NatNetFrame, RoundTripEveryVersion) {
  const FrameOfData f = rich_frame();
  for (const Version v :
       {Version{2, 0, 0, 0}, Version{2, 1, 0, 0}, Version{2, 3, 0, 0}, Version{2, 6, 0, 0},
        Version{2, 7, 0, 0}, Version{2, 9, 0, 0}, Version{2, 10, 0, 0}, Version{2, 11, 0, 0},
        Version{3, 1, 0, 0}, Version{4, 0, 0, 0}}) {
    FrameOfData g = f;
    if (!v.at_least(3, 0)) {  // pre-3.0 rigid bodies carry their markers
      for (auto& rb : g.rigid_bodies) {
        rb.marker_positions = {{1.0F, 2.0F, 3.0F}};
        rb.marker_ids = {7};
        rb.marker_sizes = {0.01F};
      }
      for (auto& sk : g.skeletons) {
        for (auto& rb : sk.rigid_bodies) {
          rb.marker_positions.clear();
        }
      }
    }
    const auto packet = encode_frame_of_data(g, v);
    ASSERT_TRUE(packet.ok()) << packet.error().to_string();
    const auto back = decode_frame_of_data(split_message(*packet)->payload, v);
    ASSERT_TRUE(back.ok()) << int(v.major) << "." << int(v.minor) << " "
                           << back.error().to_string();
    expect_same_frame(*back, g, v);
    if (!v.at_least(3, 0)) {
      EXPECT_EQ(back->rigid_bodies[0].marker_ids, std::vector<std::int32_t>{7});
    }
    const auto again = encode_frame_of_data(*back, v);
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(*again, *packet);
  }
}

// 4.1 writes an int32 byte size after every section count. One rigid body: 4 id + 12 position
// + 16 quaternion + 4 error + 2 params = 38 bytes.
TEST(NatNetFrame, Version41SectionSizes) {
  FrameOfData f;
  f.frame_number = 1;
  RigidBodyData rb;
  rb.id = 5;
  f.rigid_bodies.push_back(rb);
  auto packet = encode_frame_of_data(f, kV41);
  ASSERT_TRUE(packet.ok());
  // payload: frame (4) | marker sets count, size (8) | legacy count, size (8) | rb count @20
  const std::size_t rb_count_at = kHeaderSize + 20;
  EXPECT_EQ(test::get_i32(*packet, kHeaderSize + 4), 0);  // marker set count
  EXPECT_EQ(test::get_i32(*packet, kHeaderSize + 8), 0);  // marker set byte size
  EXPECT_EQ(test::get_i32(*packet, rb_count_at), 1);
  EXPECT_EQ(test::get_i32(*packet, rb_count_at + 4), 38);
  EXPECT_EQ(test::get_i32(*packet, rb_count_at + 8), 5);  // the body's id follows
  // Suffix: timecode 4, subframe 4, timestamp 8, 3 x 8 ticks, 2 x 4 precision, params 2, tag 4.
  // Sections after rigid bodies: skeletons, assets, labelled markers, force plates, devices.
  EXPECT_EQ(packet->size(), kHeaderSize + 4 + 8 + 8 + 8 + 38 + 5 * 8 + 4 + 4 + 8 + 24 + 8 + 2 + 4);
  Bytes bad = *packet;
  test::set_i32(bad, rb_count_at + 4, 40);
  EXPECT_EQ(decode_frame_of_data(split_message(bad)->payload, kV41).code(),
            Errc::section_size_mismatch);
  // 37 bytes cannot hold one 38-byte rigid body: the count does not fit its section.
  test::set_i32(bad, rb_count_at + 4, 37);
  EXPECT_EQ(decode_frame_of_data(split_message(bad)->payload, kV41).code(), Errc::count_too_large);
  test::set_i32(bad, rb_count_at + 4, -1);
  EXPECT_FALSE(decode_frame_of_data(split_message(bad)->payload, kV41).ok());
  test::set_i32(bad, rb_count_at + 4, 0x7FFFFFFF);
  EXPECT_EQ(decode_frame_of_data(split_message(bad)->payload, kV41).code(), Errc::truncated);
}

// ---- MODELDEF round trips
// ---------------------------------------------------------------------------

ModelDef rich_model() {
  ModelDef m;
  RigidBodyDescription rb;
  rb.name = "roach";
  rb.id = 1;
  rb.parent_id = -1;
  rb.offset = {0.0F, 0.01F, 0.0F};
  rb.markers = {{{0.05F, 0.0F, 0.02F}, 0, "roach_1"}, {{-0.05F, 0.0F, 0.02F}, 3, "roach_2"}};
  m.datasets.emplace_back(rb);
  m.datasets.emplace_back(MarkerSetDescription{"roach", {"Marker1", "Marker2"}});
  SkeletonDescription sk;
  sk.name = "body";
  sk.id = 3;
  sk.rigid_bodies = {rb, rb};
  sk.rigid_bodies[1].id = 2;
  sk.rigid_bodies[1].parent_id = 1;
  m.datasets.emplace_back(sk);
  return m;
}

TEST(NatNetModelDef, RoundTrips) {
  for (const Version v : {Version{2, 0, 0, 0}, kV30, Version{4, 0, 0, 0}, kV41}) {
    const ModelDef m = rich_model();
    const auto packet = encode_modeldef(m, v);
    ASSERT_TRUE(packet.ok()) << packet.error().to_string();
    const auto back = decode_modeldef(split_message(*packet)->payload, v);
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    ASSERT_EQ(back->datasets.size(), 3U);
    const auto* rb = back->find_rigid_body(1);
    ASSERT_NE(rb, nullptr);
    EXPECT_EQ(rb->name, "roach");
    EXPECT_EQ(rb->offset.y, 0.01F);
    if (v.at_least(3, 0)) {
      ASSERT_EQ(rb->markers.size(), 2U);
      EXPECT_EQ(rb->markers[1].offset.x, -0.05F);
      EXPECT_EQ(rb->markers[1].active_label, 3);
      EXPECT_EQ(rb->markers[1].name, v.at_least(4, 0) ? "roach_2" : "");
    } else {
      EXPECT_TRUE(rb->markers.empty());
    }
    ASSERT_EQ(back->skeletons().size(), 1U);
    EXPECT_EQ(back->skeletons()[0]->rigid_bodies[1].parent_id, 1);
    EXPECT_EQ(back->marker_sets()[0]->marker_names[1], "Marker2");
    EXPECT_EQ(*encode_modeldef(*back, v), *packet);
  }
}

TEST(NatNetModelDef, OtherDatasetTypes) {
  // 4.1 datasets carry a byte size, so a camera (type 5) is skipped and kept verbatim.
  ModelDef m = rich_model();
  m.datasets.emplace_back(UnparsedDataset{5, {'c', 'a', 'm', 0, 1, 2, 3, 4}});
  const auto packet = encode_modeldef(m, kV41);
  ASSERT_TRUE(packet.ok());
  const auto back = decode_modeldef(split_message(*packet)->payload, kV41);
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  ASSERT_EQ(back->datasets.size(), 4U);
  const auto* cam = std::get_if<UnparsedDataset>(&back->datasets[3]);
  ASSERT_NE(cam, nullptr);
  EXPECT_EQ(cam->type, 5);
  EXPECT_EQ(cam->body.size(), 8U);
  EXPECT_EQ(encode_modeldef(m, kV30).code(), Errc::invalid_argument);

  // Before 4.1 such a dataset cannot be delimited: a clean error.
  Bytes p;
  test::put_i32(p, 1);
  test::put_i32(p, 3);  // force plate
  test::put_i32(p, 0);
  EXPECT_EQ(decode_modeldef(p, kV30).code(), Errc::unsupported_dataset);
  test::set_i32(p, 4, 99);
  EXPECT_EQ(decode_modeldef(p, kV30).code(), Errc::unknown_type);
  // 4.1 dataset whose byte size disagrees with its contents.
  Bytes q = *packet;
  // first dataset: count @4, type @8, size @12
  test::set_i32(q, kHeaderSize + 8, test::get_i32(q, kHeaderSize + 8) + 1);
  EXPECT_FALSE(decode_modeldef(split_message(q)->payload, kV41).ok());
}

// ---- handshake encoders
// -----------------------------------------------------------------------------

TEST(NatNetHandshake, PingConnect41) {
  ConnectRequest c;
  c.style = ConnectStyle::ping;
  c.client_name = "Ping";
  c.natnet_version = {4, 1, 0, 0};
  const auto packet = encode_connect(c);
  ASSERT_TRUE(packet.ok());
  ASSERT_EQ(packet->size(), kHeaderSize + kPingConnectPayloadSize);
  EXPECT_EQ(packet->at(2) | (packet->at(3) << 8), 271);
  EXPECT_EQ(Bytes(packet->begin() + 4, packet->begin() + 8), (Bytes{'P', 'i', 'n', 'g'}));
  EXPECT_EQ(Bytes(packet->begin() + 4 + 265, packet->begin() + 4 + 269), (Bytes{4, 1, 0, 0}));
  const auto back = decode_connect(split_message(*packet)->payload);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->style, ConnectStyle::ping);
  EXPECT_EQ(back->client_name, "Ping");
  EXPECT_EQ(back->natnet_version, (Version{4, 1, 0, 0}));
  c.client_name = std::string(256, 'x');
  EXPECT_EQ(encode_connect(c).code(), Errc::invalid_argument);
  // A name field with no NUL in its 256 bytes.
  Bytes unterminated(264, 'x');
  EXPECT_EQ(decode_connect(unterminated).code(), Errc::unterminated_string);
}

TEST(NatNetHandshake, ServerInfoVersions) {
  ServerInfo info;
  info.app_name = "roachlab-sim";
  info.app_version = {3, 1, 0, 0};
  info.natnet_version = {4, 1, 0, 0};
  info.clock_frequency = 10000000;
  info.data_port = 1511;
  info.multicast = false;
  const auto packet = encode_server_info(info);
  ASSERT_TRUE(packet.ok());
  EXPECT_EQ(packet->size(), kHeaderSize + kServerInfoPayloadSize);
  const auto back = decode_server_info(split_message(*packet)->payload);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->clock_frequency, 10000000U);
  EXPECT_FALSE(back->multicast);
  EXPECT_EQ(back->natnet_version, info.natnet_version);
  info.natnet_version = {2, 10, 0, 0};
  const auto old = encode_server_info(info);
  ASSERT_TRUE(old.ok());
  EXPECT_EQ(old->size(), kHeaderSize + kSenderPayloadSize);
  const auto old_back = decode_server_info(split_message(*old)->payload);
  ASSERT_TRUE(old_back.ok());
  EXPECT_FALSE(old_back->has_connection_info);
}

TEST(NatNetHandshake, StringsAndKeepalive) {
  const auto req = encode_string_message(MessageId::request, "Bitstream,4.1");
  ASSERT_TRUE(req.ok());
  const auto m = split_message(*req);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->id, 2);
  const auto s = decode_string_payload(m->payload);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(*s, "Bitstream,4.1");
  EXPECT_EQ(decode_string_payload(test::hex("41 42")).code(), Errc::unterminated_string);
  EXPECT_EQ(decode_string_payload(test::hex("41 00 42")).code(), Errc::trailing_bytes);
  EXPECT_EQ(encode_empty(MessageId::keepalive), test::hex("0A 00 00 00"));
  EXPECT_EQ(decode_echo_request(test::hex("01 02")).code(), Errc::bad_length);
  EXPECT_EQ(encode_message(MessageId::request, Bytes(70000, 0)).code(), Errc::payload_too_large);
}

}  // namespace
}  // namespace roachlab::protocol::natnet
