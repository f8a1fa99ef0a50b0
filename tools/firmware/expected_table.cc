// rlshape-firmware-table WEIGHTS.rlsw [--out HEADER]: what the host's inference makes of a weight
// file on every state of the paper's grid (5x5 unless --grid N), as the C++ header the firmware
// compiles in: the CRC of each rendered frame, the greedy action, and the payload CRC of the file
// so the firmware can tell that the table belongs to the weights it holds, and the arena bytes
// the host's plan of the file asks for (the firmware's static arena is exactly that big).
// A file of K > 1 frames of history has no action for a state alone: its table is a walk instead
// (the teacher's route, then --walk-steps steps of the exporter's seeded random walk,
// tools/common/task_stacks.h), each step's cell, whether it starts an episode, and the greedy
// action the host's network takes there through its own history.
// Exit codes: 0 written, 1 bad file or failed run (one line on stderr), 2 bad usage.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "env/grid_nav.h"
#include "models/inference_network.h"
#include "runtime/arena.h"
#include "runtime/crc32.h"
#include "runtime/environment.h"
#include "runtime/plan.h"
#include "runtime/weight_file.h"
#include "tools/common/task_stacks.h"

namespace {

constexpr const char* kUsage =
    "usage: rlshape-firmware-table WEIGHTS.rlsw [--grid N] [--walk-steps N] [--out HEADER]";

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

}  // namespace

int main(int argc, char** argv) {
  std::string weights_path;
  std::string out_path;
  int grid_size = 5;
  int walk_steps = 50;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "--out" || arg == "--grid" || arg == "--walk-steps") && i + 1 < argc) {
      const std::string value = argv[++i];
      if (arg == "--out") {
        out_path = value;
      } else if (arg == "--grid") {
        grid_size = std::atoi(value.c_str());
      } else {
        walk_steps = std::atoi(value.c_str());
      }
    } else if (!arg.empty() && arg[0] != '-' && weights_path.empty()) {
      weights_path = arg;
    } else {
      std::fprintf(stderr, "%s\n", kUsage);
      return 2;
    }
  }
  if (weights_path.empty() || grid_size < rls::GridConfig::kMinSize || grid_size > 100 ||
      walk_steps < 1 || walk_steps > 10000) {
    std::fprintf(stderr, "%s\n", kUsage);
    return 2;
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
  const int cells = grid.cell_count();
  std::vector<uint32_t> frame_crc(cells);
  std::vector<int> action(cells);
  std::vector<float> values(q.actions());
  uint8_t frame[rls::kFrameBytes];
  for (int y = 0; y < grid_size; ++y) {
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
  if (q.history() > 1) {
    rls::sim::TaskChoice choice;
    choice.grid = rls::GridConfig::paper(grid_size);
    status =
        rls::exporter::walk_task_choice(choice, walk_steps, rls::exporter::kRandomWalkSeed, &walk);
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
  std::snprintf(line, sizeof(line), "constexpr int kGridSize = %d;\nconstexpr int kActions = %d;\n",
                grid_size, q.actions());
  text += line;
  if (q.history() > 1) {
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
  text += "// Indexed by cell number - 1 (number = (y + 1) + x * N, env/grid_nav.h).\n";
  text += "constexpr uint32_t kFrameCrc[" + std::to_string(cells) + "] = {";
  for (int i = 0; i < cells; ++i) {
    std::snprintf(line, sizeof(line), "%s0x%08x,", i % 6 == 0 ? "\n    " : " ",
                  static_cast<unsigned>(frame_crc[i]));
    text += line;
  }
  text += "\n};\n";
  if (q.history() == 1) {
    text += "constexpr uint8_t kGreedyAction[" + std::to_string(cells) + "] = {";
    for (int i = 0; i < cells; ++i) {
      text += (i % 25 == 0 ? "\n    " : " ") + std::to_string(action[i]) + ",";
    }
    text += "\n};\n";
  } else {
    // Cell numbers up to 10,000 (--grid 100): 16 bits.
    const std::string n = std::to_string(walk.steps());
    text +=
        "\n// The walk: the teacher's route from the start, then the exporter's seeded random "
        "walk\n// (tools/common/task_stacks.h). Each step's cell, whether it starts an "
        "episode (the frame\n// fills the history) and the host's greedy action there.\n";
    text += "constexpr int kRouteSteps = " + std::to_string(walk.route_steps) + ";\n";
    text += "constexpr int kWalkSteps = " + n + ";\n";
    auto list = [&text](const char* type, const char* name, const std::string& count, int size,
                        auto value) {
      text += std::string("constexpr ") + type + " " + name + "[" + count + "] = {";
      for (int i = 0; i < size; ++i)
        text += (i % 20 == 0 ? "\n    " : " ") + std::to_string(value(i)) + ",";
      text += "\n};\n";
    };
    list("uint16_t", "kWalkCell", n, walk.steps(),
         [&walk](int i) { return walk.states[static_cast<size_t>(i)]; });
    list("uint8_t", "kWalkStart", n, walk.steps(),
         [&walk](int i) { return walk.episode_start[static_cast<size_t>(i)]; });
    list("uint8_t", "kWalkAction", n, walk.steps(),
         [&walk_action](int i) { return walk_action[static_cast<size_t>(i)]; });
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
