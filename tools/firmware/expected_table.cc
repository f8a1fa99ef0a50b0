// rlshape-firmware-table WEIGHTS.rlsw [--out HEADER]: what the host's inference makes of a weight
// file on every state of the paper's grid (5x5 unless --grid N), as the C++ header the firmware
// compiles in: the CRC of each rendered frame, the greedy action, and the payload CRC of the file
// so the firmware can tell that the table belongs to the weights it holds, and the arena bytes
// the host's plan of the file asks for (the firmware's static arena is exactly that big).
// A file of K > 1 frames of history has no action for a state alone: its table is a walk instead
// (the teacher's route, then --walk-steps steps of the exporter's seeded random walk,
// tools/common/task_stacks.h), each step's cell, whether it starts an episode, and the greedy
// action the host's network takes there through its own history.
// --task first-person --map FILE|NAME [--wall-tags on|off] (tools/common/task.h's flags, as
// rlshape-sim train takes them): the first-person task instead, always as a walk (at any K), each
// step's state (1 + cell index * 4 + heading) and frame CRC; the header also carries the map's
// text, so the firmware, which reads no files, builds the map into its flash when compiled.
// Exit codes: 0 written, 1 bad file or failed run (one line on stderr), 2 bad usage.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "env/builtin_maps.h"
#include "env/grid_nav.h"
#include "models/inference_network.h"
#include "runtime/arena.h"
#include "runtime/crc32.h"
#include "runtime/environment.h"
#include "runtime/plan.h"
#include "runtime/weight_file.h"
#include "tools/common/flags.h"
#include "tools/common/task.h"
#include "tools/common/task_stacks.h"

