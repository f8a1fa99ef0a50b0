// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), the checksum of zlib, PNG and rlshape's
// weight files. Incremental: pass the previous result to continue over more bytes.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rls {

uint32_t crc32(const void* data, size_t bytes, uint32_t previous = 0);

}  // namespace rls
