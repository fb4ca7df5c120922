#include "mocap_node.hpp"

#include <poll.h>
#include <unistd.h>

#include "roachlab/core/log.hpp"
#include "roachlab/core/time.hpp"

namespace roachlab::mocap_service {

namespace natnet = protocol::natnet;
using Clock = std::chrono::steady_clock;

MocapNode::MocapNode(runtime::ServiceApp& app, dds::Participant& participant, MocapSettings config)
    : app_(app),
      config_(std::move(config)),
      filter_(config_.server, config_.command_port),
      status_(participant, runtime::local_host_name(), static_cast<std::uint32_t>(getpid())),
      writer_(participant.create_writer(dds::topics::kRigidBodyPose)),
      command_(config_.interface_address, 0),
      converter_(config_.converter),
      version_(config_.version),
      malformed_(status_.counter("malformed_packets")),
      poses_published_(status_.counter("poses_published")),
      connects_(status_.counter("connect_attempts")),
      foreign_(status_.counter("foreign_datagrams")) {
  if (config_.multicast) {
    data_ = std::make_unique<io::UdpSocket>("0.0.0.0", config_.data_port, /*reuse=*/true);
    data_->join_multicast(config_.multicast_group, config_.interface_address == "0.0.0.0"
                                                       ? "127.0.0.1"
                                                       : config_.interface_address);
  }
}

void MocapNode::send(const std::vector<std::uint8_t>& message) {
  try {
    command_.send_to(message.data(), message.size(), {config_.server, config_.command_port});
  } catch (const io::IoError& e) {
    status_.set_error(e.what());
  }
}

void MocapNode::drop_foreign(const io::Endpoint& from) {
  ++foreign_;
  const auto now = Clock::now();
  if (now - last_foreign_log_ > std::chrono::seconds(10)) {
    log::warn("dropped a datagram from ", from.address, ":", from.port, ", not the mocap server ",
              filter_.server(), ":", config_.command_port, " (", foreign_.load(),
              " so far; status counter foreign_datagrams)");
    last_foreign_log_ = now;
  }
}

void MocapNode::handle(const std::uint8_t* data, std::size_t size) {
  const std::int64_t received = wall_now_ns();
  auto msg = natnet::split_message(protocol::ByteSpan(data, size));
  if (!msg.ok()) {
    ++malformed_;
    status_.set_error("malformed NatNet packet: " + msg.error().to_string());
    return;
  }
  switch (static_cast<natnet::MessageId>(msg->id)) {
    case natnet::MessageId::server_info: {
      auto info = natnet::decode_server_info(msg->payload);
      if (!info.ok()) {
        ++malformed_;
        return;
      }
      if (!config_.version)
        version_ = info->natnet_version;
      converter_.set_clock_frequency(static_cast<double>(info->clock_frequency));
      log::info("NatNet server ", info->app_name, " ", int(info->app_version.major), ".",
                int(info->app_version.minor), ", stream ", int(version_->major), ".",
                int(version_->minor), ", clock ", info->clock_frequency, " Hz");
      status_.set("natnet_version_x100",
                  static_cast<std::uint64_t>(version_->major * 100 + version_->minor));
      send(natnet::encode_empty(natnet::MessageId::request_modeldef));
      break;
    }
    case natnet::MessageId::modeldef: {
      if (!version_)
        return;
      auto model = natnet::decode_modeldef(msg->payload, *version_);
      if (!model.ok()) {
        ++malformed_;
        return;
      }
      converter_.set_model(model.value());
      for (const auto* b : model->rigid_bodies())
        log::info("rigid body ", b->id, " '", b->name, "'");
      break;
    }
    case natnet::MessageId::frame_of_data: {
      if (!version_)
        return;  // cannot parse before we know the stream version
      auto frame = natnet::decode_frame_of_data(msg->payload, *version_);
      if (!frame.ok()) {
        ++malformed_;
        status_.set_error("bad FRAMEOFDATA: " + frame.error().to_string());
        return;
      }
      last_frame_ = Clock::now();
      for (const auto& pose : converter_.convert(frame.value(), received)) {
        writer_->write(pose);
        ++poses_published_;
      }
      break;
    }
    default:
      break;
  }
}

void MocapNode::publish_counters() {
  const auto& c = converter_.counters();
  status_.set("frames", c.frames);
  status_.set("dropped_frames", c.dropped_frames);
  status_.set("out_of_order_frames", c.out_of_order);
  status_.set("invalid_bodies", c.invalid_bodies);
  status_.publish();
}

void MocapNode::run() {
  status_.set_state(roach::SERVICE_STARTING);
  auto last_connect = Clock::now() - std::chrono::hours(1);
  auto last_keepalive = Clock::now();
  auto last_status = Clock::now();
  std::uint8_t buf[65536];
  while (!app_.stop_requested()) {
    const auto now = Clock::now();
    const bool streaming = last_frame_ != Clock::time_point{} &&
                           now - last_frame_ < config_.silence_timeout && version_.has_value();
    if (!streaming && now - last_connect > config_.silence_timeout) {
      ++connects_;
      natnet::ConnectRequest req;
      auto message = natnet::encode_connect(req);  // the whole message, header included
      if (message.ok())
        send(message.value());
      last_connect = now;
      if (last_frame_ != Clock::time_point{}) {
        status_.set_state(roach::SERVICE_DEGRADED,
                          "no mocap frames: reconnecting to " + config_.server);
      }
    }
    if (streaming)
      status_.set_state(roach::SERVICE_RUNNING);
    if (!config_.multicast && now - last_keepalive > config_.keepalive) {
      send(natnet::encode_empty(natnet::MessageId::keepalive));
      last_keepalive = now;
    }
    pollfd fds[2] = {{command_.fd(), POLLIN, 0}, {data_ ? data_->fd() : -1, POLLIN, 0}};
    if (::poll(fds, data_ ? 2 : 1, 100) > 0) {
      for (int i = 0; i < 2; ++i) {
        if ((fds[i].revents & POLLIN) == 0)
          continue;
        io::UdpSocket& s = i == 0 ? command_ : *data_;
        io::Endpoint from;
        const std::size_t n = s.receive(buf, sizeof(buf), &from, std::chrono::milliseconds(0));
        if (n == 0)
          continue;
        if (filter_.accept(from.address, from.port,
                           i == 0 ? mocap::Channel::kCommand : mocap::Channel::kData))
          handle(buf, n);
        else
          drop_foreign(from);
      }
    }
    if (Clock::now() - last_status > std::chrono::seconds(1)) {
      publish_counters();
      last_status = Clock::now();
    }
  }
  send(natnet::encode_empty(natnet::MessageId::disconnect));
  status_.set_state(roach::SERVICE_STOPPING);
  publish_counters();
}

}  // namespace roachlab::mocap_service
