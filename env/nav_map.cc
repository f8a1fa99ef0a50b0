#include "env/nav_map.h"

#include <cstdio>

namespace rls {
namespace {

bool start_character(char c, int32_t* heading) {
  switch (c) {
    case 'S':
    case '^':
      *heading = kHeadingNorth;
      return true;
    case '>':
      *heading = kHeadingEast;
      return true;
    case 'v':
      *heading = kHeadingSouth;
      return true;
    case '<':
      *heading = kHeadingWest;
      return true;
    default:
      return false;
  }
}

Status at(MapTextPlace* place, int32_t line, int32_t column, Status status) {
  if (place != nullptr) {
    place->line = line;
    place->column = column;
  }
  return status;
}

// A character as the error shows it: itself when printable, else its hex code.
struct Shown {
  char text[8];
};
Shown shown(char c) {
  Shown s;
  const auto byte = static_cast<unsigned char>(c);
  if (byte >= 0x21 && byte < 0x7f) {
    std::snprintf(s.text, sizeof s.text, "'%c'", c);
  } else {
    std::snprintf(s.text, sizeof s.text, "0x%02x", byte);
  }
  return s;
}

}  // namespace

int32_t NavMap::free_cell_count() const {
  int32_t count = 0;
  for (int32_t i = 0; i < cell_count(); ++i)
    count += walls[i] == 0 ? 1 : 0;
  return count;
}

int32_t nav_map_floor_distance(const NavMap& map) {
  // A queue of cell indices over a fixed array: each cell enters at most once.
  int16_t queue[NavMap::kMaxCells];
  int32_t distance[NavMap::kMaxCells];
  const int32_t cells = map.cell_count();
  if (cells <= 0 || cells > NavMap::kMaxCells) return -1;
  for (int32_t i = 0; i < cells; ++i)
    distance[i] = -1;
  int32_t head = 0;
  int32_t tail = 0;
  const int32_t start = map.cell_index(map.start_x, map.start_y);
  distance[start] = 0;
  queue[tail++] = static_cast<int16_t>(start);
  while (head < tail) {
    const int32_t cell = queue[head++];
    const int32_t x = cell / map.height;
    const int32_t y = cell % map.height;
    if (x == map.goal_x && y == map.goal_y) return distance[cell];
    for (int32_t heading = 0; heading < kHeadingCount; ++heading) {
      int32_t nx = 0;
      int32_t ny = 0;
      step_along(heading, x, y, &nx, &ny);
      if (map.blocked(nx, ny)) continue;
      const int32_t next = map.cell_index(nx, ny);
      if (distance[next] >= 0) continue;
      distance[next] = distance[cell] + 1;
      queue[tail++] = static_cast<int16_t>(next);
    }
  }
  return -1;
}

namespace {

// Before any row is read: the arguments, the size, and whether this is text at all.
Status check_map_bytes(const char* text, size_t bytes, const NavMap* out) {
  if (out == nullptr || (text == nullptr && bytes > 0)) {
    return Status::Error(StatusCode::kInvalidArgument, "map: null text or output");
  }
  if (bytes > NavMap::kMaxTextBytes) {
    return Status::Error(StatusCode::kOutOfRange,
                         "the map text is %s bytes, more than a %dx%d map can take (%s)",
                         grouped(bytes).text, NavMap::kMaxSide, NavMap::kMaxSide,
                         grouped(NavMap::kMaxTextBytes).text);
  }
  // Binary first: a NUL or a byte outside 7-bit ASCII means this is not a text file at all, which
  // says more than the first odd character would.
  for (size_t i = 0; i < bytes; ++i) {
    const auto byte = static_cast<unsigned char>(text[i]);
    if (byte == 0 || byte >= 0x80) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "not a text file: byte %zu is 0x%02x (a map is text: # . G S ^ > v <)",
                           i, byte);
    }
  }
  if (bytes == 0) return Status::Error(StatusCode::kInvalidArgument, "the map is empty");
  return Status::Ok();
}

