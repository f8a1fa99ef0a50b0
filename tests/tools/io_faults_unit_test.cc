// runtime/host/io_faults.h through the file layer it guards: the operations are numbered as the
// programs' logs show them, each one fails when armed with the errno asked for, the file under its
// final name stays as it was, and a failed writer never commits.
#include "runtime/host/io_faults.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include "runtime/host/posix_file.h"
#include "tools/common/files.h"

namespace rls {
namespace {

class IoFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/rls_io_faults_XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    io_faults::disarm();
    for (const std::string& name : tools::directory_entries(dir_))
      ::unlink((dir_ + "/" + name).c_str());
    ::rmdir(dir_.c_str());
  }
  std::string path(const char* name) const { return dir_ + "/" + name; }
  std::string read(const std::string& p) const {
    std::vector<uint8_t> bytes;
    std::string error;
    if (!tools::read_whole_file(p, &bytes, &error)) return "<" + error + ">";
    return std::string(bytes.begin(), bytes.end());
  }

  std::string dir_;
};

// open, write, fsync, close, rename: the five operations of a small atomic write.
Status write_small(const std::string& p, const std::string& text) {
  return tools::write_text_atomically(p, text);
}

TEST_F(IoFaults, CountsTheOperationsOfAnAtomicWrite) {
  io_faults::count_only();
  ASSERT_TRUE(write_small(path("a"), "new\n").ok());
  EXPECT_EQ(io_faults::count(), 5u);
  // A big write goes past the writer's buffer in one call: still one operation.
  io_faults::count_only();
  const std::vector<uint8_t> big(3 * AtomicFileWriter::kBufferBytes + 5, 7);
  ASSERT_TRUE(tools::write_file_atomically(path("b"), big).ok());
  EXPECT_EQ(io_faults::count(), 5u);
  io_faults::disarm();
  ASSERT_TRUE(write_small(path("c"), "x").ok());
  EXPECT_EQ(io_faults::count(), 5u) << "disarmed, nothing is counted";
}

TEST_F(IoFaults, EachOperationOfAnAtomicWriteFailsAndTheOldFileStays) {
  const char* const steps[] = {"cannot create", "writing", "(fsync)", "(close)", "(rename)"};
  for (io_faults::Fault fault : {io_faults::Fault::kEio, io_faults::Fault::kEnospc}) {
    for (uint64_t n = 1; n <= 5; ++n) {
      ASSERT_TRUE(write_small(path("f"), "old\n").ok());
      io_faults::arm(n, fault);
      const Status status = write_small(path("f"), "new contents\n");
      io_faults::disarm();
      ASSERT_FALSE(status.ok()) << n;
      EXPECT_EQ(status.code(), StatusCode::kIoError);
      const std::string message = status.message();
      EXPECT_NE(message.find(path("f")), std::string::npos) << message;
      EXPECT_NE(message.find(steps[n - 1]), std::string::npos) << message;
      const char* reason = std::strerror(fault == io_faults::Fault::kEio ? EIO : ENOSPC);
      EXPECT_NE(message.find(reason), std::string::npos) << message;
      EXPECT_EQ(read(path("f")), "old\n") << n;
      EXPECT_FALSE(tools::path_exists(path("f.tmp"))) << n;
    }
  }
}

TEST_F(IoFaults, AWriterWhoseWriteFailedNeverCommits) {
  ASSERT_TRUE(write_small(path("g"), "old\n").ok());
  AtomicFileWriter writer;
  ASSERT_TRUE(writer.open(path("g").c_str()).ok());
  const std::vector<uint8_t> big(2 * AtomicFileWriter::kBufferBytes, 1);
  io_faults::arm(1, io_faults::Fault::kEio);
  EXPECT_FALSE(writer.write(big.data(), big.size()).ok());
  io_faults::disarm();
  // The caller ignores the error and goes on: the file must not become what was written.
  EXPECT_FALSE(writer.write("tail", 4).ok());
  const Status committed = writer.commit();
  EXPECT_FALSE(committed.ok());
  EXPECT_NE(std::string(committed.message()).find("not committing"), std::string::npos)
      << committed.message();
  EXPECT_EQ(read(path("g")), "old\n");
  EXPECT_FALSE(tools::path_exists(path("g.tmp")));
}

