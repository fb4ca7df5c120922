#include "roachlab/io/pseudo_terminal.hpp"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "roachlab/io/serial_port.hpp"

namespace roachlab::io {

PseudoTerminal::PseudoTerminal(const std::string& link_path) {
  master_ = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master_ < 0)
    throw IoError(std::string("posix_openpt failed: ") + std::strerror(errno));
  if (grantpt(master_) != 0 || unlockpt(master_) != 0) {
    ::close(master_);
    throw IoError(std::string("cannot unlock pseudo-terminal: ") + std::strerror(errno));
  }
  char name[128] = {0};
  if (ptsname_r(master_, name, sizeof(name)) != 0) {
    ::close(master_);
    throw IoError("ptsname failed");
  }
  slave_path_ = name;
  // Raw mode on the slave's line discipline: no echo, no CR/LF translation, 8-bit clean.
  slave_keepalive_ = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (slave_keepalive_ < 0) {
    ::close(master_);
    throw IoError("cannot open " + slave_path_ + ": " + std::strerror(errno));
  }
  termios tio{};
  tcgetattr(slave_keepalive_, &tio);
  cfmakeraw(&tio);
  tcsetattr(slave_keepalive_, TCSANOW, &tio);
  fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
  if (!link_path.empty()) {
    std::error_code ec;
    const auto parent = std::filesystem::path(link_path).parent_path();
    if (!parent.empty() && !std::filesystem::exists(parent, ec))
      created_dir_ = parent.string();  // ours to remove again, once empty
    std::filesystem::create_directories(parent, ec);
    // Only a link (a stale one of an earlier run) is replaced; a file or directory at the path
    // is somebody's data, never removed.
    const auto st = std::filesystem::symlink_status(link_path, ec);
    if (std::filesystem::exists(st) && !std::filesystem::is_symlink(st)) {
      ::close(slave_keepalive_);
      ::close(master_);
      throw IoError("cannot create link " + link_path +
                    ": the path exists and is not a symbolic link (not replacing it)");
    }
    ec.clear();
    if (std::filesystem::is_symlink(st))
      std::filesystem::remove(link_path, ec);
    if (!ec)
      std::filesystem::create_symlink(slave_path_, link_path, ec);
    if (ec) {
      ::close(slave_keepalive_);
      ::close(master_);
      throw IoError("cannot create link " + link_path + " -> " + slave_path_ + ": " + ec.message());
    }
    link_path_ = link_path;
  }
}

PseudoTerminal::~PseudoTerminal() {
  if (!link_path_.empty()) {
    // Remove our link only: not whatever another process has put there since.
    std::error_code ec;
    if (std::filesystem::is_symlink(std::filesystem::symlink_status(link_path_, ec)) &&
        std::filesystem::read_symlink(link_path_, ec) == slave_path_)
      std::filesystem::remove(link_path_, ec);
    // The folder this terminal created for its link, if nothing else is in it now (remove() does
    // not delete a folder that is not empty).
    if (!created_dir_.empty())
      std::filesystem::remove(created_dir_, ec);
  }
  if (slave_keepalive_ >= 0)
    ::close(slave_keepalive_);
  if (master_ >= 0)
    ::close(master_);
}

std::size_t PseudoTerminal::read_some(std::uint8_t* buffer, std::size_t capacity,
                                      std::chrono::milliseconds timeout) {
  pollfd p{master_, POLLIN, 0};
  const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (r <= 0 || (p.revents & POLLIN) == 0)
    return 0;
  const ssize_t n = ::read(master_, buffer, capacity);
  return n > 0 ? static_cast<std::size_t>(n) : 0;
}

void PseudoTerminal::write_all(const std::uint8_t* data, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(master_, data + done, size - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      // The slave's buffer is full (no gateway reading it): the rest is lost, as bytes sent over
      // the air are lost when no host listens. Never block the simulator's loop.
      return;
    }
  }
}

}  // namespace roachlab::io
