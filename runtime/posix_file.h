// Files on a POSIX host, through open/read/write/rename directly: no stdio buffers, so writing a
// checkpoint after startup allocates nothing. Host only (firmware has no file system).
#pragma once

#include <cstddef>

#include "runtime/byte_stream.h"
#include "runtime/status.h"

namespace rls {

// Writes `path` atomically: bytes go to "<path>.tmp", and commit() fsyncs and renames it over
// `path`. Destroyed without commit(), the temporary is removed and `path` is untouched.
class AtomicFileWriter final : public ByteSink {
 public:
  static constexpr size_t kMaxPath = 1024;

  AtomicFileWriter() = default;
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  Status open(const char* path);
  Status write(const void* data, size_t bytes) override;
  Status commit();

 private:
  int fd_ = -1;
  char path_[kMaxPath] = {};
  char temporary_[kMaxPath + 8] = {};
};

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
  size_t position_ = 0;
  char path_[AtomicFileWriter::kMaxPath] = {};
};

}  // namespace rls