TEST_F(IoFaults, AFullDiskTearsAnAppendAndNothingFollowsIt) {
  AppendFileWriter out;
  ASSERT_TRUE(out.open(path("s").c_str(), AppendFileWriter::Mode::kTruncate).ok());
  ASSERT_TRUE(out.write("header\n", 7).ok());
  io_faults::arm(1, io_faults::Fault::kEnospc);
  const Status torn = out.write("0123456789\n", 11);
  io_faults::disarm();
  ASSERT_FALSE(torn.ok());
  EXPECT_NE(std::string(torn.message()).find(path("s")), std::string::npos) << torn.message();
  EXPECT_EQ(read(path("s")), "header\n01234") << "half of the write, as a full disk takes";
  EXPECT_FALSE(out.write("more\n", 5).ok()) << "nothing is appended after a torn write";
  EXPECT_TRUE(out.close().ok());
  EXPECT_EQ(read(path("s")), "header\n01234");
  // Appending mode keeps what is there; each of open, write, fsync and close can fail.
  const char* const steps[] = {"for writing", "writing", "cannot sync", "closing"};
  for (uint64_t n = 1; n <= 4; ++n) {
    io_faults::arm(n, io_faults::Fault::kEio);
    AppendFileWriter again;
    Status status = again.open(path("s").c_str(), AppendFileWriter::Mode::kAppend);
    if (status.ok()) status = again.write("x\n", 2);
    if (status.ok()) status = again.sync();
    if (status.ok()) status = again.close();
    io_faults::disarm();
    ASSERT_FALSE(status.ok()) << n;
    EXPECT_NE(std::string(status.message()).find(steps[n - 1]), std::string::npos)
        << status.message();
    EXPECT_EQ(io_faults::count(), n);
  }
}

TEST_F(IoFaults, ReadsAreCountedAndFail) {
  const std::vector<uint8_t> bytes(3 * AtomicFileWriter::kBufferBytes + 100, 9);
  ASSERT_TRUE(tools::write_file_atomically(path("r"), bytes).ok());
  // Small reads come from the reader's buffer: 100 reads of 1,000 bytes are 4 read calls.
  io_faults::count_only();
  FileReader reader;
  ASSERT_TRUE(reader.open(path("r").c_str()).ok());
  std::vector<uint8_t> got(bytes.size());
  for (size_t at = 0; at < got.size(); at += 1000) {
    const size_t n = got.size() - at < 1000 ? got.size() - at : 1000;
    ASSERT_TRUE(reader.read(got.data() + at, n).ok()) << at;
  }
  EXPECT_EQ(got, bytes);
  const uint64_t operations = io_faults::count();
  EXPECT_EQ(operations, 5u) << "one open, four reads";
  for (uint64_t n = 1; n <= operations; ++n) {
    io_faults::arm(n, io_faults::Fault::kEio);
    FileReader again;
    Status status = again.open(path("r").c_str());
    for (size_t at = 0; status.ok() && at < got.size(); at += 1000)
      status = again.read(got.data() + at, got.size() - at < 1000 ? got.size() - at : 1000);
    io_faults::disarm();
    ASSERT_FALSE(status.ok()) << n;
    EXPECT_NE(std::string(status.message()).find(path("r")), std::string::npos) << status.message();
  }
  // read_whole_file reads through the same layer: one open and one read, either can fail.
  for (uint64_t n = 1; n <= 2; ++n) {
    io_faults::arm(n, io_faults::Fault::kEio);
    std::vector<uint8_t> out;
    std::string error;
    EXPECT_FALSE(tools::read_whole_file(path("r"), &out, &error)) << n;
    io_faults::disarm();
    EXPECT_NE(error.find(path("r")), std::string::npos) << error;
  }
  // Past its end the reader says where the file ended, as before it had a buffer.
  FileReader short_reader;
  ASSERT_TRUE(short_reader.open(path("r").c_str()).ok());
  std::vector<uint8_t> more(bytes.size() + 10);
  const Status past = short_reader.read(more.data(), more.size());
  ASSERT_FALSE(past.ok());
  EXPECT_EQ(past.code(), StatusCode::kDataLoss);
  const std::string expected = "ends at byte " + std::to_string(bytes.size()) + ", 10 more";
  EXPECT_NE(std::string(past.message()).find(expected), std::string::npos) << past.message();
}

TEST(IoFaultsParse, TakesTheThreeFaultsAndRefusesTheRest) {
  uint64_t n = 0;
  io_faults::Fault fault = io_faults::Fault::kNone;
  char error[256];
  ASSERT_TRUE(io_faults::parse_fault("12:EIO", &n, &fault, error, sizeof(error)));
  EXPECT_EQ(n, 12u);
  EXPECT_EQ(fault, io_faults::Fault::kEio);
  ASSERT_TRUE(io_faults::parse_fault("1:enospc", &n, &fault, error, sizeof(error)));
  EXPECT_EQ(fault, io_faults::Fault::kEnospc);
  ASSERT_TRUE(io_faults::parse_fault("99999:KILL", &n, &fault, error, sizeof(error)));
  EXPECT_EQ(n, 99999u);
  EXPECT_EQ(fault, io_faults::Fault::kKill);
  for (const char* bad : {"", "EIO", "3", "3:", ":EIO", "0:EIO", "-1:EIO", "3:EPERM", "3:EIO:x",
                          "x3:EIO", "99999999999999999999:EIO"}) {
    EXPECT_FALSE(io_faults::parse_fault(bad, &n, &fault, error, sizeof(error))) << bad;
    EXPECT_NE(std::string(error).find("is not N:EIO, N:ENOSPC or N:KILL"), std::string::npos)
        << error;
  }
}

}  // namespace
}  // namespace rls
