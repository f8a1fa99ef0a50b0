#include "runtime/posix_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace rls {

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(temporary_);
  }
}

Status AtomicFileWriter::open(const char* path) {
  if (fd_ >= 0) return Status::Error(StatusCode::kFailedPrecondition, "file: already open");
  const size_t length = std::strlen(path);
  if (length == 0 || length >= kMaxPath) {
    return Status::Error(StatusCode::kInvalidArgument, "file: path of %zu chars (allowed 1..%zu)",
                         length, kMaxPath - 1);
  }
  std::memcpy(path_, path, length + 1);
  std::snprintf(temporary_, sizeof(temporary_), "%s.tmp", path);
  fd_ = ::open(temporary_, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    return Status::Error(StatusCode::kIoError, "file: cannot create %s: %s", temporary_,
                         std::strerror(errno));
  }
  return Status::Ok();
}

Status AtomicFileWriter::write(const void* data, size_t bytes) {
  if (fd_ < 0) return Status::Error(StatusCode::kFailedPrecondition, "file: not open");
  const uint8_t* p = static_cast<const uint8_t*>(data);
  while (bytes > 0) {
    const ssize_t written = ::write(fd_, p, bytes);
    if (written < 0) {
      if (errno == EINTR) continue;
      return Status::Error(StatusCode::kIoError, "file: writing %s: %s", temporary_,
                           std::strerror(errno));
    }
    p += written;
    bytes -= static_cast<size_t>(written);
  }
  return Status::Ok();
}

Status AtomicFileWriter::commit() {
  if (fd_ < 0) return Status::Error(StatusCode::kFailedPrecondition, "file: not open");
  const bool synced = ::fsync(fd_) == 0;
  const bool closed = ::close(fd_) == 0;
  fd_ = -1;
  if (!synced || !closed || ::rename(temporary_, path_) != 0) {
    const int error = errno;
    ::unlink(temporary_);
    return Status::Error(StatusCode::kIoError, "file: cannot commit %s: %s", path_,
                         std::strerror(error));
  }
  return Status::Ok();
}

FileReader::~FileReader() {
  if (fd_ >= 0) ::close(fd_);
}

Status FileReader::open(const char* path) {
  if (fd_ >= 0) return Status::Error(StatusCode::kFailedPrecondition, "file: already open");
  std::snprintf(path_, sizeof(path_), "%s", path);
  fd_ = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) {
    return Status::Error(StatusCode::kIoError, "file: cannot open %s: %s", path,
                         std::strerror(errno));
  }
  struct stat info;
  if (::fstat(fd_, &info) != 0 || !S_ISREG(info.st_mode)) {
    return Status::Error(StatusCode::kIoError, "file: %s is not a regular file", path);
  }
  size_ = static_cast<size_t>(info.st_size);
  position_ = 0;
  return Status::Ok();
}

Status FileReader::read(void* data, size_t bytes) {
  if (fd_ < 0) return Status::Error(StatusCode::kFailedPrecondition, "file: not open");
  uint8_t* p = static_cast<uint8_t*>(data);
  while (bytes > 0) {
    const ssize_t got = ::read(fd_, p, bytes);
    if (got < 0) {
      if (errno == EINTR) continue;
      return Status::Error(StatusCode::kIoError, "file: reading %s: %s", path_,
                           std::strerror(errno));
    }
    if (got == 0) {
      return Status::Error(StatusCode::kDataLoss, "file: %s ends at byte %zu, %zu more expected",
                           path_, position_, bytes);
    }
    p += got;
    position_ += static_cast<size_t>(got);
    bytes -= static_cast<size_t>(got);
  }
  return Status::Ok();
}

}  // namespace rls
