// A fixed-capacity line of text for the firmware's messages: snprintf would do, but newlib's
// formatter is large and its string output references realloc, which the no-heap check forbids in
// the image. Appends past the capacity are dropped (a report line must never overrun).
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/status.h"

namespace rls::firmware {

class Text {
 public:
  static constexpr size_t kCapacity = 320;

  Text() { text_[0] = '\0'; }
  Text& add(const char* s) {
    while (*s != '\0' && length_ + 1 < kCapacity)
      text_[length_++] = *s++;
    text_[length_] = '\0';
    return *this;
  }
  Text& add_int(int64_t value) {
    // Magnitude as unsigned: -INT64_MIN does not fit an int64_t.
    uint64_t magnitude = static_cast<uint64_t>(value);
    if (value < 0) {
      add("-");
      magnitude = ~magnitude + 1;
    }
    char digits[24];
    int count = 0;
    do {
      digits[count++] = static_cast<char>('0' + magnitude % 10);
      magnitude /= 10;
    } while (magnitude != 0);
    char out[24];
    for (int i = 0; i < count; ++i)
      out[i] = digits[count - 1 - i];
    out[count] = '\0';
    return add(out);
  }
  // 1,234,567 style, the way rlshape prints byte counts.
  Text& add_grouped(uint64_t value) { return add(grouped(value).text); }
  const char* c_str() const { return text_; }

 private:
  char text_[kCapacity];
  size_t length_ = 0;
};

}  // namespace rls::firmware
