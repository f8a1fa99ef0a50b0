#include "runtime/crc32.h"

namespace rls {
namespace {

struct Crc32Table {
  uint32_t entries[256];
  constexpr Crc32Table() : entries() {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t value = i;
      for (int bit = 0; bit < 8; ++bit)
        value = (value & 1u) ? (value >> 1) ^ 0xEDB88320u : value >> 1;
      entries[i] = value;
    }
  }
};

// Built at compile time so that firmware keeps it in flash.
constexpr Crc32Table kTable;

}  // namespace

uint32_t crc32(const void* data, size_t bytes, uint32_t previous) {
  const uint8_t* p = static_cast<const uint8_t*>(data);
  uint32_t crc = ~previous;
  for (size_t i = 0; i < bytes; ++i)
    crc = kTable.entries[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

}  // namespace rls
