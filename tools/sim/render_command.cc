// rlshape-sim render: writes what the agent sees in one state (84x84 grey, PGM or PNG), the
// 120x90 reference canvas before the resize, or the whole grid as one sheet (RGB PNG).
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "env/digit_renderer.h"
#include "env/grid_nav.h"
#include "runtime/environment.h"
#include "tools/common/files.h"
#include "tools/sim/commands.h"
#include "tools/sim/grid_sheet.h"
#include "tools/sim/image_io.h"

namespace rls::sim {
namespace {

constexpr const char* kUsage =
    "usage: rlshape-sim render [--grid N] --cell K --out FILE      one state's 84x84 image\n"
    "       rlshape-sim render [--grid N] --cell K --canvas --out FILE\n"
    "                                        the 120x90 canvas before the resize\n"
    "       rlshape-sim render [--grid N] --sheet --out FILE.png    the whole grid\n"
    "\n"
    "  --grid N     grid side, 2..1000 (default 5)\n"
    "  --cell K     cell number (y + 1) + x * N, 1..N*N\n"
    "  --sheet      every cell in one RGB picture, row y = N-1 at the top; start framed in green,\n"
    "               goal (N-2, N-1) in red; grids up to %d (50,000,000 pixels)\n"
    "  --canvas     with --cell: the reference canvas instead of the 84x84 observation\n"
    "  --out FILE   binary PGM (P5), or PNG when FILE ends in .png; written to FILE.tmp first\n"
    "               and renamed, so FILE is never left half written\n";

void print_usage(std::FILE* out) {
  std::fprintf(out, kUsage, max_sheet_grid_size());
}

// One line on stderr naming the flag and what it allows; exit code 2 (bad usage).
#if defined(__GNUC__)
__attribute__((format(printf, 1, 2)))
#endif
int usage_error(const char* format, ...) {
  std::fprintf(stderr, "rlshape-sim render: ");
  va_list args;
  va_start(args, format);
  std::vfprintf(stderr, format, args);
  va_end(args);
  std::fprintf(stderr, "\n");
  return 2;
}

bool parse_int(const char* text, long minimum, long maximum, int32_t* out) {
  if (text == nullptr || *text == '\0') return false;
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(text, &end, 10);
  if (errno != 0 || *end != '\0' || value < minimum || value > maximum) return false;
  *out = static_cast<int32_t>(value);
  return true;
}

struct Options {
  int32_t grid = 5;
  const char* cell_text = nullptr;
  bool sheet = false;
  bool canvas = false;
  std::string out;
};

// Returns -1 to go on, or the exit code.
int parse_options(int argc, char** argv, Options* options) {
  for (int i = 1; i < argc; ++i) {
    std::string flag = argv[i];
    const char* value = nullptr;
    const size_t equals = flag.find('=');
    if (flag.rfind("--", 0) == 0 && equals != std::string::npos) {
      value = argv[i] + equals + 1;
      flag.resize(equals);
    }
    const bool takes_value = flag == "--grid" || flag == "--cell" || flag == "--out";
    if (takes_value && value == nullptr) {
      if (i + 1 >= argc) return usage_error("%s needs a value", flag.c_str());
      value = argv[++i];
    }
    if (flag == "--help" || flag == "-h") {
      print_usage(stdout);
      return 0;
    } else if (flag == "--grid") {
      if (!parse_int(value, GridConfig::kMinSize, GridConfig::kMaxSize, &options->grid)) {
        return usage_error("--grid must be an integer in 2..1000, got '%s'", value);
      }
    } else if (flag == "--cell") {
      options->cell_text = value;  // its range depends on --grid, which may come later
    } else if (flag == "--out") {
      if (*value == '\0') return usage_error("--out needs a file name");
      options->out = value;
    } else if (flag == "--sheet" && value == nullptr) {
      options->sheet = true;
    } else if (flag == "--canvas" && value == nullptr) {
      options->canvas = true;
    } else {
      return usage_error("unknown option '%s' (see --help)", argv[i]);
    }
  }
  return -1;
}

Status write_image(const ImageView& image, const std::string& path) {
  std::vector<uint8_t> bytes;
  if (has_png_extension(path)) {
    RLS_RETURN_IF_ERROR(encode_png(image, &bytes));
  } else {
    RLS_RETURN_IF_ERROR(encode_pgm(image, &bytes));
  }
  return write_file_atomically(path, bytes);
}

int fail(const Status& status) {
  std::fprintf(stderr, "rlshape-sim render: %s\n", status.message());
  return 1;
}

}  // namespace

int render_main(int argc, char** argv) {
  Options options;
  const int parsed = parse_options(argc, argv, &options);
  if (parsed >= 0) return parsed;

  if (options.sheet == (options.cell_text != nullptr)) {
    return usage_error("give exactly one of --cell K or --sheet (see --help)");
  }
  if (options.out.empty()) return usage_error("--out FILE is required");

  GridNav grid;
  const Status created = GridNav::create(GridConfig::paper(options.grid), &grid);
  if (!created.ok()) return usage_error("--grid: %s", created.message());

  if (options.sheet) {
    if (options.canvas) return usage_error("--canvas goes with --cell, not --sheet");
    if (!has_png_extension(options.out)) {
      return usage_error("--sheet is an RGB picture: --out must end in .png, got '%s'",
                         options.out.c_str());
    }
    if (options.grid > max_sheet_grid_size()) {
      return usage_error(
          "--grid with --sheet must be in 2..%d (the sheet would exceed 50,000,000 "
          "pixels), got %d",
          max_sheet_grid_size(), options.grid);
    }
    std::vector<uint8_t> rgb;
    int side = 0;
    Status status = render_grid_sheet(grid, &rgb, &side);
    if (status.ok()) {
      status = write_image({rgb.data(), side, side, PixelFormat::kRgb8}, options.out);
    }
    if (!status.ok()) return fail(status);
    std::printf("wrote %s: %dx%d grid sheet, %dx%d RGB, start green, goal red\n",
                options.out.c_str(), options.grid, options.grid, side, side);
    return 0;
  }

  int32_t cell = 0;
  if (!parse_int(options.cell_text, 1, grid.cell_count(), &cell)) {
    return usage_error("--cell must be an integer in 1..%d on a %dx%d grid, got '%s'",
                       grid.cell_count(), options.grid, options.grid, options.cell_text);
  }
  int32_t x = 0, y = 0;
  const Status position = grid.cell_position(cell, &x, &y);
  if (!position.ok()) return fail(position);

  Status status;
  if (options.canvas) {
    std::vector<uint8_t> canvas(size_t(kCanvasWidth) * kCanvasHeight);
    for (int row = 0; row < kCanvasHeight; ++row) {
      for (int col = 0; col < kCanvasWidth; ++col) {
        canvas[size_t(row) * kCanvasWidth + col] =
            reference_canvas_pixel(static_cast<uint32_t>(cell), col, row);
      }
    }
    status =
        write_image({canvas.data(), kCanvasWidth, kCanvasHeight, PixelFormat::kGray8}, options.out);
  } else {
    uint8_t frame[kFrameBytes];
    render_cell_number(static_cast<uint32_t>(cell), frame);
    status = write_image({frame, kFrameSide, kFrameSide, PixelFormat::kGray8}, options.out);
  }
  if (!status.ok()) return fail(status);
  std::printf("wrote %s: cell %d = (x %d, y %d) of the %dx%d grid, %s grey\n", options.out.c_str(),
              cell, x, y, options.grid, options.grid, options.canvas ? "120x90" : "84x84");
  return 0;
}

}  // namespace rls::sim
