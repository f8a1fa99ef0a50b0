// rlshape-firmware: the Cortex-M example. The int8 Q network of a trained 5x5 agent sits in flash
// (weights/q5x5_int8.rlsw, placed by weights.S); its activations live in a static arena. For
// every cell of the grid the firmware renders the observation with env/, runs Q and takes the
// greedy action, then compares frames and actions with the table the host produced from the same
// file (weights/q5x5_int8_expected.h, which also sizes the arena). One summary line goes out over
// semihosting; the exit code is 0 only on a full match. Before it, the instructions one inference
// and one frame's rendering take (SysTick under qemu -icount shift=0, instruction_count.h).
//
// Built with RLS_FIRMWARE_HISTORY K > 1 (rlshape-firmware-h4: an agent of 4 frames of history,
// weights/q5x5_h4_int8.rlsw), Q keeps the last K frames in its arena and a cell alone is no
// input: the firmware walks instead, as the host's table lists it (the teacher's route, then a
// seeded random walk), handing Q one rendered frame a step, and compares the greedy actions.
//
// Built with RLS_FIRMWARE_FIRST_PERSON (rlshape-firmware-fp-h4: an agent of 4 frames trained on
// the first-person rooms3 with plain walls, weights/fp_rooms3_plain_h4_int8.rlsw), the task is the
// first-person maze: the map comes in the table's text, built into flash when compiled
// (map_text.h), and each step of the table's walk (at any K) is rendered by env/'s raycaster
// (env/first_person_view.h) from the step's cell and heading; frames and actions are compared
// step by step.
//
// Built with RLS_FIRMWARE_POLICY (rlshape-firmware-pi: an actor-critic's policy, the trunk and
// the logits of a shaped A2C run on the 5x5 grid, weights/pi5x5_int8.rlsw), the file is run as Q
// is, greedy on the logits; the rlsw header does not say which network a file holds, so the table
// does (kPolicy, rlshape-firmware-table --net pi) and the lines say "policy" and "logits".
//
// Nothing here allocates: no heap exists (the build checks that the image references no malloc,
// new or free), and the only RAM is the arena, one frame buffer and the stack.
#include <cstddef>
#include <cstdint>

#include "env/digit_renderer.h"
#include "env/grid_nav.h"
#include "kernels/kernel_path.h"
#include "models/inference_network.h"
#include "runtime/arena.h"
#include "runtime/crc32.h"
#include "runtime/environment.h"
#include "runtime/weight_file.h"
#include "tools/firmware/instruction_count.h"
#include "tools/firmware/kernel_check.h"
#include "tools/firmware/semihosting.h"
#include "tools/firmware/text.h"
#if RLS_FIRMWARE_FIRST_PERSON
#include "env/builtin_maps.h"
#include "env/first_person_maze.h"
#include "env/first_person_view.h"
#include "tools/firmware/map_text.h"
#endif
// RLS_FIRMWARE_TABLE_HEADER: the table made from the embedded weights (tools/firmware/CMakeLists).
#include RLS_FIRMWARE_TABLE_HEADER

#ifndef RLS_FIRMWARE_POLICY
#define RLS_FIRMWARE_POLICY 0
#endif

extern "C" {
// weights.S: the bytes of the weight file, in the .weights flash section.
extern const uint8_t rls_q_weights[];
extern const uint8_t rls_q_weights_end[];
// startup_cortexm.c: stack painted at reset, measured here.
size_t rls_stack_used_bytes(void);
size_t rls_stack_size_bytes(void);
}

