// A pseudo-terminal pair: the simulator holds the master side and behaves like the XBee module;
// the radio gateway opens the slave side exactly as it opens /dev/ttyUSB0. A stable symlink
// (e.g. /tmp/roachlab/radio0) can point at the slave so scripts need not know /dev/pts/N.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

#include "roachlab/io/byte_stream.hpp"

namespace roachlab::io {

class PseudoTerminal : public ByteStream {
 public:
  // Creates the pair (raw mode) and, if link_path is not empty, a symlink to the slave. An
  // existing symlink at link_path is replaced; any other file there is left alone and IoError
  // thrown. The destructor removes the link only if it still points at this terminal.
  explicit PseudoTerminal(const std::string& link_path = "");
  ~PseudoTerminal() override;
  PseudoTerminal(const PseudoTerminal&) = delete;
  PseudoTerminal& operator=(const PseudoTerminal&) = delete;

  const std::string& slave_path() const { return slave_path_; }
  const std::string& link_path() const { return link_path_; }

  // Reads from the master side (what the gateway wrote), waiting up to `timeout`. Returns 0 on
  // timeout and also while no process has the slave open.
  std::size_t read_some(std::uint8_t* buffer, std::size_t capacity,
                        std::chrono::milliseconds timeout) override;
  // Writes to the master side (what the gateway will read). Bytes written while nobody has the
  // slave open are discarded, as a radio's bytes are lost when no host listens.
  void write_all(const std::uint8_t* data, std::size_t size) override;

 private:
  int master_ = -1;
  int slave_keepalive_ = -1;  // keeps the pty from hanging up between gateway connections
  std::string slave_path_;
  std::string link_path_;
  std::string created_dir_;  // the link's folder when this terminal created it
};

}  // namespace roachlab::io
