#include "env/digit_renderer.h"

#include <cstring>

#include "env/digit_font.h"
#include "runtime/environment.h"

namespace rls {
namespace {

// All geometry is in "fine" units, 1/16 of a font design unit, so that anti-aliasing has sub-pixel
// resolution even at full size (160 fine units per canvas pixel).
constexpr int32_t kFine = 16;
constexpr int32_t kFinePerPixelFull = 10 * kFine;
// Text starts 2 px from the left edge and keeps 2 px clear on the right when it has to shrink.
constexpr int32_t kTextLeft = 2;
constexpr int32_t kTextRoom = kCanvasWidth - 2 * kTextLeft;
// The reference's 50 px band spans canvas rows 10..60; shrunk text stays centred on it.
constexpr int32_t kBandCentre = 35;
constexpr int32_t kMaxDigits = 10;  // uint32_t

struct TextLayout {
  int digits[kMaxDigits];
  int32_t count;
  int32_t fine_per_pixel;  // even, so a pixel centre falls on a whole fine unit
};

TextLayout layout_number(uint32_t number) {
  TextLayout layout;
  char reversed[kMaxDigits];
  int32_t count = 0;
  do {
    reversed[count++] = static_cast<char>(number % 10);
    number /= 10;
  } while (number != 0);
  for (int32_t i = 0; i < count; ++i)
    layout.digits[i] = reversed[count - 1 - i];
  layout.count = count;
  const int32_t width_fine =
      (count * font::kGlyphAdvance - (font::kGlyphAdvance - font::kGlyphWidth)) * kFine;
  int32_t fine_per_pixel = (width_fine + kTextRoom - 1) / kTextRoom;
  if (fine_per_pixel < kFinePerPixelFull) fine_per_pixel = kFinePerPixelFull;
  layout.fine_per_pixel = (fine_per_pixel + 1) & ~1;
  return layout;
}

// Glyph-local squared distances stay below 2^31 (the glyph box is 5,120 x 8,000 fine units and
// farther points are rejected before a root is taken), so a 32-bit root is enough.
uint32_t isqrt(uint32_t value) {
  uint32_t root = 0;
  uint32_t bit = uint32_t{1} << 30;
  while (bit > value)
    bit >>= 2;
  while (bit != 0) {
    if (value >= root + bit) {
      value -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return root;
}

// Ink 0..255 of a pen edge at signed distance `inside` (fine units, > 0 inside the stroke), with a
// linear ramp one canvas pixel wide (half_pixel each side of the edge): box-filter anti-aliasing.
int32_t ramp(int64_t inside, int32_t half_pixel) {
  if (inside <= -half_pixel) return 0;
  if (inside >= half_pixel) return 255;
  const int32_t from_outer_edge = static_cast<int32_t>(inside) + half_pixel;
  return (from_outer_edge * 255 + half_pixel) / (2 * half_pixel);
}

// Ink of a pen of radius `pen` whose centre line is at distance sqrt(distance_sq) from the point;
// the square root is only taken on the anti-aliased rim.
int32_t pen_ink(int64_t distance_sq, int64_t pen, int32_t half_pixel) {
  const int64_t outer = pen + half_pixel;
  if (distance_sq >= outer * outer) return 0;
  const int64_t inner = pen - half_pixel;
  if (inner > 0 && distance_sq <= inner * inner) return 255;
  return ramp(pen - isqrt(static_cast<uint32_t>(distance_sq)), half_pixel);
}

int32_t line_ink(const font::Stroke& s, int64_t px, int64_t py, int64_t pen, int32_t half_pixel) {
  const int64_t ax = s.x0 * kFine, ay = s.y0 * kFine;
  const int64_t ex = (s.x1 - s.x0) * kFine, ey = (s.y1 - s.y0) * kFine;
  const int64_t reach = pen + half_pixel;
  const int64_t low_y = (ey < 0 ? ay + ey : ay) - reach, high_y = (ey < 0 ? ay : ay + ey) + reach;
  if (py <= low_y || py >= high_y) return 0;  // most strokes miss a given row entirely
  const int64_t wx = px - ax, wy = py - ay;
  const int64_t along = wx * ex + wy * ey;
  const int64_t length_sq = ex * ex + ey * ey;
  int64_t distance_sq;
  if (along <= 0) {
    distance_sq = wx * wx + wy * wy;
  } else if (along >= length_sq) {
    const int64_t bx = wx - ex, by = wy - ey;
    distance_sq = bx * bx + by * by;
  } else {
    const int64_t cross = wx * ey - wy * ex;
    distance_sq = cross * cross / length_sq;  // fits: |cross| < 2^27 on the glyph box
  }
  return pen_ink(distance_sq, pen, half_pixel);
}

int32_t arc_ink(const font::Stroke& s, int64_t px, int64_t py, int64_t pen, int32_t half_pixel) {
  const int64_t vx = px - s.x0 * kFine, vy = py - s.y0 * kFine;
  const int64_t radius = s.x1 * kFine;
  const int64_t reach = radius + pen + half_pixel;
  if (vy <= -reach || vy >= reach || vx <= -reach || vx >= reach) return 0;
  const int64_t rho_sq = vx * vx + vy * vy;
  if (rho_sq >= reach * reach) return 0;
  const int64_t inner = radius - pen - half_pixel;
  if (inner > 0 && rho_sq <= inner * inner) return 0;
  int32_t ends = 255;
  if (s.span_degrees < 360) {
    // Signed distances past the radial lines through the two ends: square, anti-aliased ends.
    const int64_t after_start = (s.start_dx * vy - s.start_dy * vx) >> font::kUnitShift;
    const int64_t before_end = (vx * s.end_dy - vy * s.end_dx) >> font::kUnitShift;
    const int32_t a = ramp(after_start, half_pixel);
    const int32_t b = ramp(before_end, half_pixel);
    // A sweep up to 180 degrees is the intersection of the two half planes, a longer one their
    // union.
    ends = s.span_degrees <= 180 ? (a < b ? a : b) : (a > b ? a : b);
    if (ends == 0) return 0;
  }
  int32_t ring = 255;
  const int64_t solid_inner = radius - pen + half_pixel;
  const int64_t solid_outer = radius + pen - half_pixel;
  if (rho_sq < solid_inner * solid_inner || rho_sq > solid_outer * solid_outer) {
    const int64_t rho = isqrt(static_cast<uint32_t>(rho_sq));
    ring = ramp(pen - (rho > radius ? rho - radius : radius - rho), half_pixel);
  }
  return ends == 255 ? ring : ring * ends / 255;
}

// Ink 0..255 at a point in the glyph's own fine coordinates.
int32_t glyph_ink(int digit, int64_t px, int64_t py, int32_t half_pixel) {
  const int64_t pen = font::kPenRadius * kFine;
  const font::Glyph glyph = font::digit_glyph(digit);
  int32_t ink = 0;
  for (int32_t i = 0; i < glyph.count && ink < 255; ++i) {
    const font::Stroke& s = glyph.strokes[i];
    const int32_t part = s.kind == font::StrokeKind::kLine ? line_ink(s, px, py, pen, half_pixel)
                                                           : arc_ink(s, px, py, pen, half_pixel);
    if (part > ink) ink = part;
  }
  return ink;
}

// Text-space y (fine units, 0 = top of the glyphs) of a canvas row's pixel centres.
int64_t row_fine_y(const TextLayout& layout, int y) {
  return int64_t{font::kGlyphHeight} * kFine / 2 +
         int64_t{2 * (y - kBandCentre) + 1} * layout.fine_per_pixel / 2;
}

bool row_has_ink(const TextLayout& layout, int64_t fine_y) {
  const int32_t half_pixel = layout.fine_per_pixel / 2;
  return fine_y > -half_pixel && fine_y < int64_t{font::kGlyphHeight} * kFine + half_pixel;
}

uint8_t canvas_pixel(const TextLayout& layout, int x, int64_t fine_y) {
  const int32_t half_pixel = layout.fine_per_pixel / 2;
  const int64_t fine_x = int64_t{2 * (x - kTextLeft) + 1} * layout.fine_per_pixel / 2;
  // Each digit owns its box plus half the gap either side; the gap is wider than the
  // anti-aliasing rim, so no pixel is touched by two digits.
  const int64_t advance = int64_t{font::kGlyphAdvance} * kFine;
  const int64_t gap_half = int64_t{font::kGlyphAdvance - font::kGlyphWidth} * kFine / 2;
  const int64_t shifted = fine_x + gap_half;
  if (shifted < 0) return 255;
  const int64_t index = shifted / advance;
  if (index >= layout.count) return 255;
  const int64_t local_x = fine_x - index * advance;
  const int32_t ink = glyph_ink(layout.digits[index], local_x, fine_y, half_pixel);
  return static_cast<uint8_t>(255 - ink);
}

void render_canvas_row(const TextLayout& layout, int y, uint8_t* row) {
  const int64_t fine_y = row_fine_y(layout, y);
  if (!row_has_ink(layout, fine_y)) {
    std::memset(row, 255, kCanvasWidth);
    return;
  }
  for (int x = 0; x < kCanvasWidth; ++x)
    row[x] = canvas_pixel(layout, x, fine_y);
}

// Bilinear tap of the resize for one destination index: pixel centres aligned (OpenCV's and
// PIL-without-antialias convention), source = (d + 0.5) * source_size / dest_size - 0.5, weight of
// the second tap in 1/256.
struct Tap {
  int first;
  int32_t weight;
};

Tap bilinear_tap(int dest, int dest_size, int source_size) {
  const int32_t numerator = (2 * dest + 1) * source_size - dest_size;  // over 2 * dest_size
  const int32_t denominator = 2 * dest_size;
  int first = numerator < 0 ? 0 : numerator / denominator;
  int32_t weight =
      numerator < 0 ? 0 : ((numerator % denominator) * 256 + denominator / 2) / denominator;
  if (first >= source_size - 1) {
    first = source_size - 2;
    weight = 256;
  }
  return {first, weight};
}

}  // namespace

uint8_t reference_canvas_pixel(uint32_t number, int x, int y) {
  if (x < 0 || y < 0 || x >= kCanvasWidth || y >= kCanvasHeight) return 255;
  const TextLayout layout = layout_number(number);
  const int64_t fine_y = row_fine_y(layout, y);
  if (!row_has_ink(layout, fine_y)) return 255;
  return canvas_pixel(layout, x, fine_y);
}

void render_cell_number(uint32_t number, uint8_t* frame) {
  const TextLayout layout = layout_number(number);
  Tap columns[kFrameSide];
  for (int x = 0; x < kFrameSide; ++x)
    columns[x] = bilinear_tap(x, kFrameSide, kCanvasWidth);

  // Consecutive canvas rows have opposite parity, so row r lives in slot r & 1.
  uint8_t rows[2][kCanvasWidth];
  int cached[2] = {-1, -1};
  auto canvas_row = [&](int y) -> const uint8_t* {
    uint8_t* slot = rows[y & 1];
    if (cached[y & 1] != y) {
      render_canvas_row(layout, y, slot);
      cached[y & 1] = y;
    }
    return slot;
  };

  for (int y = 0; y < kFrameSide; ++y) {
    const Tap row_tap = bilinear_tap(y, kFrameSide, kCanvasHeight);
    const uint8_t* top = canvas_row(row_tap.first);
    const uint8_t* bottom = canvas_row(row_tap.first + 1);
    const int32_t wy = row_tap.weight;
    uint8_t* out = frame + y * kFrameSide;
    for (int x = 0; x < kFrameSide; ++x) {
      // Recomputed per pixel rather than tabulated: the sizes are constants, so it is a few
      // multiplies, and the frame's stack stays small for firmware.
      const Tap column = bilinear_tap(x, kFrameSide, kCanvasWidth);
      const int c = column.first;
      const int32_t wx = column.weight;
      const int32_t upper = top[c] * (256 - wx) + top[c + 1] * wx;
      const int32_t lower = bottom[c] * (256 - wx) + bottom[c + 1] * wx;
      out[x] = static_cast<uint8_t>((upper * (256 - wy) + lower * wy + 32768) >> 16);
    }
  }
}

}  // namespace rls