namespace {

using rls::firmware::Text;
namespace expected = rls::firmware::expected;

// The arena is a static array, so its size is fixed at compile time: the host's plan of the same
// weight file (InferenceNetwork::plan, written into the table by rlshape-firmware-table). The
// firmware does not plan again: a Plan holds 160 named blocks (11.5 KB), more than the rest of the
// run's stack. Instead it checks after bind() that the network carved exactly this much.
constexpr size_t kArenaBytes = expected::kArenaBytes;
alignas(64) __attribute__((section(".rls_arena"))) uint8_t g_arena[kArenaBytes];

uint8_t g_frame[rls::kFrameBytes];
#if RLS_FIRMWARE_FIRST_PERSON
// The map, made from the table's copy of its text by the compiler: in flash, no RAM.
constexpr rls::NavMap kMap = rls::firmware::nav_map_from_text(expected::kMapText);
static_assert(kMap.width == expected::kMapWidth && kMap.height == expected::kMapHeight,
              "the map text reads as the host's map");
#endif
float g_q[expected::kActions];
float g_q_scalar[expected::kActions];

#if RLS_FIRMWARE_POLICY
static_assert(expected::kPolicy,
              "the table was made for a policy (rlshape-firmware-table --net pi)");
#endif
// What the network's outputs are, for the lines: Q values, or the policy's logits.
constexpr const char* kOutputs = RLS_FIRMWARE_POLICY ? "logits" : "Q";

[[noreturn]] void fail(const char* what, const char* detail) {
  Text line;
  line.add("rlshape-firmware: FAIL: ").add(what);
  if (detail != nullptr) line.add(": ").add(detail);
  rls_semihost_write0(line.add("\n").c_str());
  rls_semihost_exit(1);
}

void check(const rls::Status& status, const char* what) {
  if (!status.ok()) fail(what, status.message());
}

// Instruction counts over the grid's cells: the mean, the least and the most.
struct Counts {
  uint64_t total = 0;
  uint32_t least = UINT32_MAX;
  uint32_t most = 0;
  int samples = 0;
  void add(uint32_t n) {
    total += n;
    least = n < least ? n : least;
    most = n > most ? n : most;
    ++samples;
  }
  void print(const char* what) const {
    Text line;
    line.add("instructions per ").add(what).add(": ");
    line.add_grouped(samples > 0 ? total / static_cast<uint64_t>(samples) : 0);
    line.add(" (mean of ").add_int(samples).add("; ").add_grouped(least).add(" to ");
    rls_semihost_write0(line.add_grouped(most).add(")\n").c_str());
  }
};

// Where one inference's instructions go: the int8 forward timed step by step through the
// network's step hook (a lap after each step). Diagnostic only; the figure that counts is the
// whole forward above.
void print_step_breakdown(rls::models::InferenceNetwork& q, const uint8_t* frame) {
  using rls::models::InferenceNetwork;
  uint32_t counts[InferenceNetwork::kW8a16Steps] = {};
  q.set_step_hook(
      [](void* context, int step) { static_cast<uint32_t*>(context)[step] = rls_count_lap(); },
      counts);
  rls_count_start();
#if RLS_FIRMWARE_HISTORY > 1 || RLS_FIRMWARE_FIRST_PERSON
  check(q.forward(frame, true, g_q_scalar), "forward (by step)");
#else
  check(q.forward(frame, g_q_scalar), "forward (by step)");
#endif
  q.set_step_hook(nullptr, nullptr);
  Text line;
  line.add("instructions by step:");
  for (int i = 0; i < InferenceNetwork::kW8a16Steps; ++i)
    line.add(" ").add(InferenceNetwork::kW8a16StepNames[i]).add(" ").add_grouped(counts[i]);
  rls_semihost_write0(line.add("\n").c_str());
}

// The weights in flash opened and bound into the static arena, checked against the table: its
// payload CRC, the arena the host planned, the actions.
void bind_network(rls::WeightFile& file, rls::Arena& arena, rls::models::InferenceNetwork& q) {
  check(rls::WeightFile::open(rls_q_weights, static_cast<size_t>(rls_q_weights_end - rls_q_weights),
                              &file),
        "WeightFile::open");
  // The table is only evidence if it came from these bytes.
  if (file.header().payload_crc != expected::kWeightsPayloadCrc) {
    fail("weights", "payload CRC differs from the one the expected table was made from");
  }
  check(q.bind(file, "q", arena), "bind");
  if (arena.used() != kArenaBytes) {
    Text detail;
    detail.add("bind carved ").add_grouped(arena.used()).add(" B, the host planned ");
    fail("arena", detail.add_grouped(kArenaBytes).add(" B").c_str());
  }
  if (q.actions() != expected::kActions) fail("weights", "action count differs from the table");
#if RLS_FIRMWARE_FIRST_PERSON
  if (q.actions() != rls::kFirstPersonActionCount) fail("weights", "not the task's action count");
#else
  if (q.actions() != rls::kGridActionCount) fail("weights", "not the task's action count");
#endif
}

#if RLS_FIRMWARE_FIRST_PERSON
// A built-in map must be env/'s own, byte for byte (a map file's text has only the table); then
// the task's line.
void check_and_print_task() {
  if (expected::kMapBuiltin) {
    const rls::BuiltinMap* builtin = rls::find_builtin_map(expected::kMapName);
    if (builtin == nullptr || __builtin_strcmp(builtin->text, expected::kMapText) != 0) {
      fail("map", "the table's map text is not env/'s built-in map of that name");
    }
  }
  Text line;
  line.add("task first-person ").add(expected::kMapName).add(" (").add_int(kMap.width);
  line.add("x").add_int(kMap.height).add("), ");
  line.add(expected::kWallTags ? "wall tags" : "plain walls").add(", ");
  line.add_int(expected::kHistory).add(expected::kHistory == 1 ? " frame" : " frames");
  rls_semihost_write0(line.add(" of history\n").c_str());
}
#endif

// What the run found: instruction counts and how many frames and actions matched the table.
struct Tally {
  Counts render, inference, scalar;
  int path_mismatches = 0;
  int action_matches = 0;
  int frame_matches = 0;
  int first_mismatch = 0;
  int steps_checked = 0;
  Text actions;

