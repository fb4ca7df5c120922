// Which datagrams the mocap service believes: only those of its Motive server.
//
// Anyone on the lab network can send UDP to the mocap service's sockets; a forged SERVERINFO
// (it resets the stream version and the clock) or FRAMEOFDATA (it moves the robot's pose) must not
// be taken from them. The command socket (replies, and unicast frames) accepts the server's
// address and command port only; the multicast data socket accepts the server's address with any
// source port (Motive sends multicast from a port of its own choosing). Everything else is
// counted by the service and dropped. A sender that forges the server's source address is out of
// reach of any UDP client; that is what DDS-level and network-level measures are for
// (docs/protocols.md, "NatNet").
#pragma once

#include <cstdint>
#include <string>

namespace roachlab::mocap {

enum class Channel {
  kCommand,  // the unicast command socket (SERVERINFO, MODELDEF, unicast frames)
  kData,     // the multicast data socket
};

// True for a dotted-quad IPv4 address ("192.168.1.10"; no host names, no leading zeros needed).
bool is_ipv4_address(const std::string& text);

class SourceFilter {
 public:
  // Throws std::invalid_argument unless `server` is a dotted IPv4 address (a host name would be
  // resolved to whatever DNS says at the time, so the lab configures the address itself).
  SourceFilter(const std::string& server, std::uint16_t command_port);

  bool accept(const std::string& address, std::uint16_t port, Channel channel) const;
  const std::string& server() const { return server_; }

 private:
  std::string server_;  // normalised dotted quad
  std::uint16_t command_port_;
};

}  // namespace roachlab::mocap
