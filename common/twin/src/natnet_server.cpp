#include "roachlab/twin/natnet_server.hpp"

#include <algorithm>
#include <cmath>

namespace roachlab::twin {

namespace natnet = protocol::natnet;

NatnetServer::NatnetServer(NatnetServerSettings config)
    : config_(std::move(config)),
      command_(config_.address, config_.command_port),
      data_(config_.address, 0),
      rng_(config_.seed),
      origin_(Clock::now()) {
  if (config_.multicast)
    data_.set_multicast_interface(config_.address);
}

natnet::ModelDef NatnetServer::model() const {
  natnet::RigidBodyDescription body;
  body.name = config_.body_name;
  body.id = config_.body_id;
  body.parent_id = -1;
  // Four markers on the robot's shell (Y-up body frame, metres).
  for (const auto& p : {natnet::Vec3{0.04F, 0.012F, 0.0F}, natnet::Vec3{-0.04F, 0.012F, 0.015F},
                        natnet::Vec3{-0.04F, 0.012F, -0.015F}, natnet::Vec3{0.0F, 0.02F, 0.0F}}) {
    natnet::RigidBodyMarkerDescription m;
    m.offset = p;
    body.markers.push_back(m);
  }
  natnet::ModelDef model;
  model.datasets.emplace_back(body);
  return model;
}

void NatnetServer::send_to(const std::vector<std::uint8_t>& message, const io::Endpoint& to) {
  try {
    command_.send_to(message.data(), message.size(), to);
  } catch (const io::IoError&) {
    // A vanished client: it will be forgotten when its keep-alives stop.
  }
}

void NatnetServer::remember(const io::Endpoint& from, Clock::time_point now) {
  for (auto& c : clients_) {
    if (c.endpoint.address == from.address && c.endpoint.port == from.port) {
      c.last_heard = now;
      return;
    }
  }
  clients_.push_back({from, now});
}

void NatnetServer::poll(Clock::time_point now) {
  std::uint8_t buf[2048];
  io::Endpoint from;
  for (int i = 0; i < 16; ++i) {
    const std::size_t n = command_.receive(buf, sizeof(buf), &from, std::chrono::milliseconds(0));
    if (n == 0)
      break;
    auto msg = natnet::split_message(protocol::ByteSpan(buf, n));
    if (!msg.ok()) {
      ++stats_.bad_requests;
      continue;
    }
    ++stats_.requests;
    switch (static_cast<natnet::MessageId>(msg->id)) {
      case natnet::MessageId::connect: {
        remember(from, now);
        natnet::ServerInfo info;
        info.app_name = "Motive";
        info.app_version = natnet::Version{2, 2, 0, 0};
        info.natnet_version = config_.version;
        info.has_connection_info = true;
        info.clock_frequency = kClockFrequency;
        info.data_port = config_.data_port;
        info.multicast = config_.multicast;
        auto m = natnet::encode_server_info(info);  // the whole message, header included
        if (m.ok())
          send_to(m.value(), from);
        break;
      }
      case natnet::MessageId::request_modeldef: {
        auto m = natnet::encode_modeldef(model(), config_.version);
        if (m.ok())
          send_to(m.value(), from);
        break;
      }
      case natnet::MessageId::keepalive:
        remember(from, now);
        break;
      case natnet::MessageId::disconnect:
        clients_.erase(std::remove_if(clients_.begin(), clients_.end(),
                                      [&](const Client& c) {
                                        return c.endpoint.address == from.address &&
                                               c.endpoint.port == from.port;
                                      }),
                       clients_.end());
        break;
      case natnet::MessageId::echo_request: {
        auto req = natnet::decode_echo_request(msg->payload);
        if (req.ok()) {
          natnet::EchoResponse resp;
          resp.request_timestamp = req->timestamp;
          resp.received_timestamp = static_cast<std::uint64_t>(
              std::chrono::duration_cast<std::chrono::nanoseconds>(now - origin_).count() / 100);
          send_to(natnet::encode_echo_response(resp), from);
        }
        break;
      }
      default:
        send_to(natnet::encode_empty(natnet::MessageId::unrecognized_request), from);
        break;
    }
  }
  const auto cutoff = now - config_.client_timeout;
  clients_.erase(std::remove_if(clients_.begin(), clients_.end(),
                                [&](const Client& c) { return c.last_heard < cutoff; }),
                 clients_.end());
  stats_.clients = clients_.size();
}

void NatnetServer::maybe_send_frame(const sim::GroundTruth& truth, Clock::time_point now) {
  if (now < next_frame_)
    return;
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / config_.rate_hz));
  next_frame_ = (next_frame_ == Clock::time_point{} || now - next_frame_ > 10 * period)
                    ? now + period
                    : next_frame_ + period;
  if (!config_.multicast && clients_.empty())
    return;  // nobody to stream to

  std::normal_distribution<double> noise(0.0, config_.position_noise_m);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  natnet::FrameOfData frame;
  frame.frame_number = ++frame_number_;
  natnet::RigidBodyData body;
  body.id = config_.body_id;
  // World (Z-up) -> Motive's Y-up: (x, y, z) -> (x, z, -y), the quaternion's vector part alike
  // (the inverse of the mocap service's conversion).
  const double x = truth.position[0] + noise(rng_);
  const double y = truth.position[1] + noise(rng_);
  const double z = truth.position[2] + noise(rng_);
  body.position = {static_cast<float>(x), static_cast<float>(z), static_cast<float>(-y)};
  const auto& q = truth.quaternion;  // w, x, y, z
  body.orientation = {static_cast<float>(q[1]), static_cast<float>(q[3]), static_cast<float>(-q[2]),
                      static_cast<float>(q[0])};
  body.mean_error = static_cast<float>(std::abs(noise(rng_)) + 0.0002);
  body.params = 0x01;
  const bool corrupt = unit(rng_) < config_.corrupt_rate;
  if (unit(rng_) < config_.dropout_rate) {
    body.params = 0;
    body.position = {0.0F, 0.0F, 0.0F};
    body.orientation = {0.0F, 0.0F, 0.0F, 1.0F};
    if (!corrupt)
      ++stats_.frames_untracked;  // counted only where a client can see it
  }
  frame.rigid_bodies.push_back(body);
  const double t = std::chrono::duration<double>(now - origin_).count();
  frame.timestamp = t;
  const auto ticks = static_cast<std::uint64_t>(t * kClockFrequency);
  const auto latency_ticks = static_cast<std::uint64_t>(config_.latency_s * kClockFrequency);
  frame.camera_mid_exposure = ticks > latency_ticks ? ticks - latency_ticks : 0;
  frame.camera_data_received = frame.camera_mid_exposure + latency_ticks / 2;
  frame.transmit_timestamp = ticks;

  auto message = natnet::encode_frame_of_data(frame, config_.version);  // header included
  if (!message.ok())
    return;
  std::vector<std::uint8_t> bytes = std::move(message.value());
  if (corrupt) {
    // Cut short: the header's payload length no longer matches the datagram, which a NatNet
    // client must reject (it can never be mistaken for a valid frame).
    std::uniform_int_distribution<std::size_t> cut(1, bytes.size() - 5);
    bytes.resize(bytes.size() - cut(rng_));
    ++stats_.frames_corrupted;
  }
  ++stats_.frames_sent;
  if (config_.multicast) {
    try {
      data_.send_to(bytes.data(), bytes.size(), {config_.multicast_group, config_.data_port});
    } catch (const io::IoError&) {
    }
  } else {
    for (const auto& c : clients_)
      send_to(bytes, c.endpoint);  // unicast mode, as Motive
  }
}

}  // namespace roachlab::twin
