// UDP for NatNet (mocap client and the simulator's Motive emulator): unicast on any local
// address, multicast join on a chosen interface, receive with a timeout.
#pragma once

#include <netinet/in.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

#include "roachlab/io/io_error.hpp"

namespace roachlab::io {

struct Endpoint {
  std::string address;  // dotted IPv4
  std::uint16_t port = 0;
};

class UdpSocket {
 public:
  // Binds to bind_address:port (port 0 = any free port). reuse lets several processes bind the
  // same multicast port, as NatNet clients on one host do.
  UdpSocket(const std::string& bind_address, std::uint16_t port, bool reuse = false);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  // Joins a multicast group on the interface with address `interface_address`.
  void join_multicast(const std::string& group, const std::string& interface_address);
  // Sends multicast through the interface with this address, hop limit 1 by default.
  void set_multicast_interface(const std::string& interface_address, int ttl = 1);

  void send_to(const std::uint8_t* data, std::size_t size, const Endpoint& to);
  // Receives one datagram (truncated to capacity) waiting up to `timeout`; 0 on timeout.
  std::size_t receive(std::uint8_t* buffer, std::size_t capacity, Endpoint* from,
                      std::chrono::milliseconds timeout);

  std::uint16_t local_port() const;
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
};

}  // namespace roachlab::io