namespace {

constexpr const char* kUsage =
    "usage: rlshape-firmware-table WEIGHTS.rlsw [--task grid|first-person] [--grid N | --map "
    "FILE|NAME] [--wall-tags on|off] [--walk-steps N] [--out HEADER]";

int fail(const std::string& message) {
  std::fprintf(stderr, "rlshape-firmware-table: %s\n", message.c_str());
  return 1;
}

// 64-byte aligned copy of a file: the reader wants 4, the arena plan assumes 64.
struct AlignedBytes {
  std::vector<uint8_t> storage;
  uint8_t* data = nullptr;
  size_t size = 0;
  void assign(const std::vector<uint8_t>& bytes) {
    storage.assign(bytes.size() + 64, 0);
    const uintptr_t raw = reinterpret_cast<uintptr_t>(storage.data());
    data = storage.data() + ((64 - raw % 64) % 64);
    std::memcpy(data, bytes.data(), bytes.size());
    size = bytes.size();
  }
};

// "dir/name.map" -> "name.map".
std::string base_name(const std::string& path) {
  return path.substr(path.find_last_of('/') + 1);
}

// The map text as a C++ string literal, one row a line.
std::string quoted_lines(const std::string& text) {
  std::string out;
  std::string line = "    \"";
  for (const char c : text) {
    if (c == '\n') {
      out += line + "\\n\"\n";
      line = "    \"";
    } else if (c == '\r') {
      line += "\\r";
    } else if (c == '"' || c == '\\') {
      line += std::string("\\") + c;
    } else {
      line += c;
    }
  }
  if (line.size() > 5) out += line + "\"\n";
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  // WEIGHTS is the one positional argument; the flags are tools/common/flags.h's (--name value or
  // --name=value), the task's as rlshape-sim train takes them.
  std::vector<rls::sim::FlagSpec> specs = rls::sim::task_flag_specs();
  specs.push_back({"walk-steps", "N",
                   "random steps of the walk after the teacher's route (K > 1 or first-person; "
                   "1..10000, default 50)"});
  specs.push_back({"out", "HEADER", "the header to write (default: stdout)"});
  rls::sim::Flags flags("rlshape-firmware-table", specs);
  std::string weights_path;
  std::vector<char*> flag_args = {argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.size() > 2 && arg.compare(0, 2, "--") == 0) {
      flag_args.push_back(argv[i]);
      // A flag of a value given apart ("--out FILE") takes the next argument with it.
      const std::string name = arg.substr(2);
      for (const rls::sim::FlagSpec& spec : specs) {
        if (name == spec.name && spec.value != nullptr && i + 1 < argc) {
          flag_args.push_back(argv[++i]);
          break;
        }
      }
    } else if (!arg.empty() && arg[0] != '-' && weights_path.empty()) {
      weights_path = arg;
    } else {
      std::fprintf(stderr, "%s\n", kUsage);
      return 2;
    }
  }
  if (!flags.parse(static_cast<int>(flag_args.size()), flag_args.data())) return 2;
  if (flags.help_requested()) {
    flags.print_help(stdout, kUsage + 7,
                     "Writes the table of greedy actions the Cortex-M firmware checks itself "
                     "against (tools/firmware).");
    return 0;
  }
  rls::sim::TaskChoice choice;
  if (!rls::sim::read_task_choice(flags, &choice)) return 2;
  const bool first_person = choice.kind == rls::sim::TaskKind::kFirstPerson;
  if (choice.kind == rls::sim::TaskKind::kMaze) {
    flags.error("task", "maze: the firmware renders the grid and the first-person task");
    return 2;
  }
  const int grid_size = choice.grid.size;
  int64_t walk_steps = 50;
  if (!flags.integer("walk-steps", 1, 10000, 50, &walk_steps)) return 2;
  const std::string out_path = flags.text("out", "");
  if (weights_path.empty() || grid_size < rls::GridConfig::kMinSize || grid_size > 100) {
    std::fprintf(stderr, "%s\n", kUsage);
    return 2;
  }
  // The map's text, which the header carries: a built-in map's own, or the file's bytes.
  std::string map_text;
  if (first_person) {
    if (const rls::BuiltinMap* builtin = rls::find_builtin_map(choice.map_source.c_str())) {
      map_text = builtin->text;
    } else {
      std::ifstream map_in(choice.map_source, std::ios::binary);
      map_text.assign((std::istreambuf_iterator<char>(map_in)), std::istreambuf_iterator<char>());
    }
    if (rls::crc32(map_text.data(), map_text.size()) != choice.map_crc32) {
      return fail(choice.map_source + ": changed while read");
    }
  }

  std::ifstream in(weights_path, std::ios::binary);
  if (!in) return fail(weights_path + ": cannot open");
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  AlignedBytes file_bytes;
  file_bytes.assign(bytes);

  rls::WeightFile file;
  rls::Status status = rls::WeightFile::open(file_bytes.data, file_bytes.size, &file);
  if (!status.ok()) return fail(weights_path + ": " + status.message());
  rls::Plan plan;
  rls::models::InferenceNetwork::plan(file, "q", plan);
  if (!plan.status().ok()) return fail(plan.status().message());
  AlignedBytes arena_bytes;
  arena_bytes.assign(std::vector<uint8_t>(plan.total_bytes()));
  rls::Arena arena(arena_bytes.data, arena_bytes.size);
  rls::models::InferenceNetwork q;
  status = q.bind(file, "q", arena);
  if (!status.ok()) return fail(status.message());

