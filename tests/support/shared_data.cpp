#include "shared_data.hpp"

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace roachlab::test {

std::filesystem::path shared_root() {
  if (const char* env = std::getenv("ROACHLAB_SHARED_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return ROACHLAB_SHARED_DIR_DEFAULT;
}

std::filesystem::path shared_path(const std::string& relative) {
  const auto path = shared_root() / relative;
  if (!std::filesystem::exists(path)) {
    throw std::runtime_error("reference data missing: " + path.string() +
                             " (the tests need ../shared beside the project root, or "
                             "ROACHLAB_SHARED_DIR pointing at it)");
  }
  return path;
}

std::vector<unsigned char> read_shared_bytes(const std::string& relative) {
  const auto path = shared_path(relative);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error("cannot open reference file " + path.string());
  }
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace roachlab::test
