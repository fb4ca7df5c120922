// libFuzzer target: bag::read_mcap on arbitrary bytes (a recording cut, corrupted or forged).
// It must return, reporting where and why it stopped, or throw McapError for a file that does
// not start as MCAP; never crash, hang or allocate without bound. The seeds are small valid
// recordings (corpus/mcap: uncompressed and zstd chunks, indexes, summary).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "roachlab/bag/mcap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/roachlab_fuzz_mcap_" + std::to_string(getpid());
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr)
    return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    std::uint64_t bytes = 0;
    const auto scan = roachlab::bag::read_mcap(path, [&](const roachlab::bag::MessageView& m) {
      bytes += m.size;  // touch every message's view
      if (m.size > 0 && m.data[m.size - 1] == 0xFF)
        bytes += 1;
      return true;
    });
    if (scan.valid_bytes > scan.file_bytes)
      __builtin_trap();  // it read more than the file holds
    (void)bytes;
  } catch (const roachlab::bag::McapError&) {
  }
  return 0;
}
