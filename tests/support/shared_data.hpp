// Access to the reference data in ../shared (relative to the project root) for tests.
// A test that needs a file that is not there fails with a message naming the path: it never
// passes silently.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace roachlab::test {

// Root of the shared reference folder (compiled in; override with ROACHLAB_SHARED_DIR).
std::filesystem::path shared_root();

// shared_root() / relative; throws std::runtime_error with a clear message if it does not exist.
std::filesystem::path shared_path(const std::string& relative);

// Whole file as bytes; throws like shared_path.
std::vector<unsigned char> read_shared_bytes(const std::string& relative);

}  // namespace roachlab::test
