// Durable file writes for the data sets: whole writes, fsync of files and directories, atomic
// replacement by rename.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_set>

#include "dataset_format.hpp"

namespace roachlab::data::detail {

// ---- files ----------------------------------------------------------------------------------

std::string errno_text() {
  return std::strerror(errno);
}

std::vector<std::uint8_t> read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw DatasetError(Reason::kIo, path, "cannot open (" + errno_text() + ")");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size))
    throw DatasetError(Reason::kIo, path, "read failed");
  return bytes;
}

void write_all(int fd, const void* data, std::size_t n, std::uint64_t offset,
               const fs::path& path) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (n > 0) {
    const ssize_t w = ::pwrite(fd, p, n, static_cast<off_t>(offset));
    if (w < 0) {
      if (errno == EINTR)
        continue;
      throw DatasetError(Reason::kIo, path, "write failed (" + errno_text() + ")");
    }
    p += w;
    n -= static_cast<std::size_t>(w);
    offset += static_cast<std::uint64_t>(w);
  }
}

void sync_fd(int fd, const fs::path& path) {
  if (::fsync(fd) != 0)
    throw DatasetError(Reason::kIo, path, "fsync failed (" + errno_text() + ")");
}

void sync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

// Writes `text` to dir/name through a temporary file and rename (atomic replacement).
void write_atomic(const fs::path& dir, const std::string& name, const std::string& text,
                  bool sync) {
  const fs::path tmp = dir / (name + ".tmp");
  const fs::path dst = dir / name;
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw DatasetError(Reason::kIo, tmp, "cannot create (" + errno_text() + ")");
  try {
    write_all(fd, text.data(), text.size(), 0, tmp);
    if (sync)
      sync_fd(fd, tmp);
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());  // a partial file would only hold on to the space that ran out
    throw;
  }
  ::close(fd);
  if (::rename(tmp.c_str(), dst.c_str()) != 0)
    throw DatasetError(Reason::kIo, dst, "cannot replace (" + errno_text() + ")");
  if (sync)
    sync_dir(dir);
}

}  // namespace roachlab::data::detail
