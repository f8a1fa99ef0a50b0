#include "runtime/crc32.h"

#include <gtest/gtest.h>

#include <cstring>

namespace rls {
namespace {

TEST(Crc32, KnownCheckValues) {
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);  // the standard check value
  EXPECT_EQ(crc32("", 0), 0u);
  EXPECT_EQ(crc32("The quick brown fox jumps over the lazy dog", 43), 0x414FA339u);
}

TEST(Crc32, IncrementalEqualsOneShot) {
  const char* text = "The quick brown fox jumps over the lazy dog";
  const uint32_t part = crc32(text, 10);
  EXPECT_EQ(crc32(text + 10, 33, part), crc32(text, 43));
}

}  // namespace
}  // namespace rls
