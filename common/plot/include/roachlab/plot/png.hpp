// A PNG encoder for 8-bit images (zlib's deflate and CRC-32), so that charts can be written
// without OpenCV's imgcodecs, which links about 120 shared libraries (GDAL, poppler, HDF5, ...)
// into any program that uses it: the real-time planner plots its path with this.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace roachlab::plot {

// Pixels row by row, top to bottom: channels = 1 (grey) or 3 (B, G, R in memory, as OpenCV
// stores them; written as RGB). Throws std::invalid_argument for a size that does not match.
std::vector<std::uint8_t> encode_png(const std::uint8_t* pixels, int width, int height,
                                     int channels, std::size_t row_stride_bytes);

// Writes encode_png(...) to file through a temporary file and a rename, so a reader never sees
// half a PNG. Throws std::runtime_error naming the file when it cannot be written.
void write_png_file(const std::string& file, const std::uint8_t* pixels, int width, int height,
                    int channels, std::size_t row_stride_bytes);

}  // namespace roachlab::plot
