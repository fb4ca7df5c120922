#include "roachlab/io/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace roachlab::io {

// Arbitrary rates (111111) need termios2; it lives in its own file because <asm/termbits.h>
// clashes with <termios.h>.
bool set_custom_baud(int fd, int baud);

namespace {
std::string errno_text() {
  return std::strerror(errno);
}

speed_t standard_speed(int baud) {
  switch (baud) {
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    default:
      return 0;
  }
}
}  // namespace

bool is_supported_baud(int baud) {
  return baud == 57600 || baud == 111111 || baud == 115200 || baud == 230400;
}

SerialPort::SerialPort(const std::string& path, int baud) : path_(path), baud_(baud) {
  if (!is_supported_baud(baud)) {
    throw IoError("unsupported baud rate " + std::to_string(baud) +
                  " (use 57600, 111111, 115200 or 230400)");
  }
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0)
    throw IoError("cannot open serial device " + path + ": " + errno_text());
  termios tio{};
  if (tcgetattr(fd_, &tio) != 0) {
    const std::string why = errno_text();
    ::close(fd_);
    throw IoError(path + " is not a serial device: " + why);
  }
  cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
  tio.c_cflag = (tio.c_cflag & ~CSIZE) | CS8;
  tio.c_iflag &= ~(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  const speed_t speed = standard_speed(baud);
  if (speed != 0) {
    cfsetispeed(&tio, speed);
    cfsetospeed(&tio, speed);
  }
  if (tcsetattr(fd_, TCSANOW, &tio) != 0) {
    const std::string why = errno_text();
    ::close(fd_);
    throw IoError("cannot configure " + path + ": " + why);
  }
  if (speed == 0 && !set_custom_baud(fd_, baud)) {
    const std::string why = errno_text();
    ::close(fd_);
    throw IoError("cannot set " + std::to_string(baud) + " baud on " + path + ": " + why);
  }
  tcflush(fd_, TCIOFLUSH);
}

SerialPort::~SerialPort() {
  if (fd_ >= 0)
    ::close(fd_);
}

std::size_t SerialPort::read_some(std::uint8_t* buffer, std::size_t capacity,
                                  std::chrono::milliseconds timeout) {
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (r < 0) {
    if (errno == EINTR)
      return 0;
    throw IoError("poll on " + path_ + " failed: " + errno_text());
  }
  if (r == 0)
    return 0;
  if ((p.revents & (POLLERR | POLLNVAL)) != 0)
    throw IoError(path_ + ": device error");
  const ssize_t n = ::read(fd_, buffer, capacity);
  if (n > 0)
    return static_cast<std::size_t>(n);
  if (n == 0 || (p.revents & POLLHUP) != 0)
    throw IoError(path_ + ": device closed");
  if (errno == EAGAIN || errno == EINTR)
    return 0;
  throw IoError("read from " + path_ + " failed: " + errno_text());
}

void SerialPort::write_all(const std::uint8_t* data, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd_, data + done, size - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{fd_, POLLOUT, 0};
      if (::poll(&p, 1, 100) < 0 && errno != EINTR) {
        throw IoError("poll on " + path_ + " failed: " + errno_text());
      }
      if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) {
        throw IoError(path_ + ": device closed");
      }
      continue;
    }
    throw IoError("write to " + path_ + " failed: " + errno_text());
  }
}

void SerialPort::flush_input() {
  tcflush(fd_, TCIFLUSH);
}

}  // namespace roachlab::io
