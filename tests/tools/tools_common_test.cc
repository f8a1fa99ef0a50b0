// tools/common's file helpers and the run directory's file names (which scripts/, the docs and
// other runs' readers rely on).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tools/common/external_task.h"
#include "tools/common/files.h"
#include "tools/common/run_dir.h"

namespace rls::tools {
namespace {

std::string temporary_path(const char* what) {
  return testing::TempDir() + "rls_tools_common_test_" + std::to_string(::getpid()) + "_" + what;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(ToolFiles, WritesAtomicallyAndOverwrites) {
  const std::string path = temporary_path("bytes.bin");
  ASSERT_TRUE(write_file_atomically(path, {1, 2, 3}).ok());
  ASSERT_TRUE(write_file_atomically(path, {4, 5}).ok());
  EXPECT_EQ(read_all(path), std::string("\x04\x05", 2));
  EXPECT_NE(::access((path + ".tmp").c_str(), F_OK), 0) << "temporary left behind";
  std::remove(path.c_str());
}

TEST(ToolFiles, WritesTextAtomically) {
  const std::string path = temporary_path("text.txt");
  ASSERT_TRUE(write_text_atomically(path, "first\n").ok());
  ASSERT_TRUE(write_text_atomically(path, "grid=5\n").ok());
  EXPECT_EQ(read_all(path), "grid=5\n");
  std::remove(path.c_str());
}

TEST(ToolFiles, UnwritablePathIsAnIoErrorNamingIt) {
  const Status status = write_file_atomically("/nonexistent-rls-dir/x.png", {1});
  EXPECT_EQ(status.code(), StatusCode::kIoError);
  EXPECT_NE(std::string(status.message()).find("/nonexistent-rls-dir/x.png"), std::string::npos)
      << status.message();
}

TEST(ToolFiles, AbsolutePathDropsDotsAndDoubledSlashes) {
  EXPECT_EQ(absolute_path("/a//b/./c/../d/"), "/a/b/d");
  EXPECT_EQ(absolute_path("/.."), "/");
  char cwd[4096];
  ASSERT_NE(::getcwd(cwd, sizeof(cwd)), nullptr);
  EXPECT_EQ(absolute_path("x/./y"), absolute_path(std::string(cwd) + "/x/y"));
}

TEST(ToolFiles, FileExistsOnlyForRegularFiles) {
  const std::string dir = temporary_path("dir");
  std::string error;
  ASSERT_TRUE(make_directories(dir + "/a/b", &error)) << error;
  ASSERT_TRUE(write_text_atomically(dir + "/a/f", "x").ok());
  EXPECT_TRUE(path_exists(dir + "/a/b"));
  EXPECT_FALSE(file_exists(dir + "/a/b"));
  EXPECT_TRUE(file_exists(dir + "/a/f"));
  EXPECT_FALSE(path_exists(dir + "/a/none"));
  EXPECT_EQ(directory_entries(dir + "/a"), (std::vector<std::string>{"b", "f"}));
  EXPECT_TRUE(directory_entries(dir + "/a/none").empty());
  EXPECT_FALSE(make_directories(dir + "/a/f/g", &error));
  std::remove((dir + "/a/f").c_str());
  ::rmdir((dir + "/a/b").c_str());
  ::rmdir((dir + "/a").c_str());
  ::rmdir(dir.c_str());
}

// The names are a contract: the README lists them, scripts/ read them, older runs hold them.
TEST(RunDirectory, NamesItsFiles) {
  const RunDir run("runs/5x5");
  EXPECT_EQ(run.path(), "runs/5x5");
  EXPECT_EQ(run.args_file(), "runs/5x5/args");
  EXPECT_EQ(run.checkpoint_file(), "runs/5x5/checkpoint");
  EXPECT_EQ(run.scores_file(), "runs/5x5/scores.csv");
  EXPECT_EQ(run.summary_file(), "runs/5x5/summary.json");
  EXPECT_EQ(run.lock_file(), "runs/5x5/lock");
}

TEST(RunDirectory, OnlyTheCheckpointMakesARunResumable) {
  for (const char* name : {"args", "scores.csv", "summary.json", "lock"})
    EXPECT_TRUE(RunDir::is_pre_checkpoint_file(name)) << name;
  for (const char* name : {"checkpoint", "checkpoint.tmp", "scores.csv.tmp", "notes.txt"})
    EXPECT_FALSE(RunDir::is_pre_checkpoint_file(name)) << name;
}

TEST(RunDirectory, ReadsProgressFromScoresAndSummary) {
  const std::string dir = temporary_path("run");
  std::string error;
  ASSERT_TRUE(make_directories(dir, &error)) << error;
  const RunDir run(dir);
  EXPECT_EQ(recorded_epochs(dir), 0);
  EXPECT_EQ(summarised_epochs(dir), -1);
  ASSERT_TRUE(write_text_atomically(run.scores_file(), "epoch,score\n1,0\n2,1\n\n").ok());
  ASSERT_TRUE(write_text_atomically(run.summary_file(), "{\n  \"epochs_completed\": 7,\n}\n").ok());
  EXPECT_EQ(recorded_epochs(dir), 2);
  EXPECT_EQ(summarised_epochs(dir), 7);
  std::remove(run.scores_file().c_str());
  std::remove(run.summary_file().c_str());
  ::rmdir(dir.c_str());
}

TEST(RunDirectory, LockIsExclusiveWhileHeld) {
  const std::string dir = temporary_path("locked");
  std::string error;
  ASSERT_TRUE(make_directories(dir, &error)) << error;
  {
    RunLock first;
    ASSERT_TRUE(first.acquire(dir, &error)) << error;
    EXPECT_TRUE(run_is_locked(dir));
    RunLock second;
    EXPECT_FALSE(second.acquire(dir, &error));
    EXPECT_NE(error.find("another process"), std::string::npos) << error;
  }
  EXPECT_FALSE(run_is_locked(dir));
  std::remove(RunDir(dir).lock_file().c_str());
  ::rmdir(dir.c_str());
}

}  // namespace
}  // namespace rls::tools

// --env-cmd's split (docs/PROTOCOL.md): spaces and tabs separate, single quotes keep.
TEST(ExternalTask, SplitCommand) {
  std::vector<std::string> args;
  std::string error;
  ASSERT_TRUE(rls::tools::split_command("  python3\t'my env.py' --name='a b'c  x ", &args, &error));
  EXPECT_EQ(args, (std::vector<std::string>{"python3", "my env.py", "--name=a bc", "x"}));
  ASSERT_TRUE(rls::tools::split_command("a '' b", &args, &error));
  EXPECT_EQ(args, (std::vector<std::string>{"a", "", "b"}));
  ASSERT_TRUE(rls::tools::split_command("it''s \"q\"", &args, &error));
  EXPECT_EQ(args, (std::vector<std::string>{"its", "\"q\""}));
  EXPECT_FALSE(rls::tools::split_command("a 'b", &args, &error));
  EXPECT_NE(error.find("character 3"), std::string::npos) << error;
  EXPECT_FALSE(rls::tools::split_command("   ", &args, &error));
  EXPECT_FALSE(rls::tools::split_command("a\nb", &args, &error));
}
