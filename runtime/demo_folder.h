// A folder of recorded demonstrations for P: frames.npy (uint8, shape (n, 84, 84), the frames as
// Environment::observe writes them, 0 = black) and actions.npy (any integer dtype, shape (n,),
// each in 0..actions-1). Read the pair count from the headers to plan, check the folder whole
// before binding, then load it into the agent's planned blocks (Agent::demonstration_frames and
// demonstration_actions) after startup without allocating; write_demo_folder records one.
// Host only (POSIX files, rls_host). Paths live in fixed buffers: no heap anywhere.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/status.h"

namespace rls {

constexpr const char* kDemoFramesFile = "frames.npy";
constexpr const char* kDemoActionsFile = "actions.npy";
// The most pairs a folder may hold (the same bound as the teacher's --demo-episodes).
constexpr int64_t kMaxDemoPairs = 1000000;
// Room for a path and its terminating NUL, as runtime/posix_file's files take them.
constexpr size_t kDemoMaxPath = 1024;

struct DemoFolder {
  char dir[kDemoMaxPath] = {};  // as given to check_demo_folder
  char frames_path[kDemoMaxPath] = {};
  char actions_path[kDemoMaxPath] = {};
  int64_t pairs = 0;
  uint32_t frames_crc32 = 0;  // CRC32 of each whole file
  uint32_t actions_crc32 = 0;
};

// Both headers only, checked against each other: the pair count, for planning. Messages name
// the file ("frames.npy: ...").
Status read_demo_pairs(const char* dir, int64_t* pairs);

// Both files whole: every header field, the sizes, every action in 0..actions-1, and each file's
// CRC32. On success *folder describes the set.
Status check_demo_folder(const char* dir, int actions, DemoFolder* folder);

// Reads a checked folder into caller-given storage of `capacity` pairs (the agent's planned
// blocks), allocating nothing; kDataLoss if either file changed since it was checked.
Status load_demo_folder(const DemoFolder& folder, int actions, uint8_t* frames,
                        int32_t* actions_out, int64_t capacity);

// Writes frames.npy (|u1) and actions.npy (<i4) into the existing folder `dir`; refuses to
// replace either file if it exists.
Status write_demo_folder(const char* dir, const uint8_t* frames, const int32_t* actions,
                         int64_t count);

// "1a2b3c4d", the form a run's args and summary.json record.
struct Crc32Text {
  char text[9];
};
Crc32Text crc32_text(uint32_t crc);

}  // namespace rls
