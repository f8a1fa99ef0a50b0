// A folder of recorded demonstrations for P: frames.npy (uint8, shape (n, 84, 84), the frames as
// Environment::observe writes them, 0 = black) and actions.npy (any integer dtype, shape (n,),
// each in 0..actions-1), and optionally episode_starts.npy (any integer dtype, shape (e,): the
// index of each episode's first pair, the first 0, strictly increasing, each below n). Without
// it the pairs carry no episode boundaries, which is all P needs but too little to stack a frame
// history. Read the pair count from the headers to plan, check the folder whole before binding,
// then load it into the agent's planned blocks (Agent::demonstration_frames and
// demonstration_actions) after startup without allocating; write_demo_folder records one.
// Host only (POSIX files, rls_host). Paths live in fixed buffers: no heap anywhere.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/status.h"

namespace rls {

constexpr const char* kDemoFramesFile = "frames.npy";
constexpr const char* kDemoActionsFile = "actions.npy";
constexpr const char* kDemoEpisodesFile = "episode_starts.npy";
// The most pairs a folder may hold (the same bound as the teacher's --demo-episodes).
constexpr int64_t kMaxDemoPairs = 1000000;
// Room for a path and its terminating NUL, as runtime/posix_file's files take them. A folder's
// path must leave room for its longest file name, episode_starts.npy, whether or not the file
// is there: its absence cannot be told apart from a path that was cut.
constexpr size_t kDemoMaxPath = 1024;

struct DemoFolder {
  char dir[kDemoMaxPath] = {};  // as given to check_demo_folder
  char frames_path[kDemoMaxPath] = {};
  char actions_path[kDemoMaxPath] = {};
  int64_t pairs = 0;
  uint32_t frames_crc32 = 0;  // CRC32 of each whole file
  uint32_t actions_crc32 = 0;
  bool has_episodes = false;              // episode_starts.npy is there (and checked)
  char episodes_path[kDemoMaxPath] = {};  // empty without the file
  int64_t episodes = 0;                   // e, 0 without the file
  uint32_t episodes_crc32 = 0;
};

// Both headers only, checked against each other: the pair count, for planning. Messages name
// the file ("frames.npy: ..."). episode_starts.npy is not looked at: it does not change n.
Status read_demo_pairs(const char* dir, int64_t* pairs);

// Every file whole: every header field, the sizes, every action in 0..actions-1, every episode
// start (when episode_starts.npy is there; a malformed one is refused whatever the caller means
// to do with it), and each file's CRC32. On success *folder describes the set.
Status check_demo_folder(const char* dir, int actions, DemoFolder* folder);

// Reads a checked folder into caller-given storage of `capacity` pairs (the agent's planned
// blocks), allocating nothing; kDataLoss if either file changed since it was checked.
Status load_demo_folder(const DemoFolder& folder, int actions, uint8_t* frames,
                        int32_t* actions_out, int64_t capacity);

// Writes starts[i] = 1 where pair i begins an episode and 0 where it does not, for the folder's
// n pairs, allocating nothing: kOutOfRange if capacity < n, kFailedPrecondition if the folder
// has no episode_starts.npy, kDataLoss if the file changed since it was checked (starts[] is
// then undefined).
Status load_demo_episode_starts(const DemoFolder& folder, uint8_t* starts, int64_t capacity);

// Writes frames.npy (|u1), actions.npy (<i4) and, when episode_starts is given (per-pair flags
// as load_demo_episode_starts writes them, episode_starts[0] = 1), episode_starts.npy (<i4)
// into the existing folder `dir`. Refuses if any of the three exists (without episode_starts
// too: a stale file would be read as these pairs' episodes). A failure it reports leaves none
// of the files it made; a kill between its renames can leave some of them, always without
// actions.npy (renamed last), which check_demo_folder refuses.
Status write_demo_folder(const char* dir, const uint8_t* frames, const int32_t* actions,
                         int64_t count, const uint8_t* episode_starts);

// "1a2b3c4d", the form a run's args and summary.json record.
struct Crc32Text {
  char text[9];
};
Crc32Text crc32_text(uint32_t crc);

}  // namespace rls
