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
// --net pi: the file is an actor-critic's policy (rlshape-export --net pi: the trunk and the
// logits), whose greedy action is the largest logit; the rlsw header does not record which network
// a file holds, so the table does (kPolicy), and the firmware's lines say "policy" instead of "Q".
// The file's action count must be the task's (4 on the grid, 3 first-person).
// Exit codes: 0 written, 1 bad file or failed run (one line on stderr), 2 bad usage.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "env/builtin_maps.h"
#include "env/first_person_maze.h"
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
    "FILE|NAME] [--wall-tags on|off] [--walk-steps N] [--net q|pi] [--out HEADER]";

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

// How the firmware draws the task's frames, as its descriptor's picture says.
rls::tools::FirmwareFrames firmware_frames(const rls::tools::TaskDescriptor& task) {
  return task.picture == nullptr ? rls::tools::FirmwareFrames::kNone : task.picture->firmware;
}

// Whether the firmware raycasts the task on the map the table carries (the table is then a walk
// at any K), rather than drawing each grid cell's digit.
bool raycasts(const rls::tools::TaskChoice& choice) {
  return firmware_frames(*choice.task) == rls::tools::FirmwareFrames::kMapRaycast;
}

// The command line: WEIGHTS, the task's flags, --walk-steps and --out.
struct TableArgs {
  std::string weights_path;
  rls::tools::TaskChoice choice;
  int64_t walk_steps = 50;
  bool policy = false;  // --net pi
  std::string out_path;
};

