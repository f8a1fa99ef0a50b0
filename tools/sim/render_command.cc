// rlshape-sim render: writes what the agent sees in one state (84x84 grey, PGM or PNG), the
// 120x90 reference canvas before the resize, or the whole grid as one sheet (RGB PNG).
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "env/digit_renderer.h"
#include "env/grid_nav.h"
#include "runtime/environment.h"
#include "tools/common/files.h"
#include "tools/common/first_person_sheet.h"
#include "tools/common/flags.h"
#include "tools/common/grid_sheet.h"
#include "tools/common/task.h"
#include "tools/sim/commands.h"
#include "tools/sim/image_io.h"

namespace rls::tools::sim {
namespace {

constexpr const char* kUsage =
    "usage: rlshape-sim render [--grid N] --cell K --out FILE      one state's 84x84 image\n"
    "       rlshape-sim render [--grid N] --cell K --canvas --out FILE\n"
    "                                        the 120x90 canvas before the resize\n"
    "       rlshape-sim render [--grid N] --sheet --out FILE.png    the whole grid\n"
    "       rlshape-sim render --task maze|first-person --map FILE|NAME\n"
    "                          (--cell K [--heading N|E|S|W] | --sheet) --out FILE\n"
    "\n"
    "  --task T     grid (default), maze (seen from above) or first-person (seen from inside)\n"
    "  --grid N     grid side, 2..1000 (default 5)\n"
    "  --map M      the maze's map: a map file or a built-in map (rlshape-sim train --help)\n"
    "  --cell K     cell number (y + 1) + x * N, 1..N*N (on a W x H map, (y + 1) + x * H)\n"
    "  --heading H  first-person: the way the agent faces, N, E, S or W (default N)\n"
    "  --wall-tags on|off  first-person: the tags on the wall faces (default on)\n"
    "  --sheet      every cell in one RGB picture, row y = N-1 at the top; start framed in green,\n"
    "               goal (N-2, N-1) in red; grids up to %d (50,000,000 pixels). First-person:\n"
    "               the map with the teacher's route beside every view, 4 headings a cell\n"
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
  const char* grid_text = nullptr;
  const char* task_text = nullptr;
  const char* map_text = nullptr;
  const char* heading_text = nullptr;
  const char* wall_tags_text = nullptr;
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
    const bool takes_value = flag == "--grid" || flag == "--cell" || flag == "--out" ||
                             flag == "--task" || flag == "--map" || flag == "--heading" ||
                             flag == "--wall-tags";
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
      options->grid_text = value;
    } else if (flag == "--task") {
      options->task_text = value;
    } else if (flag == "--map") {
      options->map_text = value;
    } else if (flag == "--heading") {
      options->heading_text = value;
    } else if (flag == "--wall-tags") {
      options->wall_tags_text = value;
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

// The task's sheet, as its picture draws it (tools/common/task_registry.h).
int render_sheet_file(const Options& options, const TaskChoice& choice, const Task& task) {
  SheetImage sheet;
  std::string lines;
  Status status = choice.task->picture->sheet(choice, task, &sheet, &lines);
  if (status.ok()) {
    status =
        write_image({sheet.rgb.data(), sheet.width, sheet.height, PixelFormat::kRgb8}, options.out);
  }
  if (!status.ok()) return fail(status);
  std::printf("wrote %s: %s", options.out.c_str(), lines.c_str());
  return 0;
}

// One cell's 84x84 view (facing --heading where the agent faces a way).
int render_map_view(const Options& options, const TaskChoice& choice, Task& task) {
  const TaskPicture& picture = *choice.task->picture;
  const NavMap& map = choice.map;
  int32_t cell = 0;
  if (!parse_int(options.cell_text, 1, map.cell_count(), &cell)) {
    return usage_error("--cell must be an integer in 1..%d on a %dx%d map, got '%s'",
                       map.cell_count(), map.width, map.height, options.cell_text);
  }
  const int32_t x = (cell - 1) / map.height;
  const int32_t y = (cell - 1) % map.height;
  if (map.blocked(x, y)) {
    return usage_error("--cell %d is (x %d, y %d), a wall of the map: no one stands there", cell, x,
                       y);
  }
  int32_t heading = kHeadingNorth;
  if (options.heading_text != nullptr) {
    const std::string h = options.heading_text;
    heading = h == "N"   ? kHeadingNorth
              : h == "E" ? kHeadingEast
              : h == "S" ? kHeadingSouth
              : h == "W" ? kHeadingWest
                         : -1;
    if (heading < 0) return usage_error("--heading must be N, E, S or W, got '%s'", h.c_str());
  }
  Status status = task.environment().restore_state(picture.cell_state(cell, heading));
  uint8_t frame[kFrameBytes];
  if (status.ok()) {
    task.environment().observe(frame);
    status = write_image({frame, kFrameSide, kFrameSide, PixelFormat::kGray8}, options.out);
  }
  if (!status.ok()) return fail(status);
  std::printf("wrote %s: cell %d = (x %d, y %d)%s%s of the %s, 84x84 grey\n", options.out.c_str(),
              cell, x, y, picture.headings ? " facing " : "",
              picture.headings ? options.heading_text == nullptr ? "N" : options.heading_text : "",
              task_description(choice).c_str());
  return 0;
}

// A task on a map (the maze, the first-person maze): one view, or the sheet.
int render_map_task(const Options& options) {
  std::vector<std::string> args = {"render", "--task", options.task_text};
  if (options.grid_text != nullptr) args.insert(args.end(), {"--grid", options.grid_text});
  if (options.map_text != nullptr) args.insert(args.end(), {"--map", options.map_text});
  if (options.wall_tags_text != nullptr) {
    args.insert(args.end(), {"--wall-tags", options.wall_tags_text});
  }
  std::vector<char*> argv;
  for (std::string& arg : args)
    argv.push_back(arg.data());
  Flags flags("rlshape-sim render", task_flag_specs());
  TaskChoice choice;
  if (!flags.parse(static_cast<int>(argv.size()), argv.data()) ||
      !read_task_choice(flags, &choice)) {
    return 2;
  }
  if (options.canvas) return usage_error("--canvas is the grid's digit canvas, not a maze's");
  if (options.heading_text != nullptr && !choice.task->picture->headings) {
    return usage_error("--heading is for --task %s", task_names([](const TaskDescriptor& t) {
                                                       return t.picture != nullptr &&
                                                              t.picture->headings;
                                                     }).c_str());
  }
  auto task = std::make_unique<Task>();
  const Status status = task->create(choice);
  if (!status.ok()) return fail(status);
  if (!options.sheet) return render_map_view(options, choice, *task);
  if (!has_png_extension(options.out)) {
    return usage_error("--sheet is an RGB picture: --out must end in .png, got '%s'",
                       options.out.c_str());
  }
  return render_sheet_file(options, choice, *task);
}

// The tasks render draws (their descriptors' pictures); -1 to go on, or 2 after one line naming a
// --task it does not: one whose states cannot be chosen (an external program's: there is no state
// to draw) or one without a picture (a registered task that gives none).
int refuse_undrawn_task(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) return -1;
  }
  for (int i = 1; i < argc; ++i) {
    std::string name;
    if (std::strcmp(argv[i], "--task") == 0 && i + 1 < argc) {
      name = argv[i + 1];
    } else if (std::strncmp(argv[i], "--task=", 7) == 0) {
      name = argv[i] + 7;
    } else {
      continue;
    }
    const TaskDescriptor* task = find_task(name);
    if (task == nullptr) {
      return usage_error("--task '%s' is not one of %s", name.c_str(), task_choices().c_str());
    }
    if (!task->states_can_be_chosen) {
      return usage_error(
          "--task %s: its states cannot be chosen, so render has none to draw; `rlshape-sim "
          "record --task %s` writes the frames it shows (frames.npy)",
          task->name, task->name);
    }
    if (task->picture == nullptr) {
      return usage_error(
          "--task %s: render draws the %s tasks only", task->name,
          task_names([](const TaskDescriptor& t) { return t.picture != nullptr; }).c_str());
    }
    return -1;
  }
  return -1;
}

}  // namespace

int render_main(int argc, char** argv) {
  // The task first, whatever its flags: a task render does not draw is refused before them.
  const int refused = refuse_undrawn_task(argc, argv);
  if (refused >= 0) return refused;
  Options options;
  const int parsed = parse_options(argc, argv, &options);
  if (parsed >= 0) return parsed;

  if (options.sheet == (options.cell_text != nullptr)) {
    return usage_error("give exactly one of --cell K or --sheet (see --help)");
  }
  if (options.out.empty()) return usage_error("--out FILE is required");
  if (options.task_text != nullptr && std::strcmp(options.task_text, "grid") != 0) {
    return render_map_task(options);
  }
  if (options.map_text != nullptr || options.heading_text != nullptr ||
      options.wall_tags_text != nullptr) {
    return usage_error("%s is for --task maze|first-person, not the grid",
                       options.map_text != nullptr       ? "--map"
                       : options.heading_text != nullptr ? "--heading"
                                                         : "--wall-tags");
  }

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

}  // namespace rls::tools::sim