// Blank lines ("\n" or "\r\n") after the last row are allowed; one with anything after it is not.
bool only_line_ends_from(const char* text, size_t begin, size_t bytes) {
  for (size_t i = begin; i < bytes; ++i) {
    const bool ends_line =
        text[i] == '\n' || (text[i] == '\r' && i + 1 < bytes && text[i + 1] == '\n');
    if (!ends_line) return false;
  }
  return true;
}

// The rows as read so far, top first: y is known only once the row count is, so cells are
// stored by row (row * kMaxSide + column) and moved into place at the end.
struct MapRows {
  NavMap map;
  int32_t rows = 0;
  int32_t width = -1;
  int32_t starts = 0;
  int32_t goals = 0;
  MapTextPlace first_start;
  MapTextPlace first_goal;
  uint8_t by_row[NavMap::kMaxCells] = {};
};

// One character of row `rows.rows` (1-based `line`), at 0-based `column`.
Status read_map_cell(char c, int32_t line, int32_t column, MapRows& rows, MapTextPlace* place) {
  NavMap& map = rows.map;
  int32_t heading = 0;
  uint8_t wall = 0;
  if (c == '#') {
    wall = 1;
  } else if (c == '.') {
  } else if (c == 'G') {
    if (rows.goals++ == 0) {
      rows.first_goal = {line, column + 1};
      map.goal_x = column;
      map.goal_y = rows.rows;  // a row for now: turned into y at the end
    } else {
      return at(place, line, column + 1,
                Status::Error(StatusCode::kInvalidArgument,
                              "two goals (G): line %d, column %d and line %d, column %d",
                              rows.first_goal.line, rows.first_goal.column, line, column + 1));
    }
  } else if (start_character(c, &heading)) {
    if (rows.starts++ == 0) {
      rows.first_start = {line, column + 1};
      map.start_x = column;
      map.start_y = rows.rows;
      map.start_heading = heading;
    } else {
      return at(place, line, column + 1,
                Status::Error(StatusCode::kInvalidArgument,
                              "two starts (S ^ > v <): line %d, column %d and line %d, "
                              "column %d",
                              rows.first_start.line, rows.first_start.column, line, column + 1));
    }
  } else {
    return at(place, line, column + 1,
              Status::Error(StatusCode::kInvalidArgument,
                            "character %s is not one of # . G S ^ > v <", shown(c).text));
  }
  rows.by_row[rows.rows * NavMap::kMaxSide + column] = wall;
  return Status::Ok();
}

// One non-empty row of `length` characters at `row_text`: its width against the first row's,
// the row count, then its characters.
Status read_map_row(const char* row_text, int32_t length, int32_t line, MapRows& rows,
                    MapTextPlace* place) {
  if (rows.width < 0) {
    rows.width = length;
    if (rows.width > NavMap::kMaxSide) {
      return at(place, line, NavMap::kMaxSide + 1,
                Status::Error(StatusCode::kOutOfRange, "the map is %d columns wide, more than %d",
                              rows.width, NavMap::kMaxSide));
    }
  } else if (length != rows.width) {
    return at(place, line, (length < rows.width ? length : rows.width) + 1,
              Status::Error(StatusCode::kInvalidArgument,
                            "line %d has %d characters, line 1 has %d (ragged rows: every row "
                            "of the map has the same length)",
                            line, length, rows.width));
  }
  if (rows.rows >= NavMap::kMaxSide) {
    return at(
        place, line, 1,
        Status::Error(StatusCode::kOutOfRange, "the map has more than %d rows", NavMap::kMaxSide));
  }
  for (int32_t column = 0; column < length; ++column)
    RLS_RETURN_IF_ERROR(read_map_cell(row_text[column], line, column, rows, place));
  ++rows.rows;
  return Status::Ok();
}

// Every row, line by line; stops at the end of the text or at the blank lines that may end it.
Status read_map_rows(const char* text, size_t bytes, MapRows& rows, MapTextPlace* place) {
  int32_t line = 0;
  size_t line_start = 0;
  while (line_start < bytes) {
    size_t line_end = line_start;
    while (line_end < bytes && text[line_end] != '\n')
      ++line_end;
    size_t content_end = line_end;
    // "\r\n" ends a line as "\n" does; a '\r' anywhere else is a bad character.
    if (line_end < bytes && content_end > line_start && text[content_end - 1] == '\r') {
      --content_end;
    }
    ++line;
    const int32_t length = static_cast<int32_t>(content_end - line_start);
    if (length == 0) {
      if (only_line_ends_from(text, line_start, bytes)) break;
      return at(place, line, 1,
                Status::Error(StatusCode::kInvalidArgument,
                              "line %d is empty (the map's rows follow one another)", line));
    }
    RLS_RETURN_IF_ERROR(read_map_row(text + line_start, length, line, rows, place));
    line_start = line_end + 1;
  }
  return Status::Ok();
}

