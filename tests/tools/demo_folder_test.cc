// A demonstration folder (tools/common/demo_folder) on files the test writes: the checks that tie the
// two files together (pair counts, the frame shape, the action range, n = 0 and the run's bound),
// the CRC32s against the bytes on disk, loading into caller storage without allocating, refusing
// a file changed since it was checked, and `record`'s writer refusing to replace a file.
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
#include "runtime/heap_guard.h"
#include "tools/common/demo_folder.h"

namespace rls::sim {
namespace {

using Bytes = std::vector<uint8_t>;

// A version 1.0 .npy file, header padded as NumPy pads it.
Bytes npy(const std::string& descr, const std::string& shape, const Bytes& data) {
  std::string text = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  text += std::string(63 - (10 + text.size()) % 64, ' ') + "\n";
  Bytes out = {0x93,
               'N',
               'U',
               'M',
               'P',
               'Y',
               1,
               0,
               static_cast<uint8_t>(text.size()),
               static_cast<uint8_t>(text.size() >> 8)};
  out.insert(out.end(), text.begin(), text.end());
  out.insert(out.end(), data.begin(), data.end());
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
    return check_demo_folder(dir_, 4, folder != nullptr ? folder : &local);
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
  EXPECT_EQ(folder.frames_path, folder.dir + "/frames.npy");
  int64_t pairs = 0;
  ASSERT_TRUE(read_demo_pairs(dir_, &pairs).ok());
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
  expect_error(read_demo_pairs(dir_, &pairs), "holds 3 actions");
  std::remove(path(kDemoActionsFile).c_str());
  expect_error(check(), "actions.npy: file: cannot open");
  std::remove(path(kDemoFramesFile).c_str());
  expect_error(check(), "frames.npy: file: cannot open");
}

TEST_F(DemoFolderTest, WriterRoundTripsAndRefusesToReplaceFiles) {
  const Bytes frames = frame_data(3);
  const int32_t actions[3] = {2, 0, 3};
  ASSERT_TRUE(write_demo_folder(dir_, frames.data(), actions, 3).ok());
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
  expect_error(write_demo_folder(dir_, frames.data(), other, 3), "frames.npy exists");
  EXPECT_EQ(get(kDemoFramesFile), frames_before);
  EXPECT_EQ(get(kDemoActionsFile), actions_file);
  std::remove(path(kDemoFramesFile).c_str());
  expect_error(write_demo_folder(dir_, frames.data(), other, 3), "actions.npy exists");
  struct stat info;
  EXPECT_NE(::stat(path(kDemoFramesFile).c_str(), &info), 0);  // nothing half written
  EXPECT_EQ(get(kDemoActionsFile), actions_file);
}

}  // namespace
}  // namespace rls::sim
