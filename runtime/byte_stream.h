// Byte sinks and sources: how checkpoints and weight files reach storage without knowing whether
// it is a file, a flash region or a test buffer. Implementations must not allocate per call.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "runtime/status.h"

namespace rls {

class ByteSink {
 public:
  virtual Status write(const void* data, size_t bytes) = 0;

 protected:
  // Not virtual: nothing is deleted through the interface, and a virtual destructor would pull
  // operator delete into heap-free firmware.
  ~ByteSink() = default;
};

class ByteSource {
 public:
  // Reads exactly `bytes` or fails (kDataLoss on a short read: the file was truncated).
  virtual Status read(void* data, size_t bytes) = 0;

 protected:
  // Not virtual: nothing is deleted through the interface, and a virtual destructor would pull
  // operator delete into heap-free firmware.
  ~ByteSource() = default;
};

// A source over a caller-given buffer.
class BufferSource final : public ByteSource {
 public:
  BufferSource(const void* data, size_t size)
      : data_(static_cast<const uint8_t*>(data)), size_(size) {}
  Status read(void* out, size_t bytes) override {
    if (bytes > size_ - position_) {
      return Status::Error(StatusCode::kDataLoss, "buffer source: truncated at byte %zu of %zu",
                           size_, position_ + bytes);
    }
    std::memcpy(out, data_ + position_, bytes);
    position_ += bytes;
    return Status::Ok();
  }
  size_t position() const { return position_; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t position_ = 0;
};

}  // namespace rls