  rls::GridNav grid;
  status = rls::GridNav::create(rls::GridConfig::paper(grid_size), &grid);
  if (!status.ok()) return fail(status.message());
  // The first-person task lists no cells: its frames are the walk's.
  const int cells = first_person ? 0 : grid.cell_count();
  std::vector<uint32_t> frame_crc(cells);
  std::vector<int> action(cells);
  std::vector<float> values(q.actions());
  uint8_t frame[rls::kFrameBytes];
  for (int y = 0; y < (first_person ? 0 : grid_size); ++y) {
    for (int x = 0; x < grid_size; ++x) {
      status = grid.place(x, y);
      if (!status.ok()) return fail(status.message());
      const int index = grid.state_id() - 1;
      grid.observe(frame);
      frame_crc[index] = rls::crc32(frame, sizeof(frame));
      // One frame alone is an input only at K = 1; at K > 1 the walk below gives the actions.
      if (q.history() > 1) continue;
      status = q.forward(frame, values.data());
      if (!status.ok()) return fail(status.message());
      action[index] = rls::models::InferenceNetwork::greedy(values.data(), q.actions());
    }
  }
  rls::exporter::TaskWalk walk;
  std::vector<int> walk_action;
  const bool walks = q.history() > 1 || first_person;
  if (walks) {
    status = rls::exporter::walk_task_choice(choice, static_cast<int>(walk_steps),
                                             rls::exporter::kRandomWalkSeed, &walk);
    if (!status.ok()) return fail(status.message());
    for (int s = 0; s < walk.steps(); ++s) {
      status = q.forward(walk.frames.data() + static_cast<size_t>(s) * rls::kFrameBytes,
                         walk.episode_start[static_cast<size_t>(s)] != 0, values.data());
      if (!status.ok()) return fail(status.message());
      walk_action.push_back(rls::models::InferenceNetwork::greedy(values.data(), q.actions()));
    }
  }