// -1 when the table is to be made, else the exit code (0 after --help, 2 on bad usage).
int parse_table_args(int argc, char** argv, TableArgs* args) {
  // WEIGHTS is the one positional argument; the flags are tools/common/flags.h's (--name value or
  // --name=value), the task's as rlshape-sim train takes them.
  std::vector<rls::tools::FlagSpec> specs = rls::tools::task_flag_specs();
  specs.push_back({"walk-steps", "N",
                   "random steps of the walk after the teacher's route (K > 1 or first-person; "
                   "1..10000, default 50)"});
  specs.push_back({"net", "q|pi",
                   "the network the file holds: q (Q values, the default) or pi (an actor-critic's "
                   "policy logits); the file does not say"});
  specs.push_back({"out", "HEADER", "the header to write (default: stdout)"});
  rls::tools::Flags flags("rlshape-firmware-table", specs);
  std::vector<char*> flag_args = {argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.size() > 2 && arg.compare(0, 2, "--") == 0) {
      flag_args.push_back(argv[i]);
      // A flag of a value given apart ("--out FILE") takes the next argument with it.
      const std::string name = arg.substr(2);
      for (const rls::tools::FlagSpec& spec : specs) {
        if (name == spec.name && spec.value != nullptr && i + 1 < argc) {
          flag_args.push_back(argv[++i]);
          break;
        }
      }
    } else if (!arg.empty() && arg[0] != '-' && args->weights_path.empty()) {
      args->weights_path = arg;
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
  rls::tools::TaskChoice& choice = args->choice;
  if (!rls::tools::read_task_choice(flags, &choice)) return 2;
  // The tasks the firmware can draw, by their descriptors' pictures (tools/common/task_registry.h):
  // any other (the maze, an external program's, a registered one) is refused by its own name.
  if (firmware_frames(*choice.task) == rls::tools::FirmwareFrames::kNone) {
    flags.error("task", std::string(choice.task->name) + ": the firmware renders " +
                            rls::tools::task_names(
                                [](const rls::tools::TaskDescriptor& task) {
                                  return firmware_frames(task) != rls::tools::FirmwareFrames::kNone;
                                },
                                "the ") +
                            " task");
    return 2;
  }
  std::string net;
  if (!flags.choice("net", {"q", "pi"}, "q", &net)) return 2;
  args->policy = net == "pi";
  const int grid_size = choice.grid.size;
  if (!flags.integer("walk-steps", 1, 10000, 50, &args->walk_steps)) return 2;
  args->out_path = flags.text("out", "");
  if (args->weights_path.empty() || grid_size < rls::GridConfig::kMinSize || grid_size > 100) {
    std::fprintf(stderr, "%s\n", kUsage);
    return 2;
  }
  return -1;
}

// The map's text, which the header carries: a built-in map's own, or the file's bytes.
bool read_map_text(const rls::tools::TaskChoice& choice, std::string* map_text) {
  if (const rls::BuiltinMap* builtin = rls::find_builtin_map(choice.map_source.c_str())) {
    *map_text = builtin->text;
  } else {
    std::ifstream map_in(choice.map_source, std::ios::binary);
    map_text->assign((std::istreambuf_iterator<char>(map_in)), std::istreambuf_iterator<char>());
  }
  return rls::crc32(map_text->data(), map_text->size()) == choice.map_crc32;
}

// What the host's inference makes of the file: each grid cell's frame CRC and (K = 1) greedy
// action, or the walk and its actions.
struct HostTable {
  AlignedBytes file_bytes;
  rls::WeightFile file;
  size_t arena_bytes = 0;
  int actions = 0;
  int history = 1;
  int cells = 0;
  std::vector<uint32_t> frame_crc;
  std::vector<int> action;
  bool walks = false;
  rls::tools::TaskWalk walk;
  std::vector<int> walk_action;
};

// "" when the table is made, else the one line to fail with.
std::string run_host_inference(const TableArgs& args, HostTable* t) {
  const bool raycast = raycasts(args.choice);
  const int grid_size = args.choice.grid.size;
  std::ifstream in(args.weights_path, std::ios::binary);
  if (!in) return args.weights_path + ": cannot open";
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  t->file_bytes.assign(bytes);

  rls::Status status = rls::WeightFile::open(t->file_bytes.data, t->file_bytes.size, &t->file);
  if (!status.ok()) return args.weights_path + ": " + status.message();
  rls::Plan plan;
  rls::models::InferenceNetwork::plan(t->file, "q", plan);
  if (!plan.status().ok()) return plan.status().message();
  t->arena_bytes = plan.total_bytes();
  AlignedBytes arena_bytes;
  arena_bytes.assign(std::vector<uint8_t>(plan.total_bytes()));
  rls::Arena arena(arena_bytes.data, arena_bytes.size);
  rls::models::InferenceNetwork q;
  status = q.bind(t->file, "q", arena);
  if (!status.ok()) return status.message();
  t->actions = q.actions();
  t->history = q.history();
  const int task_actions = raycast ? rls::kFirstPersonActionCount : rls::kGridActionCount;
  if (t->actions != task_actions) {
    return args.weights_path + ": " + std::to_string(t->actions) + " actions, the " +
           args.choice.task->name + " task has " + std::to_string(task_actions);
  }

  rls::GridNav grid;
  status = rls::GridNav::create(rls::GridConfig::paper(grid_size), &grid);
  if (!status.ok()) return status.message();
  // The first-person task lists no cells: its frames are the walk's.
  t->cells = raycast ? 0 : grid.cell_count();
  t->frame_crc.assign(static_cast<size_t>(t->cells), 0);
  t->action.assign(static_cast<size_t>(t->cells), 0);
  std::vector<float> values(q.actions());
  uint8_t frame[rls::kFrameBytes];
  for (int y = 0; y < (raycast ? 0 : grid_size); ++y) {
    for (int x = 0; x < grid_size; ++x) {
      status = grid.place(x, y);
      if (!status.ok()) return status.message();
      const int index = grid.state_id() - 1;
      grid.observe(frame);
      t->frame_crc[index] = rls::crc32(frame, sizeof(frame));
      // One frame alone is an input only at K = 1; at K > 1 the walk below gives the actions.
      if (q.history() > 1) continue;
      status = q.forward(frame, values.data());
      if (!status.ok()) return status.message();
      t->action[index] = rls::models::InferenceNetwork::greedy(values.data(), q.actions());
    }
  }
  t->walks = q.history() > 1 || raycast;
  if (!t->walks) return "";
  status = rls::tools::walk_task_choice(args.choice, static_cast<int>(args.walk_steps),
                                        rls::tools::kRandomWalkSeed, &t->walk);
  if (!status.ok()) return status.message();
  for (int s = 0; s < t->walk.steps(); ++s) {
    status = q.forward(t->walk.frames.data() + static_cast<size_t>(s) * rls::kFrameBytes,
                       t->walk.episode_start[static_cast<size_t>(s)] != 0, values.data());
    if (!status.ok()) return status.message();
    t->walk_action.push_back(rls::models::InferenceNetwork::greedy(values.data(), q.actions()));
  }
  return "";
}

// The header's constants: the task (first-person: the map and its text), the actions, the
// frames of history, the file's payload CRC and the arena's size.
std::string header_constants(const TableArgs& args, const std::string& map_text,
                             const HostTable& t) {
  const rls::tools::TaskChoice& choice = args.choice;
  const bool raycast = raycasts(choice);
  std::string text;
  char line[160];
  const std::string base = args.weights_path.substr(args.weights_path.find_last_of('/') + 1);
  text += "// Generated by rlshape-firmware-table from " + base +
          "; do not edit.\n// Regenerate with tools/firmware/weights/regenerate.sh.\n";
  text += "#pragma once\n\n#include <cstdint>\n\nnamespace rls::firmware::expected {\n\n";
  if (raycast) {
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
    std::snprintf(line, sizeof(line), "constexpr int kActions = %d;\n", t.actions);
  } else {
    std::snprintf(line, sizeof(line),
                  "constexpr int kGridSize = %d;\nconstexpr int kActions = %d;\n", choice.grid.size,
                  t.actions);
  }
  text += line;
  if (args.policy) {
    text +=
        "// The network: an actor-critic's policy (rlshape-export --net pi), greedy on its "
        "logits;\n// the rlsw header does not say which network a file holds, so the table "
        "does.\nconstexpr bool kPolicy = true;\n";
  }
  if (raycast) {
    std::snprintf(line, sizeof(line),
                  "// Frames of history (the file's header): Q sees the last %d; the table is a "
                  "walk.\nconstexpr int kHistory = %d;\n",
                  t.history, t.history);
    text += line;
  } else if (t.history > 1) {
    std::snprintf(line, sizeof(line),
                  "// Frames of history (the file's header): Q sees the last %d, so the table is a "
                  "walk.\nconstexpr int kHistory = %d;\n",
                  t.history, t.history);
    text += line;
  }
  std::snprintf(line, sizeof(line),
                "// The file's payload CRC32 (header field): ties this table to the weights.\n"
                "constexpr uint32_t kWeightsPayloadCrc = 0x%08x;\n\n",
                static_cast<unsigned>(t.file.header().payload_crc));
  text += line;
  std::snprintf(line, sizeof(line),
                "// The int8 network's arena at batch 1, as InferenceNetwork::plan gives it.\n"
                "constexpr unsigned kArenaBytes = %zu;\n\n",
                t.arena_bytes);
  text += line;
  return text;
}

// "constexpr uint32_t name[size] = {...};" of CRCs, six a line.
template <typename Value>
void append_crc_list(const char* name, int size, Value value, std::string* text) {
  char line[32];
  *text += std::string("constexpr uint32_t ") + name + "[" + std::to_string(size) + "] = {";
  for (int i = 0; i < size; ++i) {
    std::snprintf(line, sizeof(line), "%s0x%08x,", i % 6 == 0 ? "\n    " : " ",
                  static_cast<unsigned>(value(i)));
    *text += line;
  }
  *text += "\n};\n";
}

// "constexpr type name[count] = {...};" of small integers, twenty a line.
template <typename Value>
void append_list(const char* type, const char* name, int size, Value value, std::string* text) {
  *text += std::string("constexpr ") + type + " " + name + "[" + std::to_string(size) + "] = {";
  for (int i = 0; i < size; ++i)
    *text += (i % 20 == 0 ? "\n    " : " ") + std::to_string(value(i)) + ",";
  *text += "\n};\n";
}

// The header's tables: each cell's frame CRC and greedy action, or the walk.
std::string header_tables(bool raycast, const HostTable& t) {
  std::string text;
  if (!raycast) {
    text += "// Indexed by cell number - 1 (number = (y + 1) + x * N, env/grid_nav.h).\n";
    append_crc_list(
        "kFrameCrc", t.cells, [&t](int i) { return t.frame_crc[static_cast<size_t>(i)]; }, &text);
  }
  if (!t.walks) {
    text += "constexpr uint8_t kGreedyAction[" + std::to_string(t.cells) + "] = {";
    for (int i = 0; i < t.cells; ++i) {
      text += (i % 25 == 0 ? "\n    " : " ") + std::to_string(t.action[i]) + ",";
    }
    text += "\n};\n";
    return text;
  }
  // Cell numbers up to 10,000 (--grid 100), first-person states up to 16,385: 16 bits.
  const rls::tools::TaskWalk& walk = t.walk;
  if (raycast) {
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
  text += "constexpr int kWalkSteps = " + std::to_string(walk.steps()) + ";\n";
  append_list(
      "uint16_t", raycast ? "kWalkState" : "kWalkCell", walk.steps(),
      [&walk](int i) { return walk.states[static_cast<size_t>(i)]; }, &text);
  append_list(
      "uint8_t", "kWalkStart", walk.steps(),
      [&walk](int i) { return walk.episode_start[static_cast<size_t>(i)]; }, &text);
  append_list(
      "uint8_t", "kWalkAction", walk.steps(),
      [&t](int i) { return t.walk_action[static_cast<size_t>(i)]; }, &text);
  if (raycast) {
    append_crc_list(
        "kWalkFrameCrc", walk.steps(),
        [&walk](int i) {
          return rls::crc32(walk.frames.data() + static_cast<size_t>(i) * rls::kFrameBytes,
                            rls::kFrameBytes);
        },
        &text);
  }
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  TableArgs args;
  const int parsed = parse_table_args(argc, argv, &args);
  if (parsed >= 0) return parsed;
  const bool raycast = raycasts(args.choice);
  std::string map_text;
  if (raycast && !read_map_text(args.choice, &map_text)) {
    return fail(args.choice.map_source + ": changed while read");
  }
  HostTable table;
  const std::string error = run_host_inference(args, &table);
  if (!error.empty()) return fail(error);
  const std::string text = header_constants(args, map_text, table) + header_tables(raycast, table) +
                           "\n}  // namespace rls::firmware::expected\n";
  if (args.out_path.empty()) {
    std::fputs(text.c_str(), stdout);
    return 0;
  }
  std::ofstream out(args.out_path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) return fail(args.out_path + ": cannot write");
  return 0;
}