  void add(bool frame_ok, int action, bool action_ok, int place) {
    frame_matches += frame_ok ? 1 : 0;
    action_matches += action_ok ? 1 : 0;
    if ((!frame_ok || !action_ok) && first_mismatch == 0) first_mismatch = place;
    actions.add_int(action);
  }
};

#if RLS_FIRMWARE_HISTORY > 1 || RLS_FIRMWARE_FIRST_PERSON
// Step `step` of the table's walk rendered into g_frame; returns its instruction count and sets
// *frame_ok when the frame is the host's.
uint32_t render_walk_step(int step, rls::GridNav* grid, bool* frame_ok) {
#if RLS_FIRMWARE_FIRST_PERSON
  (void)grid;
  // State 1 + (x * height + y) * 4 + heading (env/first_person_maze.h), rendered each step.
  const int state = expected::kWalkState[step] - 1;
  const int cell = state / rls::kHeadingCount;
  rls_count_start();
  rls::render_first_person_view(kMap, cell / kMap.height, cell % kMap.height,
                                state % rls::kHeadingCount, expected::kWallTags, g_frame);
  const uint32_t render = rls_count_lap();
  *frame_ok = rls::crc32(g_frame, sizeof(g_frame)) == expected::kWalkFrameCrc[step];
#else
  const int number = expected::kWalkCell[step];
  check(grid->place((number - 1) / grid->size(), (number - 1) % grid->size()), "place");
  rls_count_start();
  grid->observe(g_frame);
  const uint32_t render = rls_count_lap();
  *frame_ok = rls::crc32(g_frame, sizeof(g_frame)) == expected::kFrameCrc[number - 1];
#endif
  return render;
}

// The walk twice, each pass from an episode's start (which refills the history): on the core's
// path, then on the scalar reference kernels, whose Q over the whole walk must be the same bits
// (one CRC of every Q value; Q cannot be run twice on one step, which would push its frame
// twice).
void check_walk(rls::models::InferenceNetwork& q, rls::GridNav* grid, Tally& tally) {
  static_assert(expected::kHistory == RLS_FIRMWARE_HISTORY, "the table is for these weights");
  if (q.history() != expected::kHistory) fail("weights", "history differs from the table");
  const rls::kernels::KernelPath path = rls::kernels::active_kernel_path();
  uint32_t q_crc[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      check(rls::kernels::set_kernel_path(rls::kernels::KernelPath::kScalar), "kernel path");
    }
    for (int step = 0; step < expected::kWalkSteps; ++step) {
      bool frame_ok = false;
      const uint32_t render = render_walk_step(step, grid, &frame_ok);
      rls_count_start();
      const rls::Status forward = q.forward(g_frame, expected::kWalkStart[step] != 0, g_q);
      (pass == 0 ? tally.inference : tally.scalar).add(rls_count_lap());
      check(forward, pass == 0 ? "forward" : "forward (scalar)");
      q_crc[pass] = rls::crc32(g_q, sizeof(g_q), q_crc[pass]);
      if (pass == 1) continue;
      tally.render.add(render);
      const int action = rls::models::InferenceNetwork::greedy(g_q, q.actions());
      tally.add(frame_ok, action, action == expected::kWalkAction[step], step + 1);
    }
  }
  check(rls::kernels::set_kernel_path(path), "kernel path");
  tally.path_mismatches = q_crc[0] == q_crc[1] ? 0 : 1;
  tally.steps_checked = expected::kWalkSteps;
}
#else
// Every cell, x outer, y inner: cell numbers ((y + 1) + x * N) in increasing order, as the table
// lists them; each frame also on the scalar reference kernels (integer sums, so the same bits).
void check_cells(rls::models::InferenceNetwork& q, rls::GridNav& grid, Tally& tally) {
  const rls::kernels::KernelPath path = rls::kernels::active_kernel_path();
  for (int x = 0; x < grid.size(); ++x) {
    for (int y = 0; y < grid.size(); ++y) {
      check(grid.place(x, y), "place");
      const int32_t number = grid.state_id();
      rls_count_start();
      grid.observe(g_frame);
      tally.render.add(rls_count_lap());
      const bool frame_ok = rls::crc32(g_frame, sizeof(g_frame)) == expected::kFrameCrc[number - 1];
      rls_count_start();
      const rls::Status forward = q.forward(g_frame, g_q);
      tally.inference.add(rls_count_lap());
      check(forward, "forward");
      check(rls::kernels::set_kernel_path(rls::kernels::KernelPath::kScalar), "kernel path");
      rls_count_start();
      check(q.forward(g_frame, g_q_scalar), "forward (scalar)");
      tally.scalar.add(rls_count_lap());
      check(rls::kernels::set_kernel_path(path), "kernel path");
      for (int a = 0; a < q.actions(); ++a) {
        if (__builtin_memcmp(&g_q[a], &g_q_scalar[a], sizeof(float)) != 0) ++tally.path_mismatches;
      }
      const int action = rls::models::InferenceNetwork::greedy(g_q, q.actions());
      tally.add(frame_ok, action, action == expected::kGreedyAction[number - 1], number);
    }
  }
  tally.steps_checked = grid.cell_count();
}
#endif