  std::string text;
  char line[160];
  const std::string base = weights_path.substr(weights_path.find_last_of('/') + 1);
  text += "// Generated by rlshape-firmware-table from " + base +
          "; do not edit.\n// Regenerate with tools/firmware/weights/regenerate.sh.\n";
  text += "#pragma once\n\n#include <cstdint>\n\nnamespace rls::firmware::expected {\n\n";
  if (first_person) {
    const bool builtin = rls::find_builtin_map(choice.map_source.c_str()) != nullptr;
    const std::string name = builtin ? choice.map_source : base_name(choice.map_source);
    text += "// The task: first-person on " + name + " (" + std::to_string(choice.map.width) + "x" +
            std::to_string(choice.map.height) + "), " +
            (choice.wall_tags ? "wall tags" : "plain walls") +
            ". The map's text (env/nav_map.h), which the\n// firmware builds into its flash when "
            "compiled; a built-in map's is checked against env/'s own.\n";
    text += "constexpr const char kMapName[] = \"" + name + "\";\n";
    text += std::string("constexpr bool kMapBuiltin = ") + (builtin ? "true" : "false") + ";\n";
    std::string rows = quoted_lines(map_text);
    if (!rows.empty()) rows.pop_back();  // the last row's newline: the ';' ends it
    text += "constexpr const char kMapText[] =\n" + rows + ";\n";
    std::snprintf(line, sizeof(line),
                  "constexpr uint32_t kMapCrc32 = 0x%08x;\nconstexpr int kMapWidth = %d;\n"
                  "constexpr int kMapHeight = %d;\nconstexpr bool kWallTags = %s;\n",
                  static_cast<unsigned>(choice.map_crc32), static_cast<int>(choice.map.width),
                  static_cast<int>(choice.map.height), choice.wall_tags ? "true" : "false");
    text += line;
    std::snprintf(line, sizeof(line), "constexpr int kActions = %d;\n", q.actions());
  } else {
    std::snprintf(line, sizeof(line),
                  "constexpr int kGridSize = %d;\nconstexpr int kActions = %d;\n", grid_size,
                  q.actions());
  }
  text += line;
  if (first_person) {
    std::snprintf(line, sizeof(line),
                  "// Frames of history (the file's header): Q sees the last %d; the table is a "
                  "walk.\nconstexpr int kHistory = %d;\n",
                  q.history(), q.history());
    text += line;
  } else if (q.history() > 1) {
    std::snprintf(line, sizeof(line),
                  "// Frames of history (the file's header): Q sees the last %d, so the table is a "
                  "walk.\nconstexpr int kHistory = %d;\n",
                  q.history(), q.history());
    text += line;
  }
  std::snprintf(line, sizeof(line),
                "// The file's payload CRC32 (header field): ties this table to the weights.\n"
                "constexpr uint32_t kWeightsPayloadCrc = 0x%08x;\n\n",
                static_cast<unsigned>(file.header().payload_crc));
  text += line;
  std::snprintf(line, sizeof(line),
                "// The int8 network's arena at batch 1, as InferenceNetwork::plan gives it.\n"
                "constexpr unsigned kArenaBytes = %zu;\n\n",
                plan.total_bytes());
  text += line;
  auto crc_list = [&text, &line](const char* name, int size, auto value) {
    text += std::string("constexpr uint32_t ") + name + "[" + std::to_string(size) + "] = {";
    for (int i = 0; i < size; ++i) {
      std::snprintf(line, sizeof(line), "%s0x%08x,", i % 6 == 0 ? "\n    " : " ",
                    static_cast<unsigned>(value(i)));
      text += line;
    }
    text += "\n};\n";
  };
  if (!first_person) {
    text += "// Indexed by cell number - 1 (number = (y + 1) + x * N, env/grid_nav.h).\n";
    crc_list("kFrameCrc", cells, [&frame_crc](int i) { return frame_crc[static_cast<size_t>(i)]; });
  }
  if (!walks) {
    text += "constexpr uint8_t kGreedyAction[" + std::to_string(cells) + "] = {";
    for (int i = 0; i < cells; ++i) {
      text += (i % 25 == 0 ? "\n    " : " ") + std::to_string(action[i]) + ",";
    }
    text += "\n};\n";
  } else {
    // Cell numbers up to 10,000 (--grid 100), first-person states up to 16,385: 16 bits.
    const std::string n = std::to_string(walk.steps());
    if (first_person) {
      text +=
          "// The walk: the teacher's route from the start, then the exporter's seeded random "
          "walk\n// (tools/common/task_stacks.h). Each step's state (1 + (x * height + y) * 4 + "
          "heading,\n// env/first_person_maze.h), whether it starts an episode (the frame fills "
          "the history),\n// the host's greedy action there and the CRC32 of the frame.\n";
    } else {
      text +=
          "\n// The walk: the teacher's route from the start, then the exporter's seeded random "
          "walk\n// (tools/common/task_stacks.h). Each step's cell, whether it starts an "
          "episode (the frame\n// fills the history) and the host's greedy action there.\n";
    }
    text += "constexpr int kRouteSteps = " + std::to_string(walk.route_steps) + ";\n";
    text += "constexpr int kWalkSteps = " + n + ";\n";
    auto list = [&text](const char* type, const char* name, const std::string& count, int size,
                        auto value) {
      text += std::string("constexpr ") + type + " " + name + "[" + count + "] = {";
      for (int i = 0; i < size; ++i)
        text += (i % 20 == 0 ? "\n    " : " ") + std::to_string(value(i)) + ",";
      text += "\n};\n";
    };
    list("uint16_t", first_person ? "kWalkState" : "kWalkCell", n, walk.steps(),
         [&walk](int i) { return walk.states[static_cast<size_t>(i)]; });
    list("uint8_t", "kWalkStart", n, walk.steps(),
         [&walk](int i) { return walk.episode_start[static_cast<size_t>(i)]; });
    list("uint8_t", "kWalkAction", n, walk.steps(),
         [&walk_action](int i) { return walk_action[static_cast<size_t>(i)]; });
    if (first_person) {
      crc_list("kWalkFrameCrc", walk.steps(), [&walk](int i) {
        return rls::crc32(walk.frames.data() + static_cast<size_t>(i) * rls::kFrameBytes,
                          rls::kFrameBytes);
      });
    }
  }
  text += "\n}  // namespace rls::firmware::expected\n";

  if (out_path.empty()) {
    std::fputs(text.c_str(), stdout);
    return 0;
  }
  std::ofstream out(out_path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) return fail(out_path + ": cannot write");
  return 0;
}
