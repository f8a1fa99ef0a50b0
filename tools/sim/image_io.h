// Image files for people to look at: binary PGM (P5) and PNG, both written by rlshape itself. The
// PNG holds stored (uncompressed) deflate blocks, so no zlib is needed; a render is small.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "runtime/status.h"

namespace rls::tools::sim {

enum class PixelFormat { kGray8, kRgb8 };

struct ImageView {
  const uint8_t* pixels;  // row-major, rows packed (width * channels bytes each)
  int width;
  int height;
  PixelFormat format;
};

// The whole file content; kInvalidArgument for an empty or oversized image.
Status encode_png(const ImageView& image, std::vector<uint8_t>* out);
// P5 with maxval 255; grey images only.
Status encode_pgm(const ImageView& image, std::vector<uint8_t>* out);

// PNG when the path ends in ".png" (any case), else PGM.
bool has_png_extension(const std::string& path);

}  // namespace rls::tools::sim