// The network is done with the arena: lend it to the kernels' own check, on every Cortex-M path
// this build and core have (the M55 has both: Helium, and the DSP extension under it).
rls::firmware::KernelCheck check_kernels_on_every_path() {
  rls::firmware::KernelCheck kernel_check;
  struct CheckedPath {
    rls::kernels::KernelPath path;
    const char* label;
  };
  constexpr CheckedPath kCheckedPaths[] = {{rls::kernels::KernelPath::kCortexMDsp, "DSP"},
                                           {rls::kernels::KernelPath::kCortexMMve, "MVE"}};
  for (const CheckedPath& checked : kCheckedPaths) {
    if (!rls::kernels::kernel_path_supported(checked.path)) continue;
    const rls::firmware::KernelCheck one =
        rls::firmware::check_cortexm_kernels(checked.path, g_arena, sizeof(g_arena));
    kernel_check.cases += one.cases;
    kernel_check.mismatches += one.mismatches;
    Text line;
    line.add(checked.label).add(" kernels against the scalar references: ").add_int(one.cases);
    line.add(" ragged cases, ").add_int(one.mismatches).add(" differ");
    if (one.first_bad >= 0) line.add(" (first: case ").add_int(one.first_bad).add(")");
    rls_semihost_write0(line.add("\n").c_str());
  }
  return kernel_check;
}

