// A demonstration folder (runtime/demo_folder) on files the test writes: the checks that tie the
// files together (pair counts, the frame shape, the action range, n = 0 and the run's bound, the
// episode starts against the pairs), the CRC32s against the bytes on disk, checking, loading and
// writing without allocating, refusing a file changed since it was checked, the writer refusing
// to replace a file, and paths too long for the fixed buffers refused rather than cut.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "runtime/crc32.h"
#include "runtime/environment.h"
#include "runtime/host/demo_folder.h"
#include "runtime/host/heap_guard.h"

namespace rls {
namespace {

using Bytes = std::vector<uint8_t>;

// A version 1.0 .npy file, header padded as NumPy pads it.
Bytes npy(const std::string& descr, const std::string& shape, const Bytes& data) {
  std::string text = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  text += std::string(63 - (10 + text.size()) % 64, ' ') + "\n";
  // Sized once and filled in place (growing it by insert trips GCC 12's -Warray-bounds).
  const uint8_t preamble[10] = {0x93,
                                'N',
                                'U',
                                'M',
                                'P',
                                'Y',
                                1,
                                0,
                                static_cast<uint8_t>(text.size()),
                                static_cast<uint8_t>(text.size() >> 8)};
  Bytes out(sizeof(preamble) + text.size() + data.size());
  std::copy(preamble, preamble + sizeof(preamble), out.begin());
  std::copy(text.begin(), text.end(), out.begin() + sizeof(preamble));
  std::copy(data.begin(), data.end(), out.begin() + sizeof(preamble) + text.size());
  return out;
}

// n frames whose pixels say which frame they are.
Bytes frame_data(int n) {
  Bytes data(static_cast<size_t>(n) * kFrameBytes);
  for (size_t i = 0; i < data.size(); ++i)
    data[i] = static_cast<uint8_t>(i / kFrameBytes * 37 + i % 251);
  return data;
}

std::string frames_shape(int n) {
  return "(" + std::to_string(n) + ", 84, 84)";
}

class DemoFolderTest : public testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = testing::TempDir() + "rls_demo_folder_test_XXXXXX";
    std::vector<char> name(pattern.begin(), pattern.end());
    name.push_back('\0');
    ASSERT_NE(::mkdtemp(name.data()), nullptr);
    dir_ = name.data();
  }
  void TearDown() override {
    std::remove(path(kDemoFramesFile).c_str());
    std::remove(path(kDemoActionsFile).c_str());
    std::remove(path(kDemoEpisodesFile).c_str());
    ::rmdir(dir_.c_str());
  }
  std::string path(const char* name) const { return dir_ + "/" + name; }
  void put(const char* name, const Bytes& bytes) {
    std::ofstream out(path(name), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  }
  Bytes get(const char* name) const {
    std::ifstream in(path(name), std::ios::binary);
    return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  void put_pair(const Bytes& frames, const Bytes& actions) {
    put(kDemoFramesFile, frames);
    put(kDemoActionsFile, actions);
  }
  Status check(DemoFolder* folder = nullptr) {
    DemoFolder local;
    return check_demo_folder(dir_.c_str(), 4, folder != nullptr ? folder : &local);
  }

  std::string dir_;
};

void expect_error(const Status& status, const char* needle) {
  EXPECT_FALSE(status.ok()) << "expected an error containing '" << needle << "'";
  EXPECT_NE(std::strstr(status.message(), needle), nullptr)
      << "message '" << status.message() << "' lacks '" << needle << "'";
}

TEST_F(DemoFolderTest, ChecksAndLoadsAFolderWithCrcsOfTheBytesOnDisk) {
  const Bytes frames = frame_data(3);
  put_pair(npy("|u1", frames_shape(3), frames), npy(">i2", "(3,)", {0, 3, 0, 0, 0, 2}));
  DemoFolder folder;
  const Status status = check(&folder);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(folder.pairs, 3);
  const Bytes frames_file = get(kDemoFramesFile);
  const Bytes actions_file = get(kDemoActionsFile);
  EXPECT_EQ(folder.frames_crc32, crc32(frames_file.data(), frames_file.size()));
  EXPECT_EQ(folder.actions_crc32, crc32(actions_file.data(), actions_file.size()));
  EXPECT_EQ(std::string(folder.dir), dir_);  // as given: resolving links is the caller's choice
  EXPECT_EQ(std::string(folder.frames_path), dir_ + "/frames.npy");
  EXPECT_EQ(std::string(folder.actions_path), dir_ + "/actions.npy");
  int64_t pairs = 0;
  ASSERT_TRUE(read_demo_pairs(dir_.c_str(), &pairs).ok());
  EXPECT_EQ(pairs, 3);

  // Loading is the training loop's business: no heap.
  Bytes loaded(4 * kFrameBytes, 0xAA);
  int32_t actions[4] = {-7, -7, -7, -7};
  ASSERT_TRUE(heap_guard::active());
  const uint64_t before = heap_guard::allocation_count();
  const Status load = load_demo_folder(folder, 4, loaded.data(), actions, 4);
  const uint64_t allocations = heap_guard::allocation_count() - before;
  ASSERT_TRUE(load.ok()) << load.message();
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(std::equal(frames.begin(), frames.end(), loaded.begin()));
  EXPECT_EQ(loaded[3 * kFrameBytes], 0xAA);  // nothing past the pairs
  EXPECT_EQ(actions[0], 3);
  EXPECT_EQ(actions[1], 0);
  EXPECT_EQ(actions[2], 2);
  EXPECT_EQ(actions[3], -7);
}

TEST_F(DemoFolderTest, RefusesAFileChangedSinceItWasChecked) {
  put_pair(npy("|u1", frames_shape(2), frame_data(2)), npy("|u1", "(2,)", {1, 2}));
  DemoFolder folder;
  ASSERT_TRUE(check(&folder).ok());
  put(kDemoActionsFile, npy("|u1", "(2,)", {1, 3}));
  Bytes frames(2 * kFrameBytes);
  int32_t actions[2];
  expect_error(load_demo_folder(folder, 4, frames.data(), actions, 2),
               "actions.npy changed after it was checked: CRC32");
  put(kDemoActionsFile, npy("|u1", "(1,)", {1}));
  put(kDemoFramesFile, npy("|u1", frames_shape(1), frame_data(1)));
  expect_error(load_demo_folder(folder, 4, frames.data(), actions, 2),
               "frames.npy holds 1 pairs now, 2 when it was checked");
}

// Every integer dtype gives the same actions.
TEST_F(DemoFolderTest, TakesActionsOfAnyIntegerDtype) {
  const struct {
    const char* descr;
    Bytes data;
  } cases[] = {
      {"|u1", {3, 1}},
      {"|i1", {3, 1}},
      {"<i2", {3, 0, 1, 0}},
      {">u2", {0, 3, 0, 1}},
      {">i4", {0, 0, 0, 3, 0, 0, 0, 1}},
      {"<u8", {3, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0}},
      {">i8", {0, 0, 0, 0, 0, 0, 0, 3, 0, 0, 0, 0, 0, 0, 0, 1}},
  };
  for (const auto& c : cases) {
    put_pair(npy("|u1", frames_shape(2), frame_data(2)), npy(c.descr, "(2,)", c.data));
    DemoFolder folder;
    const Status status = check(&folder);
    ASSERT_TRUE(status.ok()) << c.descr << ": " << status.message();
    Bytes frames(2 * kFrameBytes);
    int32_t actions[2] = {};
    ASSERT_TRUE(load_demo_folder(folder, 4, frames.data(), actions, 2).ok()) << c.descr;
    EXPECT_EQ(actions[0], 3) << c.descr;
    EXPECT_EQ(actions[1], 1) << c.descr;
  }
}

TEST_F(DemoFolderTest, RefusesBadFolders) {
  const Bytes good_frames = npy("|u1", frames_shape(2), frame_data(2));
  const Bytes good_actions = npy("|u1", "(2,)", {0, 3});
  const struct {
    Bytes frames, actions;
    const char* needle;
  } cases[] = {
      {npy("<i2", frames_shape(2), Bytes(4 * kFrameBytes)), good_actions,
       "frames.npy: dtype '<i2', expected '|u1'"},
      {npy("|i1", frames_shape(2), frame_data(2)), good_actions, "frames.npy: dtype '|i1'"},
      {npy("|u1", "(2, 84, 85)", Bytes(2 * 84 * 85)), good_actions,
       "frames.npy: shape (2, 84, 85), expected (n, 84, 84)"},
      {npy("|u1", "(2, 1, 84, 84)", frame_data(2)), good_actions, "shape (2, 1, 84, 84)"},
      {npy("|u1", "(7056,)", frame_data(1)), good_actions, "shape (7056,)"},
      {good_frames, npy("|u1", "(2, 1)", {0, 3}), "actions.npy: shape (2, 1), expected (n,)"},
      {good_frames, npy("|u1", "(3,)", {0, 3, 1}),
       "frames.npy holds 2 frames but actions.npy holds 3 actions"},
      {npy("|u1", frames_shape(0), {}), npy("|u1", "(0,)", {}), "hold 0 pairs"},
      {npy("|u1", frames_shape(1000001), {}), npy("|u1", "(1000001,)", {}),
       "frames.npy holds 1,000,001 pairs, more than the 1,000,000 a run holds"},
      {good_frames, npy("|u1", "(2,)", {0, 4}), "actions.npy: element 1 is 4, allowed 0..3"},
      {good_frames, npy("<i4", "(2,)", {0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0}),
       "actions.npy: element 0 is -1, allowed 0..3"},
      {good_frames, npy("<f4", "(2,)", Bytes(8, 0)), "actions.npy: dtype '<f4' is not an integer"},
      {Bytes(good_frames.begin(), good_frames.end() - 1), good_actions,
       "frames.npy: truncated: shape (2, 84, 84) needs 14,112 B of data, the file holds 14,111 B"},
      {good_frames, npy("|u1", "(2,)", {0, 3, 0}), "actions.npy: 1 B after the 2 B of data"},
      {Bytes(good_frames.begin() + 1, good_frames.end()), good_actions,
       "frames.npy: not a .npy file: magic"},
  };
  for (const auto& c : cases) {
    put_pair(c.frames, c.actions);
    expect_error(check(), c.needle);
  }
  // read_demo_pairs (the plan's count) applies the same header checks.
  put_pair(good_frames, npy("|u1", "(3,)", {0, 3, 1}));
  int64_t pairs = 0;
  expect_error(read_demo_pairs(dir_.c_str(), &pairs), "holds 3 actions");
  std::remove(path(kDemoActionsFile).c_str());
  expect_error(check(), "actions.npy: file: cannot open");
  std::remove(path(kDemoFramesFile).c_str());
  expect_error(check(), "frames.npy: file: cannot open");
}

TEST_F(DemoFolderTest, WriterRoundTripsAndRefusesToReplaceFiles) {
  const Bytes frames = frame_data(3);
  const int32_t actions[3] = {2, 0, 3};
  ASSERT_TRUE(write_demo_folder(dir_.c_str(), frames.data(), actions, 3, nullptr).ok());
  const Bytes actions_file = get(kDemoActionsFile);
  // '<i4', little-endian whatever the host, after NumPy's 128-byte header.
  ASSERT_EQ(actions_file.size(), 128u + 12u);
  EXPECT_EQ(Bytes(actions_file.begin() + 128, actions_file.end()),
            (Bytes{2, 0, 0, 0, 0, 0, 0, 0, 3, 0, 0, 0}));
  const Bytes frames_file = get(kDemoFramesFile);
  ASSERT_EQ(frames_file.size(), 128u + frames.size());
  EXPECT_TRUE(std::equal(frames.begin(), frames.end(), frames_file.begin() + 128));
  DemoFolder folder;
  ASSERT_TRUE(check(&folder).ok());
  EXPECT_EQ(folder.pairs, 3);

  const Bytes frames_before = get(kDemoFramesFile);
  const int32_t other[3] = {1, 1, 1};
  expect_error(write_demo_folder(dir_.c_str(), frames.data(), other, 3, nullptr),
               "frames.npy exists");
  EXPECT_EQ(get(kDemoFramesFile), frames_before);
  EXPECT_EQ(get(kDemoActionsFile), actions_file);
  std::remove(path(kDemoFramesFile).c_str());
  expect_error(write_demo_folder(dir_.c_str(), frames.data(), other, 3, nullptr),
               "actions.npy exists");
  struct stat info;
  EXPECT_NE(::stat(path(kDemoFramesFile).c_str(), &info), 0);  // nothing half written
  EXPECT_EQ(get(kDemoActionsFile), actions_file);
}

// Three episodes of 7 pairs (0-2, 3-4, 5-6): the writer's '<i4' file, the check's count and CRC,
// and the per-pair flags loaded back without allocating.
TEST_F(DemoFolderTest, EpisodeStartsRoundTrip) {
  const Bytes frames = frame_data(7);
  const int32_t actions[7] = {0, 1, 2, 3, 0, 1, 2};
  const Bytes starts = {1, 0, 0, 1, 0, 1, 0};
  ASSERT_TRUE(write_demo_folder(dir_.c_str(), frames.data(), actions, 7, starts.data()).ok());
  const Bytes episodes_file = get(kDemoEpisodesFile);
  EXPECT_EQ(episodes_file, npy("<i4", "(3,)", {0, 0, 0, 0, 3, 0, 0, 0, 5, 0, 0, 0}));
  DemoFolder folder;
  const Status status = check(&folder);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(folder.has_episodes);
  EXPECT_EQ(folder.episodes, 3);
  EXPECT_EQ(folder.episodes_crc32, crc32(episodes_file.data(), episodes_file.size()));
  EXPECT_EQ(std::string(folder.episodes_path), dir_ + "/episode_starts.npy");

  Bytes loaded(9, 0xAA);
  ASSERT_TRUE(heap_guard::active());
  const uint64_t before = heap_guard::allocation_count();
  const Status load = load_demo_episode_starts(folder, loaded.data(), 8);
  const uint64_t allocations = heap_guard::allocation_count() - before;
  ASSERT_TRUE(load.ok()) << load.message();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(Bytes(loaded.begin(), loaded.begin() + 7), starts);
  EXPECT_EQ(loaded[7], 0xAA);  // nothing past the pairs
  const Status small = load_demo_episode_starts(folder, loaded.data(), 6);
  EXPECT_EQ(small.code(), StatusCode::kOutOfRange);
  expect_error(small, "episode_starts.npy: room for 6 pairs, the folder holds 7");

  // A single episode is one start.
  std::remove(path(kDemoFramesFile).c_str());
  std::remove(path(kDemoActionsFile).c_str());
  std::remove(path(kDemoEpisodesFile).c_str());
  const uint8_t one[2] = {1, 0};
  ASSERT_TRUE(write_demo_folder(dir_.c_str(), frames.data(), actions, 2, one).ok());
  EXPECT_EQ(get(kDemoEpisodesFile), npy("<i4", "(1,)", {0, 0, 0, 0}));
  ASSERT_TRUE(check(&folder).ok());
  EXPECT_EQ(folder.episodes, 1);
}

TEST_F(DemoFolderTest, TakesEpisodeStartsOfAnyIntegerDtype) {
  const struct {
    const char* descr;
    Bytes data;
  } cases[] = {
      {"|u1", {0, 2}},
      {"|i1", {0, 2}},
      {">u2", {0, 0, 0, 2}},
      {"<i4", {0, 0, 0, 0, 2, 0, 0, 0}},
      {">i8", {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2}},
      {"<u8", {0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0}},
  };
  for (const auto& c : cases) {
    put_pair(npy("|u1", frames_shape(3), frame_data(3)), npy("|u1", "(3,)", {0, 1, 2}));
    put(kDemoEpisodesFile, npy(c.descr, "(2,)", c.data));
    DemoFolder folder;
    const Status status = check(&folder);
    ASSERT_TRUE(status.ok()) << c.descr << ": " << status.message();
    Bytes starts(3, 0xAA);
    ASSERT_TRUE(load_demo_episode_starts(folder, starts.data(), 3).ok()) << c.descr;
    EXPECT_EQ(starts, (Bytes{1, 0, 1})) << c.descr;
  }
}

// A malformed file is refused whatever the caller means to do with the starts.
TEST_F(DemoFolderTest, RefusesMalformedEpisodeStarts) {
  const Bytes good = npy("|u1", "(3,)", {0, 4, 7});
  const struct {
    Bytes file;
    const char* needle;
  } cases[] = {
      {npy("|u1", "(3,)", {3, 4, 7}), "episode_starts.npy: first start is 3, expected 0"},
      {npy("|u1", "(3,)", {0, 7, 4}), "episode_starts.npy: start 2 is 4, not after start 1 (7)"},
      {npy("|u1", "(3,)", {0, 7, 7}), "episode_starts.npy: start 2 is 7, not after start 1 (7)"},
      {npy("|u1", "(5,)", {0, 2, 4, 6, 8}),
       "episode_starts.npy: start 4 is 8, past the last pair (7)"},
      {npy("<i2", "(2,)", {0xFF, 0xFF, 0, 0}), "episode_starts.npy: first start is -1, expected 0"},
      {npy("<i4", "(2,)", {0, 0, 0, 0, 0xFE, 0xFF, 0xFF, 0xFF}),
       "episode_starts.npy: start 1 is -2, not after start 0 (0)"},
      {npy("<f4", "(2,)", Bytes(8, 0)), "episode_starts.npy: dtype '<f4' is not an integer"},
      {npy("|b1", "(2,)", {1, 0}), "episode_starts.npy: dtype '|b1'"},
      {npy("|u1", "(2, 1)", {0, 4}), "episode_starts.npy: shape (2, 1), expected (e,)"},
      {npy("|u1", "()", {0}), "episode_starts.npy: shape (), expected (e,)"},
      {npy("|u1", "(0,)", {}), "episode_starts.npy holds 0 starts; expected at least 1"},
      {npy("|u1", "(9,)", {0, 1, 2, 3, 4, 5, 6, 7, 8}),
       "episode_starts.npy holds 9 starts for 8 pairs"},
      {Bytes(good.begin(), good.end() - 1),
       "episode_starts.npy: truncated: shape (3,) needs 3 B of data, the file holds 2 B"},
      {npy("|u1", "(3,)", {0, 4, 7, 9}), "episode_starts.npy: 1 B after the 3 B of data"},
      {Bytes(good.begin(), good.begin() + 40), "episode_starts.npy: "},
      {Bytes(), "episode_starts.npy: "},
  };
  for (const auto& c : cases) {
    put_pair(npy("|u1", frames_shape(8), frame_data(8)), npy("|u1", "(8,)", Bytes(8, 1)));
    put(kDemoEpisodesFile, c.file);
    DemoFolder folder;
    folder.pairs = -1;
    expect_error(check(&folder), c.needle);
    EXPECT_EQ(folder.pairs, -1) << c.needle;  // untouched on failure
  }
  // Not a file at all: a dangling link is a file that cannot be opened, not a missing one.
  std::remove(path(kDemoEpisodesFile).c_str());
  ASSERT_EQ(::symlink("nowhere.npy", path(kDemoEpisodesFile).c_str()), 0);
  expect_error(check(), "episode_starts.npy: file: cannot open");
  std::remove(path(kDemoEpisodesFile).c_str());
  ASSERT_EQ(::mkdir(path(kDemoEpisodesFile).c_str(), 0700), 0);
  expect_error(check(), "episode_starts.npy: file: ");
  ::rmdir(path(kDemoEpisodesFile).c_str());
  ASSERT_TRUE(check().ok());
}

TEST_F(DemoFolderTest, AFolderWithoutEpisodeStartsHasNone) {
  put_pair(npy("|u1", frames_shape(2), frame_data(2)), npy("|u1", "(2,)", {1, 2}));
  DemoFolder folder;
  const Status status = check(&folder);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_FALSE(folder.has_episodes);
  EXPECT_EQ(folder.episodes, 0);
  EXPECT_EQ(folder.episodes_path[0], '\0');
  Bytes starts(2, 0xAA);
  const Status load = load_demo_episode_starts(folder, starts.data(), 2);
  EXPECT_EQ(load.code(), StatusCode::kFailedPrecondition);
  expect_error(load, "episode_starts.npy: not in ");
  expect_error(load, "its pairs carry no episode boundaries");
  EXPECT_EQ(starts, (Bytes{0xAA, 0xAA}));
  // A file that appears after the check is not this folder's.
  put(kDemoEpisodesFile, npy("|u1", "(1,)", {0}));
  EXPECT_EQ(load_demo_episode_starts(folder, starts.data(), 2).code(),
            StatusCode::kFailedPrecondition);
}

TEST_F(DemoFolderTest, RefusesEpisodeStartsChangedSinceTheyWereChecked) {
  put_pair(npy("|u1", frames_shape(4), frame_data(4)), npy("|u1", "(4,)", {1, 2, 3, 0}));
  put(kDemoEpisodesFile, npy("|u1", "(2,)", {0, 2}));
  DemoFolder folder;
  ASSERT_TRUE(check(&folder).ok());
  Bytes starts(4);
  put(kDemoEpisodesFile, npy("|u1", "(2,)", {0, 3}));
  Status load = load_demo_episode_starts(folder, starts.data(), 4);
  EXPECT_EQ(load.code(), StatusCode::kDataLoss);
  expect_error(load, "episode_starts.npy changed after it was checked: CRC32");
  put(kDemoEpisodesFile, npy("|u1", "(3,)", {0, 1, 2}));
  expect_error(load_demo_episode_starts(folder, starts.data(), 4),
               "episode_starts.npy holds 3 starts now, 2 when it was checked");
  // Refused before a start could land outside the caller's pairs.
  put(kDemoEpisodesFile, npy("|u1", "(2,)", {0, 200}));
  Bytes guarded(5, 0xAA);
  expect_error(load_demo_episode_starts(folder, guarded.data(), 4),
               "episode_starts.npy: start 1 is 200, past the last pair (3)");
  EXPECT_EQ(guarded[4], 0xAA);
  std::remove(path(kDemoEpisodesFile).c_str());
  expect_error(load_demo_episode_starts(folder, starts.data(), 4),
               "episode_starts.npy: file: cannot open");
}

TEST_F(DemoFolderTest, WriterRefusesToReplaceEpisodeStartsOrTakeBadFlags) {
  const Bytes frames = frame_data(3);
  const int32_t actions[3] = {2, 0, 3};
  const Bytes stale = npy("|u1", "(1,)", {0});
  put(kDemoEpisodesFile, stale);
  const uint8_t starts[3] = {1, 0, 1};
  struct stat info;
  // With starts to write, and without: a stale file would be read as these pairs' episodes.
  for (const uint8_t* given :
       {static_cast<const uint8_t*>(starts), static_cast<const uint8_t*>(nullptr)}) {
    const Status status = write_demo_folder(dir_.c_str(), frames.data(), actions, 3, given);
    EXPECT_EQ(status.code(), StatusCode::kFailedPrecondition);
    expect_error(status, "episode_starts.npy exists; not replacing it");
    EXPECT_EQ(get(kDemoEpisodesFile), stale);
    EXPECT_NE(::stat(path(kDemoFramesFile).c_str(), &info), 0);
    EXPECT_NE(::stat(path(kDemoActionsFile).c_str(), &info), 0);
  }
  std::remove(path(kDemoEpisodesFile).c_str());

  const uint8_t late[3] = {0, 1, 0};
  Status status = write_demo_folder(dir_.c_str(), frames.data(), actions, 3, late);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  expect_error(status, "episode_starts.npy: pair 0 has flag 0; the first pair always starts");
  const uint8_t two[3] = {1, 2, 0};
  status = write_demo_folder(dir_.c_str(), frames.data(), actions, 3, two);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  expect_error(status, "episode_starts.npy: pair 1 has flag 2, expected 0 or 1");
  for (const char* name : {kDemoFramesFile, kDemoActionsFile, kDemoEpisodesFile})
    EXPECT_NE(::stat(path(name).c_str(), &info), 0) << name;  // nothing written

  // The other two already there: episode_starts.npy is not written beside them either.
  ASSERT_TRUE(write_demo_folder(dir_.c_str(), frames.data(), actions, 3, nullptr).ok());
  expect_error(write_demo_folder(dir_.c_str(), frames.data(), actions, 3, starts),
               "frames.npy exists");
  EXPECT_NE(::stat(path(kDemoEpisodesFile).c_str(), &info), 0);
}

// Checking reads the actions and the starts in pieces through a stack buffer; an element past
// the first piece is still named by its index in the whole array. Checking, writing and loading
// allocate nothing.
TEST_F(DemoFolderTest, ChecksAndWritesLargeFoldersInPiecesWithoutAllocating) {
  const int n = 600;
  const Bytes frames = frame_data(n);
  std::vector<int32_t> actions(n);
  for (int i = 0; i < n; ++i)
    actions[i] = (i * 7) % 4;
  Bytes starts(n, 0);  // 300 episodes of 2 pairs: more than one piece of starts
  for (int i = 0; i < n; i += 2)
    starts[i] = 1;
  Bytes loaded(n, 0xAA);
  ASSERT_TRUE(heap_guard::active());
  uint64_t before = heap_guard::allocation_count();
  Status status = write_demo_folder(dir_.c_str(), frames.data(), actions.data(), n, starts.data());
  DemoFolder folder;
  if (status.ok()) status = check(&folder);
  if (status.ok()) status = load_demo_episode_starts(folder, loaded.data(), n);
  uint64_t allocations = heap_guard::allocation_count() - before;
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(folder.pairs, n);
  EXPECT_EQ(folder.episodes, 300);
  EXPECT_EQ(loaded, starts);
  const Bytes actions_file = get(kDemoActionsFile);
  ASSERT_EQ(actions_file.size(), 128u + 4u * n);
  for (int i = 0; i < n; ++i)  // '<i4' element by element, past the writer's first piece
    ASSERT_EQ(actions_file[128 + 4 * i], actions[i]) << i;
  const Bytes episodes_file = get(kDemoEpisodesFile);
  ASSERT_EQ(episodes_file.size(), 128u + 4u * 300);
  for (int k = 0; k < 300; ++k) {
    const int at = 128 + 4 * k;
    ASSERT_EQ(episodes_file[at] | episodes_file[at + 1] << 8, 2 * k) << k;
  }

  Bytes bad(n, 1);
  bad[517] = 4;
  put_pair(npy("|u1", frames_shape(n), frames), npy("|u1", "(600,)", bad));
  std::remove(path(kDemoEpisodesFile).c_str());
  expect_error(check(), "actions.npy: element 517 is 4, allowed 0..3");
  // Starts 0, 1, ..., 299, then 299 again: past the first piece of 256.
  Bytes repeated;
  for (int k = 0; k < 301; ++k) {
    const int value = k < 300 ? k : 299;
    repeated.push_back(static_cast<uint8_t>(value));
    repeated.push_back(static_cast<uint8_t>(value >> 8));
  }
  put_pair(npy("|u1", frames_shape(n), frames), npy("|u1", "(600,)", Bytes(n, 1)));
  put(kDemoEpisodesFile, npy("<u2", "(301,)", repeated));
  expect_error(check(), "episode_starts.npy: start 300 is 299, not after start 299 (299)");
}

class DemoFolderPathTest : public DemoFolderTest {
 protected:
  // Nested folders from dir_/<top> to a path of exactly `length` chars (a name may hold at most
  // 255), each kept in levels_ to be removed.
  std::string nested(const std::string& top, size_t length) {
    std::string path = dir_ + "/" + top;
    EXPECT_EQ(::mkdir(path.c_str(), 0700), 0);
    levels_.push_back(path);
    while (path.size() < length) {
      const size_t left = length - path.size();  // never leaves 1: a "/" with no name
      const size_t name = left <= 201 ? left - 1 : (left == 202 ? 199 : 200);
      path += "/" + std::string(name, 'e');
      levels_.push_back(path);
      EXPECT_EQ(::mkdir(path.c_str(), 0700), 0) << path.size();
    }
    EXPECT_EQ(path.size(), length);
    return path;
  }
  void TearDown() override {
    for (auto level = levels_.rbegin(); level != levels_.rend(); ++level) {
      for (const char* name : {kDemoFramesFile, kDemoActionsFile, kDemoEpisodesFile})
        std::remove((*level + "/" + name).c_str());
      ::rmdir(level->c_str());
    }
    DemoFolderTest::TearDown();
  }
  std::vector<std::string> levels_;
};

TEST_F(DemoFolderPathTest, RefusesPathsLongerThanItsBuffers) {
  const Bytes frames = frame_data(1);
  const int32_t action = 0;
  const uint8_t start = 1;
  // 1,020 chars fit a folder but not a folder plus "/frames.npy".
  const std::string long_dir = "/" + std::string(1019, 'd');
  DemoFolder folder;
  expect_error(check_demo_folder(long_dir.c_str(), 4, &folder),
               "frames.npy: path of 1031 chars in a folder of 1020, more than the 1023 allowed");
  int64_t pairs = 0;
  expect_error(read_demo_pairs(long_dir.c_str(), &pairs), "frames.npy: path of 1031 chars");
  expect_error(write_demo_folder(long_dir.c_str(), frames.data(), &action, 1, nullptr),
               "frames.npy: path of 1031 chars");
  const std::string longer = "/" + std::string(1023, 'd');
  expect_error(check_demo_folder(longer.c_str(), 4, &folder),
               "folder path of 1024 chars, more than the 1023 allowed");

  // The longest that fits: 1,023 chars with "/episode_starts.npy".
  const std::string fits = nested("a", 1023 - 19);
  const Status write = write_demo_folder(fits.c_str(), frames.data(), &action, 1, &start);
  ASSERT_TRUE(write.ok()) << write.message();
  const Status checked = check_demo_folder(fits.c_str(), 4, &folder);
  ASSERT_TRUE(checked.ok()) << checked.message();
  EXPECT_TRUE(folder.has_episodes);
  EXPECT_EQ(std::strlen(folder.episodes_path), 1023u);

  // One char more leaves room for frames.npy and actions.npy but not for episode_starts.npy:
  // refused whether or not that file is there, since a cut path could not tell.
  const std::string over = nested("b", 1023 - 18);
  const std::string expected =
      "episode_starts.npy: path of 1024 chars in a folder of 1005, more than the 1023 allowed";
  expect_error(write_demo_folder(over.c_str(), frames.data(), &action, 1, nullptr),
               expected.c_str());
  for (const char* name : {kDemoFramesFile, kDemoActionsFile}) {
    std::ifstream in(fits + "/" + name, std::ios::binary);
    std::ofstream out(over + "/" + name, std::ios::binary);
    out << in.rdbuf();
  }
  expect_error(check_demo_folder(over.c_str(), 4, &folder), expected.c_str());
}

TEST(DemoFolderCrc, TextIsEightLowercaseHexDigits) {
  EXPECT_STREQ(crc32_text(0x1a2b3c4du).text, "1a2b3c4d");
  EXPECT_STREQ(crc32_text(0xabcu).text, "00000abc");
  EXPECT_STREQ(crc32_text(0xFFFFFFFFu).text, "ffffffff");
}

}  // namespace
}  // namespace rls
