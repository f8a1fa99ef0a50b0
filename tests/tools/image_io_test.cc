#include "tools/sim/image_io.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "env/digit_renderer.h"
#include "runtime/environment.h"
#include "runtime/rng.h"
#include "tests/tools/png_decoder.h"

namespace rls::tools::sim {
namespace {

std::vector<uint8_t> random_pixels(size_t count, uint64_t seed) {
  Rng rng(seed, 1);
  std::vector<uint8_t> pixels(count);
  for (uint8_t& p : pixels)
    p = static_cast<uint8_t>(rng.next_u32());
  return pixels;
}

void expect_round_trip(const std::vector<uint8_t>& pixels, int width, int height,
                       PixelFormat format, int expected_blocks) {
  std::vector<uint8_t> file;
  ASSERT_TRUE(encode_png({pixels.data(), width, height, format}, &file).ok());
  test::DecodedPng decoded;
  ASSERT_EQ(test::decode_png(file, &decoded), "");
  EXPECT_EQ(decoded.width, width);
  EXPECT_EQ(decoded.height, height);
  EXPECT_EQ(decoded.channels, format == PixelFormat::kRgb8 ? 3 : 1);
  EXPECT_EQ(decoded.pixels, pixels);
  EXPECT_EQ(decoded.stored_blocks, expected_blocks);
}

TEST(PngWriter, GreyFrameDecodesToTheSamePixels) {
  std::vector<uint8_t> frame(kFrameBytes);
  render_cell_number(870, frame.data());
  expect_round_trip(frame, kFrameSide, kFrameSide, PixelFormat::kGray8, 1);
}

TEST(PngWriter, LargeRgbImageSpansManyStoredBlocks) {
  // 300 x 200 RGB: 200 * 901 = 180,200 raw bytes = 65535 + 65535 + 49,130.
  expect_round_trip(random_pixels(300 * 200 * 3, 7), 300, 200, PixelFormat::kRgb8, 3);
}

TEST(PngWriter, BlockBoundariesExactly) {
  // One row of 65,534 grey pixels plus its filter byte is exactly one full stored block.
  expect_round_trip(random_pixels(65534, 3), 65534, 1, PixelFormat::kGray8, 1);
  expect_round_trip(random_pixels(65535, 4), 65535, 1, PixelFormat::kGray8, 2);
  expect_round_trip(random_pixels(1, 5), 1, 1, PixelFormat::kGray8, 1);
}

TEST(PngWriter, RejectsEmptyImages) {
  std::vector<uint8_t> file;
  uint8_t pixel = 0;
  EXPECT_FALSE(encode_png({&pixel, 0, 1, PixelFormat::kGray8}, &file).ok());
  EXPECT_FALSE(encode_png({nullptr, 1, 1, PixelFormat::kGray8}, &file).ok());
  EXPECT_FALSE(encode_png({&pixel, 70000, 70000, PixelFormat::kRgb8}, &file).ok());
}

TEST(PngWriter, ACorruptedByteIsCaughtByTheChecksums) {
  std::vector<uint8_t> frame(kFrameBytes, 200), file;
  ASSERT_TRUE(encode_png({frame.data(), kFrameSide, kFrameSide, PixelFormat::kGray8}, &file).ok());
  file[file.size() / 2] ^= 0x40;
  test::DecodedPng decoded;
  EXPECT_NE(test::decode_png(file, &decoded), "");
}

TEST(PgmWriter, HeaderAndPixels) {
  std::vector<uint8_t> frame(kFrameBytes);
  render_cell_number(20, frame.data());
  std::vector<uint8_t> file;
  ASSERT_TRUE(encode_pgm({frame.data(), kFrameSide, kFrameSide, PixelFormat::kGray8}, &file).ok());
  const std::string header = "P5\n84 84\n255\n";
  ASSERT_EQ(file.size(), header.size() + kFrameBytes);
  EXPECT_EQ(std::string(file.begin(), file.begin() + header.size()), header);
  EXPECT_TRUE(std::equal(frame.begin(), frame.end(), file.begin() + header.size()));
  std::vector<uint8_t> rgb(12);
  EXPECT_FALSE(encode_pgm({rgb.data(), 2, 2, PixelFormat::kRgb8}, &file).ok());
}

TEST(ImageFiles, PngExtensionIsCaseInsensitive) {
  EXPECT_TRUE(has_png_extension("a.png"));
  EXPECT_TRUE(has_png_extension("dir/A.PNG"));
  EXPECT_FALSE(has_png_extension("a.pgm"));
  EXPECT_FALSE(has_png_extension("png"));
  EXPECT_FALSE(has_png_extension("a.png.bak"));
}

}  // namespace
}  // namespace rls::tools::sim
