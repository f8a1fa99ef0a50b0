#include "env/digit_font.h"

namespace rls::font {
namespace {

// The arc directions are computed at compile time so that the tables are plain constants (flash on
// a microcontroller) and no libm call happens at run time.
constexpr double kPi = 3.14159265358979323846;

constexpr double sine(double radians) {
  while (radians > kPi)
    radians -= 2 * kPi;
  while (radians < -kPi)
    radians += 2 * kPi;
  double term = radians;
  double sum = radians;
  for (int n = 1; n < 15; ++n) {
    term *= -radians * radians / ((2 * n) * (2 * n + 1));
    sum += term;
  }
  return sum;
}

constexpr int32_t unit(double value) {
  const double scaled = value * (1 << kUnitShift);
  return static_cast<int32_t>(scaled < 0 ? scaled - 0.5 : scaled + 0.5);
}

constexpr Stroke line(int32_t x0, int32_t y0, int32_t x1, int32_t y1) {
  return Stroke{StrokeKind::kLine, x0, y0, x1, y1, 0, 0, 0, 0, 0};
}

// Angles in degrees, 0 = +x, 90 = +y (down on screen); the arc runs from `from` to `to` > `from`.
constexpr Stroke arc(int32_t cx, int32_t cy, int32_t radius, int32_t from, int32_t to) {
  const double a = from * kPi / 180.0;
  const double b = to * kPi / 180.0;
  return Stroke{StrokeKind::kArc,
                cx,
                cy,
                radius,
                0,
                unit(sine(a + kPi / 2)),
                unit(sine(a)),
                unit(sine(b + kPi / 2)),
                unit(sine(b)),
                to - from};
}

// Pen centre lines stay kPenRadius inside the 320 x 500 box, so ink fills it edge to edge.
constexpr int32_t kLeft = 46;
constexpr int32_t kRight = 274;
constexpr int32_t kTop = 46;
constexpr int32_t kBottom = 454;
constexpr int32_t kMid = 160;
constexpr int32_t kBowl = 114;  // (kRight - kLeft) / 2: the radius of a full-width round

// A stadium: two half circles joined by straight sides.
constexpr Stroke kZero[] = {
    arc(kMid, kTop + kBowl, kBowl, 180, 360),
    arc(kMid, kBottom - kBowl, kBowl, 0, 180),
    line(kLeft, kTop + kBowl, kLeft, kBottom - kBowl),
    line(kRight, kTop + kBowl, kRight, kBottom - kBowl),
};

constexpr Stroke kOne[] = {
    line(196, kTop, 196, kBottom),
    line(196, kTop, 72, 142),
};

constexpr Stroke kTwo[] = {
    arc(kMid, 158, 112, 195, 395),
    line(246, 230, kLeft, kBottom),
    line(kLeft, kBottom, kRight, kBottom),
};

constexpr Stroke kThree[] = {
    arc(kMid, 148, 102, 200, 450),
    arc(kMid, 352, 110, 270, 520),
    line(118, 250, kMid, 250),
};

constexpr Stroke kFour[] = {
    line(212, kTop, 212, kBottom),
    line(212, kTop, kLeft, 338),
    line(kLeft, 338, kRight, 338),
};

constexpr Stroke kFive[] = {
    line(84, kTop, 262, kTop),
    line(84, kTop, 72, 252),
    arc(kMid, kBottom - kBowl, kBowl, 215, 520),
};

constexpr Stroke kSix[] = {
    arc(kMid, kBottom - kBowl, kBowl, 0, 360),
    line(kLeft, kTop + kBowl, kLeft, kBottom - kBowl),
    arc(kMid, kTop + kBowl, kBowl, 180, 325),
};

constexpr Stroke kSeven[] = {
    line(kLeft, kTop, kRight, kTop),
    line(kRight, kTop, 118, kBottom),
};

constexpr Stroke kEight[] = {
    arc(kMid, 142, 96, 0, 360),
    arc(kMid, 346, 108, 0, 360),
};

constexpr Stroke kNine[] = {
    arc(kMid, kTop + kBowl, kBowl, 0, 360),
    line(kRight, kTop + kBowl, kRight, kBottom - kBowl),
    arc(kMid, kBottom - kBowl, kBowl, 0, 145),
};

template <int32_t N>
constexpr Glyph glyph(const Stroke (&strokes)[N]) {
  return Glyph{strokes, N};
}

constexpr Glyph kDigits[10] = {glyph(kZero),  glyph(kOne),  glyph(kTwo), glyph(kThree),
                               glyph(kFour),  glyph(kFive), glyph(kSix), glyph(kSeven),
                               glyph(kEight), glyph(kNine)};

}  // namespace

Glyph digit_glyph(int digit) {
  return kDigits[digit < 0 || digit > 9 ? 0 : digit];
}

}  // namespace rls::font
