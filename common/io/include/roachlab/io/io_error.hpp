// The one error type of roachlab_io: a device or socket that cannot be opened, configured,
// read or written (the message names the device and the reason).
#pragma once

#include <stdexcept>

namespace roachlab::io {

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace roachlab::io
