// Draws a grid cell's number the way the reference observes a state: dark bold digits (ink 0) on
// white (255), 50 px tall on a 120 x 90 canvas with the top at y = 10, bilinearly resized to 84 x
// 84 without keeping the aspect ratio. Numbers too wide for the canvas are shrunk (and centred on
// the 50 px band) so that every number up to 1,000,000 stays whole.
//
// The canvas is never stored: its pixels are computed two rows at a time while they are sampled, so
// a render needs under 0.5 KB of stack, no heap and no scratch. Integer arithmetic only, so the
// host and the firmware produce the same bytes.
#pragma once

#include <cstdint>

namespace rls {

constexpr int kCanvasWidth = 120;
constexpr int kCanvasHeight = 90;

// Writes kFrameBytes (84 * 84, row-major) into frame.
void render_cell_number(uint32_t number, uint8_t* frame);

// One pixel of the 120 x 90 reference canvas (before the resize), for tools and tests that want
// to see what the resize starts from. x in 0..119, y in 0..89.
uint8_t reference_canvas_pixel(uint32_t number, int x, int y);

}  // namespace rls
