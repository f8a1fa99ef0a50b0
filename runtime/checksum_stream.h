// Byte streams that checksum (CRC-32) and count what passes through them, so a file's CRC costs
// no second pass: the checkpoint's payload, the demonstration files.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/byte_stream.h"
#include "runtime/crc32.h"
#include "runtime/status.h"

namespace rls {

class ChecksumSource final : public ByteSource {
 public:
  explicit ChecksumSource(ByteSource& inner) : inner_(inner) {}
  Status read(void* data, size_t bytes) override {
    RLS_RETURN_IF_ERROR(inner_.read(data, bytes));
    crc_ = crc32(data, bytes, crc_);
    size_ += bytes;
    return Status::Ok();
  }
  uint32_t crc() const { return crc_; }
  uint64_t size() const { return size_; }

 private:
  ByteSource& inner_;
  uint32_t crc_ = 0;
  uint64_t size_ = 0;
};

class ChecksumSink final : public ByteSink {
 public:
  explicit ChecksumSink(ByteSink& inner) : inner_(inner) {}
  Status write(const void* data, size_t bytes) override {
    crc_ = crc32(data, bytes, crc_);
    size_ += bytes;
    return inner_.write(data, bytes);
  }
  uint32_t crc() const { return crc_; }
  uint64_t size() const { return size_; }

 private:
  ByteSink& inner_;
  uint32_t crc_ = 0;
  uint64_t size_ = 0;
};

}  // namespace rls
