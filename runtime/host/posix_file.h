// Files on a POSIX host, through open/read/write/rename directly: no stdio buffers, so writing a
// checkpoint after startup allocates nothing. Host only (firmware has no file system). Every
// system call on a file goes through runtime/host/io_faults.h's hook, so a test can fail each in
// turn.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/byte_stream.h"
#include "runtime/status.h"

namespace rls {

// Writes `path` atomically: bytes go to "<path>.tmp", and commit() fsyncs and renames it over
// `path`. Destroyed without commit(), the temporary is removed and `path` is untouched. Small
// writes are gathered in a buffer inside the object (no heap), so a checkpoint of many fields is
// a few large write calls.
class AtomicFileWriter final : public ByteSink {
 public:
  static constexpr size_t kMaxPath = 1024;
  static constexpr size_t kBufferBytes = 32 * 1024;

  AtomicFileWriter() = default;
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  Status open(const char* path);
  Status write(const void* data, size_t bytes) override;
  // After any failed write, refuses (and removes the temporary) rather than rename a file with a
  // hole in it over `path`.
  Status commit();

 private:
  Status write_out(const uint8_t* data, size_t bytes);
  Status abandon(Status status);

  int fd_ = -1;
  bool failed_ = false;
  size_t buffered_ = 0;
  char path_[kMaxPath] = {};
  char temporary_[kMaxPath + 8] = {};
  uint8_t buffer_[kBufferBytes];
};

// Appends to `path` in place (scores.csv: a row per epoch that readers may look at while the run
// goes on), one write call per write(), with the same error reporting as AtomicFileWriter.
class AppendFileWriter final : public ByteSink {
 public:
  enum class Mode { kTruncate, kAppend };

  AppendFileWriter() = default;
  ~AppendFileWriter();
  AppendFileWriter(const AppendFileWriter&) = delete;
  AppendFileWriter& operator=(const AppendFileWriter&) = delete;

  Status open(const char* path, Mode mode);
  // After a failed write the file may end in part of that write: later writes are refused, so
  // nothing is appended after the torn piece.
  Status write(const void* data, size_t bytes) override;
  // fsync: what was written is on the disk before the caller records that it is.
  Status sync();
  Status close();

 private:
  int fd_ = -1;
  bool failed_ = false;
  char path_[AtomicFileWriter::kMaxPath] = {};
};

// Reads a whole file front to back through a buffer inside the object (no heap).
class FileReader final : public ByteSource {
 public:
  FileReader() = default;
  ~FileReader();
  FileReader(const FileReader&) = delete;
  FileReader& operator=(const FileReader&) = delete;

  Status open(const char* path);
  Status read(void* data, size_t bytes) override;
  // Size of the open file in bytes.
  size_t size() const { return size_; }

 private:
  int fd_ = -1;
  size_t size_ = 0;
  size_t position_ = 0;  // bytes handed to the caller
  size_t begin_ = 0;     // the buffer's unread bytes are [begin_, end_)
  size_t end_ = 0;
  char path_[AtomicFileWriter::kMaxPath] = {};
  uint8_t buffer_[AtomicFileWriter::kBufferBytes];
};

}  // namespace rls
