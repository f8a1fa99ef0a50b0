// A deliberately tiny PNG reader for the tests: it accepts exactly what rlshape writes (8-bit grey
// or RGB, no interlace, filter 0, stored deflate blocks) and checks every checksum on the way with
// its own CRC-32 and Adler-32, so it does not trust the code under test.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace rls::test {

struct DecodedPng {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<uint8_t> pixels;
  int idat_chunks = 0;
  int stored_blocks = 0;
};

inline uint32_t reference_crc32(const uint8_t* data, size_t size) {
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int bit = 0; bit < 8; ++bit)
      crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

inline uint32_t reference_adler32(const std::vector<uint8_t>& data) {
  uint32_t a = 1, b = 0;
  for (uint8_t byte : data) {
    a = (a + byte) % 65521;
    b = (b + a) % 65521;
  }
  return (b << 16) | a;
}

inline uint32_t read_u32_be(const uint8_t* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | p[3];
}

// Empty string on success, else what is wrong.
inline std::string decode_png(const std::vector<uint8_t>& file, DecodedPng* out) {
  static const uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (file.size() < 8 || !std::equal(kSignature, kSignature + 8, file.begin())) return "signature";
  size_t at = 8;
  std::vector<uint8_t> zlib;
  bool seen_header = false, seen_end = false;
  while (at < file.size()) {
    if (file.size() - at < 12) return "truncated chunk";
    const uint32_t length = read_u32_be(&file[at]);
    if (file.size() - at - 12 < length) return "chunk longer than the file";
    const std::string type(reinterpret_cast<const char*>(&file[at + 4]), 4);
    const uint8_t* data = &file[at + 8];
    if (reference_crc32(&file[at + 4], 4 + length) != read_u32_be(data + length)) {
      return "bad CRC in " + type;
    }
    if (type == "IHDR") {
      if (length != 13) return "IHDR length";
      out->width = int(read_u32_be(data));
      out->height = int(read_u32_be(data + 4));
      if (data[8] != 8) return "bit depth";
      if (data[9] == 0) {
        out->channels = 1;
      } else if (data[9] == 2) {
        out->channels = 3;
      } else {
        return "colour type";
      }
      if (data[10] != 0 || data[11] != 0 || data[12] != 0) return "compression/filter/interlace";
      seen_header = true;
    } else if (type == "IDAT") {
      if (!seen_header) return "IDAT before IHDR";
      zlib.insert(zlib.end(), data, data + length);
      ++out->idat_chunks;
    } else if (type == "IEND") {
      seen_end = true;
      if (at + 12 + length != file.size()) return "bytes after IEND";
    }
    at += 12 + length;
  }
  if (!seen_header || !seen_end) return "missing IHDR or IEND";

  // zlib header, then stored blocks only.
  if (zlib.size() < 6) return "zlib stream too short";
  if ((zlib[0] & 0x0F) != 8 || ((zlib[0] << 8) | zlib[1]) % 31 != 0 || (zlib[1] & 0x20)) {
    return "zlib header";
  }
  std::vector<uint8_t> raw;
  size_t z = 2;
  bool final_block = false;
  while (!final_block) {
    if (z + 5 > zlib.size()) return "truncated deflate block";
    const uint8_t head = zlib[z];
    if ((head >> 1) != 0) return "not a stored block";
    final_block = head & 1;
    const uint32_t len = zlib[z + 1] | (zlib[z + 2] << 8);
    const uint32_t nlen = zlib[z + 3] | (zlib[z + 4] << 8);
    if ((len ^ 0xFFFFu) != nlen) return "LEN/NLEN mismatch";
    z += 5;
    if (z + len > zlib.size()) return "stored block past the end";
    raw.insert(raw.end(), zlib.begin() + z, zlib.begin() + z + len);
    z += len;
    ++out->stored_blocks;
  }
  if (z + 4 != zlib.size()) return "zlib trailer size";
  if (read_u32_be(&zlib[z]) != reference_adler32(raw)) return "bad Adler-32";

  const size_t row_bytes = size_t(out->width) * out->channels;
  if (raw.size() != (row_bytes + 1) * out->height) return "inflated size";
  out->pixels.clear();
  for (int y = 0; y < out->height; ++y) {
    const uint8_t* row = &raw[y * (row_bytes + 1)];
    if (row[0] != 0) return "filter type";
    out->pixels.insert(out->pixels.end(), row + 1, row + 1 + row_bytes);
  }
  return "";
}

}  // namespace rls::test
