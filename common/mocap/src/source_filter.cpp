#include "roachlab/mocap/source_filter.hpp"

#include <arpa/inet.h>

#include <stdexcept>

namespace roachlab::mocap {

namespace {

// The dotted quad of a parsed address (inet_pton accepts exactly four decimal parts).
bool normalise(const std::string& text, std::string* out) {
  in_addr a{};
  if (::inet_pton(AF_INET, text.c_str(), &a) != 1)
    return false;
  if (out != nullptr) {
    char buf[INET_ADDRSTRLEN] = {};
    ::inet_ntop(AF_INET, &a, buf, sizeof(buf));
    *out = buf;
  }
  return true;
}

}  // namespace

bool is_ipv4_address(const std::string& text) {
  return normalise(text, nullptr);
}

SourceFilter::SourceFilter(const std::string& server, std::uint16_t command_port)
    : command_port_(command_port) {
  if (!normalise(server, &server_))
    throw std::invalid_argument("mocap server '" + server +
                                "' is not an IPv4 address (give Motive's address, e.g. "
                                "192.168.1.10)");
}

bool SourceFilter::accept(const std::string& address, std::uint16_t port, Channel channel) const {
  std::string a;
  if (!normalise(address, &a) || a != server_)
    return false;
  return channel == Channel::kData || port == command_port_;
}

}  // namespace roachlab::mocap
