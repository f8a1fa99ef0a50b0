#include "env/digit_renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "runtime/crc32.h"
#include "runtime/environment.h"
#include "runtime/host/heap_guard.h"

namespace rls {
namespace {

using Frame = std::vector<uint8_t>;

Frame render(uint32_t number) {
  Frame frame(kFrameBytes);
  render_cell_number(number, frame.data());
  return frame;
}

double dark_fraction(const Frame& frame) {
  const auto dark = std::count_if(frame.begin(), frame.end(), [](uint8_t v) { return v < 128; });
  return double(dark) / kFrameBytes;
}

struct InkBox {
  int left = kFrameSide, right = -1, top = kFrameSide, bottom = -1;
};

InkBox ink_box(const Frame& frame) {
  InkBox box;
  for (int y = 0; y < kFrameSide; ++y) {
    for (int x = 0; x < kFrameSide; ++x) {
      if (frame[y * kFrameSide + x] >= 128) continue;
      box.left = std::min(box.left, x);
      box.right = std::max(box.right, x);
      box.top = std::min(box.top, y);
      box.bottom = std::max(box.bottom, y);
    }
  }
  return box;
}

// A number is drawn whole when the frame's outermost rows and columns carry no ink at all.
bool border_is_white(const Frame& frame) {
  for (int i = 0; i < kFrameSide; ++i) {
    if (frame[i] != 255 || frame[(kFrameSide - 1) * kFrameSide + i] != 255) return false;
    if (frame[i * kFrameSide] != 255 || frame[i * kFrameSide + kFrameSide - 1] != 255) return false;
  }
  return true;
}

// Pairwise distinct by hash first, then bytes for any hashes that collide.
void expect_pairwise_distinct(const std::vector<uint32_t>& numbers) {
  std::vector<std::pair<uint32_t, uint32_t>> hashes;
  for (uint32_t number : numbers) {
    const Frame frame = render(number);
    hashes.push_back({crc32(frame.data(), frame.size()), number});
  }
  std::sort(hashes.begin(), hashes.end());
  for (size_t i = 1; i < hashes.size(); ++i) {
    if (hashes[i].first != hashes[i - 1].first) continue;
    EXPECT_NE(render(hashes[i].second), render(hashes[i - 1].second))
        << hashes[i].second << " and " << hashes[i - 1].second << " look the same";
  }
}

std::vector<uint32_t> range(uint32_t first, uint32_t last) {
  std::vector<uint32_t> numbers;
  for (uint32_t n = first; n <= last; ++n)
    numbers.push_back(n);
  return numbers;
}

TEST(DigitRenderer, RenderingTwiceGivesTheSameBytesWhateverTheBufferHeld) {
  for (uint32_t number : {1u, 20u, 870u, 999999u, 1000000u}) {
    Frame a(kFrameBytes, 0), b(kFrameBytes, 0xFF);
    render_cell_number(number, a.data());
    render_cell_number(number, b.data());
    EXPECT_EQ(a, b) << number;
  }
}

// A pinned checksum: any change to the font, the layout or the resize changes what every trained
// network has seen, so it has to be a deliberate change of this value.
TEST(DigitRenderer, FramesArePinned) {
  const struct {
    uint32_t number;
    uint32_t crc;
  } pinned[] = {{1u, 0x79E8839Fu},
                {20u, 0xA291A40Bu},
                {210u, 0x509CF332u},
                {870u, 0x20F8F7A5u},
                {1000000u, 0x2D4C6036u}};
  for (const auto& expected : pinned) {
    const Frame frame = render(expected.number);
    EXPECT_EQ(crc32(frame.data(), frame.size()), expected.crc)
        << expected.number << ": the frames changed; update the pinned values only if intended";
  }
}

TEST(DigitRenderer, DarkBoldDigitsOnWhite) {
  const Frame frame = render(870);
  EXPECT_EQ(*std::max_element(frame.begin(), frame.end()), 255);
  EXPECT_LE(*std::min_element(frame.begin(), frame.end()), 5) << "strokes reach full ink";
  // Mostly pure paper or pure ink: anti-aliasing only on the edges.
  const auto extreme =
      std::count_if(frame.begin(), frame.end(), [](uint8_t v) { return v == 255 || v <= 5; });
  EXPECT_GT(double(extreme) / kFrameBytes, 0.8);
}

TEST(DigitRenderer, AllNineHundredCellsOfThirtyByThirtyAreDistinct) {
  expect_pairwise_distinct(range(1, 900));
}

TEST(DigitRenderer, LargestNumbersOfAThousandByAThousandAreDistinct) {
  expect_pairwise_distinct(range(999000, 1000000));
}

TEST(DigitRenderer, EveryImageHasAPlausibleAmountOfInkAndStaysWhole) {
  std::vector<uint32_t> numbers = range(1, 900);
  const std::vector<uint32_t> large = range(999000, 1000000);
  numbers.insert(numbers.end(), large.begin(), large.end());
  for (uint32_t sample : {1000u, 9999u, 10000u, 88888u, 100000u, 444444u, 888888u}) {
    numbers.push_back(sample);
  }
  for (uint32_t number : numbers) {
    const Frame frame = render(number);
    const double ink = dark_fraction(frame);
    EXPECT_GT(ink, 0.015) << number;
    EXPECT_LT(ink, 0.40) << number;
    EXPECT_TRUE(border_is_white(frame)) << number << " touches the edge of the frame";
  }
}

// Neighbouring numbers must differ by more than a few edge pixels, or the network could not tell
// adjacent states apart; 999,999 vs 1,000,000 is the hardest case of the largest grid.
TEST(DigitRenderer, NeighbouringNumbersDifferInManyPixels) {
  auto strong_differences = [](const Frame& a, const Frame& b) {
    int count = 0;
    for (int i = 0; i < kFrameBytes; ++i)
      count += std::abs(int(a[i]) - int(b[i])) > 100;
    return count;
  };
  int fewest = kFrameBytes;
  for (uint32_t n = 1; n < 900; ++n)
    fewest = std::min(fewest, strong_differences(render(n), render(n + 1)));
  for (uint32_t n = 999000; n < 1000000; ++n) {
    fewest = std::min(fewest, strong_differences(render(n), render(n + 1)));
  }
  EXPECT_GE(fewest, 20);
}

TEST(DigitRenderer, FullSizeDigitsSitInTheReferenceBand) {
  // Canvas rows 10..60 of 90 map to frame rows 9.3..56.
  for (uint32_t number : {8u, 88u, 870u}) {
    const InkBox box = ink_box(render(number));
    EXPECT_NEAR(box.top, 9, 1) << number;
    EXPECT_NEAR(box.bottom, 55, 1) << number;
    EXPECT_LE(box.left, 3) << "text starts at the left like the reference's (0,10)";
  }
  // A lone digit stays narrow and at the left: the aspect of the reference, not stretched.
  EXPECT_LT(ink_box(render(8)).right, 30);
}

TEST(DigitRenderer, LongNumbersShrinkToFitTheWidthCentredOnTheBand) {
  const InkBox box = ink_box(render(1000000));
  EXPECT_GE(box.right - box.left, 70);
  EXPECT_LT(box.bottom - box.top, 30);
  EXPECT_NEAR((box.top + box.bottom) / 2.0, 35 * 84 / 90.0, 2.0);
  EXPECT_TRUE(border_is_white(render(4294967295u)));
  EXPECT_TRUE(border_is_white(render(0)));
}

// The resize checked against an independent floating-point bilinear resize of the canvas, using the
// pixel-centre convention src = (dst + 0.5) * scale - 0.5.
TEST(DigitRenderer, FrameIsTheBilinearResizeOfTheReferenceCanvas) {
  for (uint32_t number : {7u, 210u, 123456u}) {
    const Frame frame = render(number);
    int worst = 0;
    for (int y = 0; y < kFrameSide; ++y) {
      const double sy = (y + 0.5) * kCanvasHeight / kFrameSide - 0.5;
      const int y0 = int(std::floor(sy));
      const double fy = sy - y0;
      for (int x = 0; x < kFrameSide; ++x) {
        const double sx = (x + 0.5) * kCanvasWidth / kFrameSide - 0.5;
        const int x0 = int(std::floor(sx));
        const double fx = sx - x0;
        auto c = [&](int cx, int cy) { return double(reference_canvas_pixel(number, cx, cy)); };
        const double value = (c(x0, y0) * (1 - fx) + c(x0 + 1, y0) * fx) * (1 - fy) +
                             (c(x0, y0 + 1) * (1 - fx) + c(x0 + 1, y0 + 1) * fx) * fy;
        worst = std::max(worst, std::abs(int(std::lround(value)) - frame[y * kFrameSide + x]));
      }
    }
    EXPECT_LE(worst, 1) << number;
  }
}

TEST(DigitRenderer, CanvasHasTheReferenceGeometry) {
  // 50 px tall digits with their top at row 10.
  int top = kCanvasHeight, bottom = -1;
  for (int y = 0; y < kCanvasHeight; ++y) {
    for (int x = 0; x < kCanvasWidth; ++x) {
      if (reference_canvas_pixel(870, x, y) < 128) {
        top = std::min(top, y);
        bottom = std::max(bottom, y);
      }
    }
  }
  EXPECT_EQ(top, 10);
  EXPECT_EQ(bottom, 59);
  EXPECT_EQ(reference_canvas_pixel(870, -1, 20), 255);
  EXPECT_EQ(reference_canvas_pixel(870, 120, 20), 255);
}

TEST(DigitRenderer, RendersWithoutTouchingTheHeap) {
  Frame frame(kFrameBytes);
  const uint64_t before = heap_guard::allocation_count();
  for (uint32_t number : {1u, 870u, 1000000u})
    render_cell_number(number, frame.data());
  EXPECT_EQ(heap_guard::allocation_count(), before);
}

}  // namespace
}  // namespace rls
