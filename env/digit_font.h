// rlshape's built-in bold digit font: each digit is a few strokes (straight lines with round ends
// and circular arcs with square ends) of one pen width, so the renderer can compute any pixel's
// ink from its distance to the strokes, at any size, without a bitmap or a font file.
#pragma once

#include <cstdint>

namespace rls::font {

// Design units: a digit is 320 x 500 (y grows downwards); 10 units are one pixel of the 120 x 90
// reference canvas at full size, so an unshrunk digit is 50 px tall like the reference's.
constexpr int32_t kGlyphWidth = 320;
constexpr int32_t kGlyphHeight = 500;
constexpr int32_t kGlyphAdvance = 380;  // 6 px between digits
// Half the pen width: strokes are 9.2 px wide at full size, a bold weight like Arial Bold's stems.
constexpr int32_t kPenRadius = 46;
// Fixed-point scale of the arc directions below.
constexpr int32_t kUnitShift = 14;

enum class StrokeKind : uint8_t { kLine, kArc };

struct Stroke {
  StrokeKind kind;
  // kLine: from (x0, y0) to (x1, y1); a zero-length line is a round dot.
  // kArc: centre (x0, y0), radius x1.
  int32_t x0, y0, x1, y1;
  // kArc: runs clockwise on screen from the direction `start` to `end` (unit vectors <<
  // kUnitShift), sweeping span_degrees (1..360).
  int32_t start_dx, start_dy, end_dx, end_dy;
  int32_t span_degrees;
};

struct Glyph {
  const Stroke* strokes;
  int32_t count;
};

// digit in 0..9.
Glyph digit_glyph(int digit);

}  // namespace rls::font
