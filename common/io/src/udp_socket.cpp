#include "roachlab/io/udp_socket.hpp"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace roachlab::io {
namespace {

in_addr parse_ipv4(const std::string& text) {
  in_addr a{};
  if (inet_pton(AF_INET, text.c_str(), &a) != 1) {
    throw IoError("not an IPv4 address: '" + text + "'");
  }
  return a;
}

std::string errno_text() {
  return std::strerror(errno);
}

}  // namespace

UdpSocket::UdpSocket(const std::string& bind_address, std::uint16_t port, bool reuse) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0)
    throw IoError("socket failed: " + errno_text());
  if (reuse) {
    const int one = 1;
    setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr = parse_ipv4(bind_address.empty() ? "0.0.0.0" : bind_address);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    const std::string why = errno_text();
    ::close(fd_);
    throw IoError("cannot bind UDP " + bind_address + ":" + std::to_string(port) + ": " + why);
  }
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0)
    ::close(fd_);
}

void UdpSocket::join_multicast(const std::string& group, const std::string& interface_address) {
  ip_mreq req{};
  req.imr_multiaddr = parse_ipv4(group);
  req.imr_interface = parse_ipv4(interface_address);
  if (setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &req, sizeof(req)) != 0) {
    throw IoError("cannot join multicast " + group + " on " + interface_address + ": " +
                  errno_text());
  }
}

void UdpSocket::set_multicast_interface(const std::string& interface_address, int ttl) {
  const in_addr a = parse_ipv4(interface_address);
  if (setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_IF, &a, sizeof(a)) != 0) {
    throw IoError("cannot send multicast via " + interface_address + ": " + errno_text());
  }
  const unsigned char t = static_cast<unsigned char>(ttl);
  setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &t, sizeof(t));
  const unsigned char loop = 1;
  setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof(loop));
}

void UdpSocket::send_to(const std::uint8_t* data, std::size_t size, const Endpoint& to) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(to.port);
  addr.sin_addr = parse_ipv4(to.address);
  const ssize_t n =
      ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr));
  if (n < 0 || static_cast<std::size_t>(n) != size) {
    throw IoError("sendto " + to.address + ":" + std::to_string(to.port) +
                  " failed: " + errno_text());
  }
}

std::size_t UdpSocket::receive(std::uint8_t* buffer, std::size_t capacity, Endpoint* from,
                               std::chrono::milliseconds timeout) {
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (r <= 0)
    return 0;
  sockaddr_in addr{};
  socklen_t len = sizeof(addr);
  const ssize_t n = ::recvfrom(fd_, buffer, capacity, 0, reinterpret_cast<sockaddr*>(&addr), &len);
  if (n < 0) {
    if (errno == EINTR || errno == EAGAIN)
      return 0;
    throw IoError("recvfrom failed: " + errno_text());
  }
  if (from != nullptr) {
    char text[INET_ADDRSTRLEN] = {0};
    inet_ntop(AF_INET, &addr.sin_addr, text, sizeof(text));
    from->address = text;
    from->port = ntohs(addr.sin_port);
  }
  return static_cast<std::size_t>(n);
}

std::uint16_t UdpSocket::local_port() const {
  sockaddr_in addr{};
  socklen_t len = sizeof(addr);
  getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  return ntohs(addr.sin_port);
}

}  // namespace roachlab::io
