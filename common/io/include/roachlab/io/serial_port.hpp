// A serial device (the XBee's USB adapter, or the simulator's pseudo-terminal) in raw 8N1 mode,
// no flow control. Reads wait with a timeout; a vanished device (USB unplugged, pty closed) is
// reported as an error so the caller can reconnect.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "roachlab/io/byte_stream.hpp"
#include "roachlab/io/io_error.hpp"

namespace roachlab::io {

// Baud rates the VelociRoACH radio link uses: 57600 (XBee default), 111111 (an XBee configured
// for 115200 through the robot's clock), 115200, 230400 (the lab's USB basestation).
bool is_supported_baud(int baud);

class SerialPort : public ByteStream {
 public:
  // Opens and configures the device; throws IoError naming the path and the reason.
  SerialPort(const std::string& path, int baud);
  ~SerialPort() override;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  // Reads what is available, waiting up to `timeout` for the first byte. Returns the number of
  // bytes read (0 on timeout). Throws IoError when the device is gone.
  std::size_t read_some(std::uint8_t* buffer, std::size_t capacity,
                        std::chrono::milliseconds timeout) override;
  // Writes every byte (waiting for the device as needed). Throws IoError when the device is gone.
  void write_all(const std::uint8_t* data, std::size_t size) override;
  // Discards anything received but not yet read.
  void flush_input();

  const std::string& path() const { return path_; }
  int baud() const { return baud_; }
  int fd() const { return fd_; }

 private:
  std::string path_;
  int baud_ = 0;
  int fd_ = -1;
};

}  // namespace roachlab::io