// After the last row: the size, one start and one goal, the rows turned into y (bottom first),
// and the goal reachable.
Status finish_map(MapRows& rows, MapTextPlace* place) {
  NavMap& map = rows.map;
  const int32_t height = rows.rows;
  const int32_t width = rows.width;
  if (height == 0) return Status::Error(StatusCode::kInvalidArgument, "the map is empty");
  if (height < NavMap::kMinSide || width < NavMap::kMinSide) {
    return Status::Error(StatusCode::kOutOfRange,
                         "the map is %d x %d (columns x rows); each side must be %d..%d", width,
                         height, NavMap::kMinSide, NavMap::kMaxSide);
  }
  if (rows.starts == 0) {
    return Status::Error(StatusCode::kInvalidArgument, "no start (S, or ^ > v < for its heading)");
  }
  if (rows.goals == 0) return Status::Error(StatusCode::kInvalidArgument, "no goal (G)");
  map.width = width;
  map.height = height;
  for (int32_t row = 0; row < height; ++row) {
    for (int32_t x = 0; x < width; ++x) {
      map.walls[map.cell_index(x, height - 1 - row)] = rows.by_row[row * NavMap::kMaxSide + x];
    }
  }
  map.goal_y = height - 1 - map.goal_y;
  map.start_y = height - 1 - map.start_y;
  if (nav_map_floor_distance(map) < 0) {
    return at(place, rows.first_goal.line, rows.first_goal.column,
              Status::Error(StatusCode::kInvalidArgument,
                            "the goal cannot be reached from the start (line %d, column %d)",
                            rows.first_start.line, rows.first_start.column));
  }
  return Status::Ok();
}

}  // namespace

Status parse_nav_map(const char* text, size_t bytes, NavMap* out, MapTextPlace* place) {
  if (place != nullptr) *place = MapTextPlace{};
  RLS_RETURN_IF_ERROR(check_map_bytes(text, bytes, out));
  MapRows rows;
  RLS_RETURN_IF_ERROR(read_map_rows(text, bytes, rows, place));
  RLS_RETURN_IF_ERROR(finish_map(rows, place));
  *out = rows.map;
  return Status::Ok();
}

void format_map_error(const char* name, const MapTextPlace& place, const Status& status, char* text,
                      size_t capacity) {
  if (capacity == 0) return;
  if (place.line > 0) {
    std::snprintf(text, capacity, "%s:%d:%d: %s", name, static_cast<int>(place.line),
                  static_cast<int>(place.column), status.message());
  } else {
    std::snprintf(text, capacity, "%s: %s", name, status.message());
  }
}

Status write_nav_map(const NavMap& map, char* text, size_t capacity, size_t* length) {
  const size_t needed = static_cast<size_t>(map.width + 1) * static_cast<size_t>(map.height) + 1;
  if (text == nullptr || length == nullptr || capacity < needed) {
    return Status::Error(StatusCode::kOutOfMemory, "map text: need %zu bytes, have %zu", needed,
                         text == nullptr ? size_t{0} : capacity);
  }
  static const char kStart[kHeadingCount] = {'^', '>', 'v', '<'};
  size_t n = 0;
  for (int32_t y = map.height - 1; y >= 0; --y) {
    for (int32_t x = 0; x < map.width; ++x) {
      char c = map.walls[map.cell_index(x, y)] != 0 ? '#' : '.';
      if (x == map.goal_x && y == map.goal_y) c = 'G';
      if (x == map.start_x && y == map.start_y) c = kStart[map.start_heading & 3];
      text[n++] = c;
    }
    text[n++] = '\n';
  }
  text[n] = '\0';
  *length = n;
  return Status::Ok();
}

}  // namespace rls
