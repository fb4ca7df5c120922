// A bidirectional byte stream: what the radio link talks through (a SerialPort on the gateway,
// the master side of a PseudoTerminal on the simulator).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>

namespace roachlab::io {

class ByteStream {
 public:
  virtual ~ByteStream() = default;
  // Waits up to `timeout` for the first byte; returns the bytes read (0 on timeout).
  virtual std::size_t read_some(std::uint8_t* buffer, std::size_t capacity,
                                std::chrono::milliseconds timeout) = 0;
  virtual void write_all(const std::uint8_t* data, std::size_t size) = 0;
};

}  // namespace roachlab::io
