#include "roachlab/plot/png.hpp"

#include <zlib.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace roachlab::plot {
namespace {

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 24));
  out.push_back(static_cast<std::uint8_t>(v >> 16));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
  out.push_back(static_cast<std::uint8_t>(v));
}

// length, type, data, CRC-32 over type + data (PNG specification, section 5.3)
void put_chunk(std::vector<std::uint8_t>& out, const char type[4],
               const std::vector<std::uint8_t>& data) {
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t type_at = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32(crc, out.data() + type_at, static_cast<uInt>(4 + data.size()));
  put_u32(out, static_cast<std::uint32_t>(crc));
}

}  // namespace

std::vector<std::uint8_t> encode_png(const std::uint8_t* pixels, int width, int height,
                                     int channels, std::size_t row_stride_bytes) {
  if (width <= 0 || height <= 0 || (channels != 1 && channels != 3) || pixels == nullptr ||
      row_stride_bytes < static_cast<std::size_t>(width) * static_cast<std::size_t>(channels))
    throw std::invalid_argument("encode_png: bad image size, channels or stride");
  const std::size_t row = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels);
  // Filter type 0 (none) before every row; BGR -> RGB.
  std::vector<std::uint8_t> raw;
  raw.reserve((row + 1) * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* src = pixels + static_cast<std::size_t>(y) * row_stride_bytes;
    raw.push_back(0);
    if (channels == 1) {
      raw.insert(raw.end(), src, src + row);
    } else {
      for (int x = 0; x < width; ++x) {
        raw.push_back(src[3 * x + 2]);
        raw.push_back(src[3 * x + 1]);
        raw.push_back(src[3 * x + 0]);
      }
    }
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<std::uint8_t> packed(packed_size);
  if (compress2(packed.data(), &packed_size, raw.data(), static_cast<uLong>(raw.size()), 6) != Z_OK)
    throw std::runtime_error("encode_png: zlib compression failed");
  packed.resize(packed_size);

  std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> ihdr;
  put_u32(ihdr, static_cast<std::uint32_t>(width));
  put_u32(ihdr, static_cast<std::uint32_t>(height));
  ihdr.push_back(8);                      // bit depth
  ihdr.push_back(channels == 1 ? 0 : 2);  // colour type: grey or RGB
  ihdr.insert(ihdr.end(), {0, 0, 0});     // deflate, adaptive filtering, no interlace
  put_chunk(out, "IHDR", ihdr);
  put_chunk(out, "IDAT", packed);
  put_chunk(out, "IEND", {});
  return out;
}

void write_png_file(const std::string& file, const std::uint8_t* pixels, int width, int height,
                    int channels, std::size_t row_stride_bytes) {
  const std::vector<std::uint8_t> png =
      encode_png(pixels, width, height, channels, row_stride_bytes);
  const std::string tmp = file + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr)
    throw std::runtime_error("cannot write " + file + ": " + std::strerror(errno));
  const bool written = std::fwrite(png.data(), 1, png.size(), f) == png.size();
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed || std::rename(tmp.c_str(), file.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + file + ": " + why);
  }
}

}  // namespace roachlab::plot