// The summary line: PASS or FAIL, what matched, the arena, the stack and the weights.
void print_summary(bool pass, const Tally& tally, const rls::Arena& arena,
                   const rls::WeightFile& file) {
  const int steps_checked = tally.steps_checked;
#if RLS_FIRMWARE_HISTORY > 1 || RLS_FIRMWARE_FIRST_PERSON
  {
    // On a line of its own: with the walk's, the summary would outgrow a Text.
    Text by_step;
    rls_semihost_write0(
        by_step.add("greedy actions by step: ").add(tally.actions.c_str()).add("\n").c_str());
  }
#endif
  Text line;
  line.add("rlshape-firmware: ").add(pass ? "PASS" : "FAIL").add(": greedy actions ");
  if (RLS_FIRMWARE_POLICY) line.add("of the policy ");
#if RLS_FIRMWARE_HISTORY > 1 || RLS_FIRMWARE_FIRST_PERSON
  line.add_int(tally.action_matches).add("/").add_int(steps_checked);
  line.add(" match the host on stacks of ");
  line.add_int(expected::kHistory).add(" frames (the teacher's route ");
  line.add_int(expected::kRouteSteps).add(", a random walk ");
  line.add_int(steps_checked - expected::kRouteSteps).add("), frames ");
  line.add_int(tally.frame_matches).add("/").add_int(steps_checked);
  if (!pass) line.add(", first mismatch at step ").add_int(tally.first_mismatch);
#else
  line.add_int(tally.action_matches)
      .add("/")
      .add_int(steps_checked)
      .add(" match the host, frames ");
  line.add_int(tally.frame_matches).add("/").add_int(steps_checked).add(", actions by cell ");
  line.add(tally.actions.c_str());
  if (!pass) line.add(", first mismatch at cell ").add_int(tally.first_mismatch);
#endif
  line.add(", ").add(kOutputs).add(" of the scalar path ");
  line.add(tally.path_mismatches == 0 ? "identical" : "DIFFERS");
  line.add("; arena ").add_grouped(arena.high_water()).add("/").add_grouped(kArenaBytes);
  line.add(" B high-water, stack ").add_grouped(rls_stack_used_bytes()).add("/");
  line.add_grouped(rls_stack_size_bytes()).add(" B used, weights ");
  line.add_grouped(file.size()).add(" B ").add(rls::weight_dtype_name(file.header().dtype));
  if (RLS_FIRMWARE_POLICY) line.add(" policy");
  rls_semihost_write0(line.add("\n").c_str());
}

}  // namespace

int main() {
  rls::WeightFile file;
  rls::Arena arena(g_arena, sizeof(g_arena));
  rls::models::InferenceNetwork q;
  bind_network(file, arena, q);
#if RLS_FIRMWARE_FIRST_PERSON
  check_and_print_task();
  rls::GridNav* grid = nullptr;
#else
  rls::GridNav grid_nav;
  rls::GridNav* grid = &grid_nav;
  check(rls::GridNav::create(rls::GridConfig::paper(expected::kGridSize), grid), "grid");
#endif
  {
    // The counter's own check: a loop of exactly 2,000,000 instructions (subs; bne).
    Text line;
    line.add("instruction counter check: a 2,000,000-instruction loop counts ");
    rls_semihost_write0(line.add_grouped(rls_count_check(1000000)).add("\n").c_str());
  }
  const rls::kernels::KernelPath path = rls::kernels::active_kernel_path();
  Tally tally;
#if RLS_FIRMWARE_HISTORY > 1 || RLS_FIRMWARE_FIRST_PERSON
  check_walk(q, grid, tally);
#else
  check_cells(q, *grid, tally);
#endif
  {
    Text line;
    line.add("kernel path ").add(rls::kernels::kernel_path_name(path));
    rls_semihost_write0(line.add("\n").c_str());
  }
  tally.inference.print("inference");
  tally.scalar.print("inference on the scalar path");
  print_step_breakdown(q, g_frame);
  const rls::firmware::KernelCheck kernel_check = check_kernels_on_every_path();
  tally.render.print("frame rendered");
  const bool pass = tally.action_matches == tally.steps_checked &&
                    tally.frame_matches == tally.steps_checked && tally.path_mismatches == 0 &&
                    kernel_check.mismatches == 0 && kernel_check.cases > 0;
  print_summary(pass, tally, arena, file);
  rls_semihost_exit(pass ? 0 : 1);
}
