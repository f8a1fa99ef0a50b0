#include "tools/sim/image_io.h"

#include <cctype>
#include <cstdio>

#include "runtime/crc32.h"

namespace rls::tools::sim {
namespace {

constexpr size_t kStoredBlockMax = 65535;  // deflate's limit for one stored block
// A PNG chunk length is a 31-bit number; keep well inside it.
constexpr uint64_t kMaxImageBytes = uint64_t{1} << 30;

int channels(PixelFormat format) {
  return format == PixelFormat::kRgb8 ? 3 : 1;
}

void put_u32_be(std::vector<uint8_t>* out, uint32_t value) {
  out->push_back(static_cast<uint8_t>(value >> 24));
  out->push_back(static_cast<uint8_t>(value >> 16));
  out->push_back(static_cast<uint8_t>(value >> 8));
  out->push_back(static_cast<uint8_t>(value));
}

// Appends length, type, data and the CRC of type + data.
void put_chunk(std::vector<uint8_t>* out, const char type[4], const std::vector<uint8_t>& data) {
  put_u32_be(out, static_cast<uint32_t>(data.size()));
  const size_t type_at = out->size();
  out->insert(out->end(), type, type + 4);
  out->insert(out->end(), data.begin(), data.end());
  put_u32_be(out, crc32(out->data() + type_at, 4 + data.size()));
}

uint32_t adler32(const std::vector<uint8_t>& bytes) {
  constexpr uint32_t kModulus = 65521;
  uint32_t a = 1, b = 0;
  size_t i = 0;
  // 5552 bytes is the longest run before b can overflow 32 bits (zlib's NMAX).
  while (i < bytes.size()) {
    const size_t end = bytes.size() - i > 5552 ? i + 5552 : bytes.size();
    for (; i < end; ++i) {
      a += bytes[i];
      b += a;
    }
    a %= kModulus;
    b %= kModulus;
  }
  return (b << 16) | a;
}

Status check_image(const ImageView& image) {
  if (image.pixels == nullptr || image.width <= 0 || image.height <= 0) {
    return Status::Error(StatusCode::kInvalidArgument, "image: empty (%dx%d)", image.width,
                         image.height);
  }
  const uint64_t bytes = uint64_t(image.width) * uint64_t(image.height) * channels(image.format);
  if (bytes > kMaxImageBytes) {
    return Status::Error(StatusCode::kInvalidArgument, "image: %s bytes, limit %s",
                         grouped(bytes).text, grouped(kMaxImageBytes).text);
  }
  return Status::Ok();
}

}  // namespace

Status encode_png(const ImageView& image, std::vector<uint8_t>* out) {
  RLS_RETURN_IF_ERROR(check_image(image));
  const size_t row_bytes = size_t(image.width) * channels(image.format);

  // Scanlines, each led by filter type 0 (none).
  std::vector<uint8_t> raw;
  raw.reserve((row_bytes + 1) * image.height);
  for (int y = 0; y < image.height; ++y) {
    raw.push_back(0);
    const uint8_t* row = image.pixels + size_t(y) * row_bytes;
    raw.insert(raw.end(), row, row + row_bytes);
  }

  // zlib stream: CMF 0x78 (deflate, 32 KB window), FLG 0x01 (so CMF*256+FLG is a multiple of 31),
  // stored blocks, Adler-32 of the raw bytes.
  std::vector<uint8_t> zlib;
  zlib.reserve(raw.size() + raw.size() / kStoredBlockMax * 5 + 16);
  zlib.push_back(0x78);
  zlib.push_back(0x01);
  for (size_t at = 0; at < raw.size(); at += kStoredBlockMax) {
    const size_t length = raw.size() - at > kStoredBlockMax ? kStoredBlockMax : raw.size() - at;
    const bool last = at + length == raw.size();
    zlib.push_back(last ? 1 : 0);  // BFINAL, BTYPE 00 (stored), then byte-aligned LEN and NLEN
    zlib.push_back(static_cast<uint8_t>(length));
    zlib.push_back(static_cast<uint8_t>(length >> 8));
    zlib.push_back(static_cast<uint8_t>(~length));
    zlib.push_back(static_cast<uint8_t>(~length >> 8));
    zlib.insert(zlib.end(), raw.begin() + at, raw.begin() + at + length);
  }
  put_u32_be(&zlib, adler32(raw));

  std::vector<uint8_t> header;
  put_u32_be(&header, static_cast<uint32_t>(image.width));
  put_u32_be(&header, static_cast<uint32_t>(image.height));
  header.push_back(8);                                           // bit depth
  header.push_back(image.format == PixelFormat::kRgb8 ? 2 : 0);  // colour type: RGB or grey
  header.push_back(0);                                           // compression: deflate
  header.push_back(0);                                           // filter method 0
  header.push_back(0);                                           // no interlace

  out->clear();
  static const uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  out->insert(out->end(), kSignature, kSignature + 8);
  put_chunk(out, "IHDR", header);
  put_chunk(out, "IDAT", zlib);
  put_chunk(out, "IEND", {});
  return Status::Ok();
}

Status encode_pgm(const ImageView& image, std::vector<uint8_t>* out) {
  RLS_RETURN_IF_ERROR(check_image(image));
  if (image.format != PixelFormat::kGray8) {
    return Status::Error(StatusCode::kInvalidArgument, "image: PGM holds grey images only");
  }
  char header[64];
  const int length =
      std::snprintf(header, sizeof(header), "P5\n%d %d\n255\n", image.width, image.height);
  out->assign(header, header + length);
  out->insert(out->end(), image.pixels, image.pixels + size_t(image.width) * image.height);
  return Status::Ok();
}

bool has_png_extension(const std::string& path) {
  if (path.size() < 4) return false;
  const std::string tail = path.substr(path.size() - 4);
  return tail[0] == '.' && std::tolower(static_cast<unsigned char>(tail[1])) == 'p' &&
         std::tolower(static_cast<unsigned char>(tail[2])) == 'n' &&
         std::tolower(static_cast<unsigned char>(tail[3])) == 'g';
}

}  // namespace rls::tools::sim
