#include "runtime/host/posix_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "runtime/host/io_faults.h"

namespace rls {
namespace {

using io_faults::Op;

// The system calls, each behind the fault hook: -1 with errno set, as the call itself would.
int hooked_open(const char* path, int flags, mode_t mode) {
  if (const int error = io_faults::before(Op::kOpen, path)) {
    errno = error;
    return -1;
  }
  return ::open(path, flags, mode);
}

ssize_t hooked_write(int fd, const uint8_t* data, size_t bytes, const char* path) {
  if (const int error = io_faults::before(Op::kWrite, path)) {
    // A full disk takes part of a write before it refuses the rest: the injected ENOSPC does
    // the same, so the callers' handling of a torn tail is tried too.
    if (error == ENOSPC && bytes > 1) (void)!::write(fd, data, bytes / 2);
    errno = error;
    return -1;
  }
  return ::write(fd, data, bytes);
}

int hooked_fsync(int fd, const char* path) {
  if (const int error = io_faults::before(Op::kFsync, path)) {
    errno = error;
    return -1;
  }
  return ::fsync(fd);
}

int hooked_close(int fd, const char* path) {
  if (const int error = io_faults::before(Op::kClose, path)) {
    // The descriptor is gone whatever close() reports (POSIX leaves it unspecified; Linux
    // always releases it): release it, then report the failure.
    ::close(fd);
    errno = error;
    return -1;
  }
  return ::close(fd);
}

int hooked_rename(const char* from, const char* to) {
  if (const int error = io_faults::before(Op::kRename, to)) {
    errno = error;
    return -1;
  }
  return ::rename(from, to);
}

// Writes all of `bytes`; 0 or the errno of the failed call.
int write_fully(int fd, const uint8_t* p, size_t bytes, const char* path) {
  while (bytes > 0) {
    const ssize_t written = hooked_write(fd, p, bytes, path);
    if (written < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    p += written;
    bytes -= static_cast<size_t>(written);
  }
  return 0;
}

Status check_path(const char* path) {
  const size_t length = std::strlen(path);
  if (length == 0 || length >= AtomicFileWriter::kMaxPath) {
    return Status::Error(StatusCode::kInvalidArgument, "file: path of %zu chars (allowed 1..%zu)",
                         length, AtomicFileWriter::kMaxPath - 1);
  }
  return Status::Ok();
}

}  // namespace

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(temporary_);
  }
}

Status AtomicFileWriter::open(const char* path) {
  if (fd_ >= 0) return Status::Error(StatusCode::kFailedPrecondition, "file: already open");
  RLS_RETURN_IF_ERROR(check_path(path));
  std::snprintf(path_, sizeof(path_), "%s", path);
  std::snprintf(temporary_, sizeof(temporary_), "%s.tmp", path);
  failed_ = false;
  buffered_ = 0;
  fd_ = hooked_open(temporary_, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    return Status::Error(StatusCode::kIoError, "file: cannot create %s: %s", temporary_,
                         std::strerror(errno));
  }
  return Status::Ok();
}

Status AtomicFileWriter::write_out(const uint8_t* data, size_t bytes) {
  if (const int error = write_fully(fd_, data, bytes, temporary_)) {
    failed_ = true;
    return Status::Error(StatusCode::kIoError, "file: writing %s: %s", temporary_,
                         std::strerror(error));
  }
  return Status::Ok();
}

Status AtomicFileWriter::write(const void* data, size_t bytes) {
  if (fd_ < 0) return Status::Error(StatusCode::kFailedPrecondition, "file: not open");
  if (failed_) {
    return Status::Error(StatusCode::kIoError, "file: writing %s: an earlier write failed",
                         temporary_);
  }
  const uint8_t* p = static_cast<const uint8_t*>(data);
  if (bytes <= kBufferBytes - buffered_) {
    std::memcpy(buffer_ + buffered_, p, bytes);
    buffered_ += bytes;
    return Status::Ok();
  }
  if (buffered_ > 0) {
    RLS_RETURN_IF_ERROR(write_out(buffer_, buffered_));
    buffered_ = 0;
  }
  if (bytes >= kBufferBytes) return write_out(p, bytes);
  std::memcpy(buffer_, p, bytes);
  buffered_ = bytes;
  return Status::Ok();
}

Status AtomicFileWriter::abandon(Status status) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(temporary_);
  return status;
}

Status AtomicFileWriter::commit() {
  if (fd_ < 0) return Status::Error(StatusCode::kFailedPrecondition, "file: not open");
  if (failed_) {
    return abandon(Status::Error(
        StatusCode::kIoError, "file: not committing %s: a write to %s failed", path_, temporary_));
  }
  if (buffered_ > 0) {
    const Status written = write_out(buffer_, buffered_);
    buffered_ = 0;
    if (!written.ok()) return abandon(written);
  }
  const char* step = nullptr;
  if (hooked_fsync(fd_, temporary_) != 0) step = "fsync";
  const int error = errno;
  const int fd = fd_;
  fd_ = -1;
  if (hooked_close(fd, temporary_) != 0 && step == nullptr) step = "close";
  if (step == nullptr && hooked_rename(temporary_, path_) != 0) step = "rename";
  if (step != nullptr) {
    const int reason = std::strcmp(step, "fsync") == 0 ? error : errno;
    ::unlink(temporary_);
    return Status::Error(StatusCode::kIoError, "file: cannot commit %s (%s): %s", path_, step,
                         std::strerror(reason));
  }
  return Status::Ok();
}

AppendFileWriter::~AppendFileWriter() {
  if (fd_ >= 0) ::close(fd_);
}

Status AppendFileWriter::open(const char* path, Mode mode) {
  if (fd_ >= 0) return Status::Error(StatusCode::kFailedPrecondition, "file: already open");
  RLS_RETURN_IF_ERROR(check_path(path));
  std::snprintf(path_, sizeof(path_), "%s", path);
  failed_ = false;
  const int how = mode == Mode::kAppend ? O_APPEND : O_TRUNC;
  fd_ = hooked_open(path_, O_WRONLY | O_CREAT | how | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    return Status::Error(StatusCode::kIoError, "file: cannot open %s for writing: %s", path_,
                         std::strerror(errno));
  }
  return Status::Ok();
}

Status AppendFileWriter::write(const void* data, size_t bytes) {
  if (fd_ < 0) return Status::Error(StatusCode::kFailedPrecondition, "file: not open");
  if (failed_) {
    return Status::Error(StatusCode::kIoError, "file: writing %s: an earlier write failed", path_);
  }
  if (const int error = write_fully(fd_, static_cast<const uint8_t*>(data), bytes, path_)) {
    failed_ = true;
    return Status::Error(StatusCode::kIoError, "file: writing %s: %s", path_, std::strerror(error));
  }
  return Status::Ok();
}

Status AppendFileWriter::sync() {
  if (fd_ < 0) return Status::Error(StatusCode::kFailedPrecondition, "file: not open");
  if (hooked_fsync(fd_, path_) != 0) {
    // What a failed fsync left on the disk is unknown: nothing may be appended after it.
    failed_ = true;
    return Status::Error(StatusCode::kIoError, "file: cannot sync %s: %s", path_,
                         std::strerror(errno));
  }
  return Status::Ok();
}

Status AppendFileWriter::close() {
  if (fd_ < 0) return Status::Ok();
  const int fd = fd_;
  fd_ = -1;
  if (hooked_close(fd, path_) != 0) {
    return Status::Error(StatusCode::kIoError, "file: closing %s: %s", path_, std::strerror(errno));
  }
  return Status::Ok();
}

FileReader::~FileReader() {
  if (fd_ >= 0) ::close(fd_);
}

Status FileReader::open(const char* path) {
  if (fd_ >= 0) return Status::Error(StatusCode::kFailedPrecondition, "file: already open");
  std::snprintf(path_, sizeof(path_), "%s", path);
  fd_ = hooked_open(path, O_RDONLY | O_CLOEXEC, 0);
  if (fd_ < 0) {
    return Status::Error(StatusCode::kIoError, "file: cannot open %s: %s", path,
                         std::strerror(errno));
  }
  struct stat info;
  if (::fstat(fd_, &info) != 0 || !S_ISREG(info.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    return Status::Error(StatusCode::kIoError, "file: %s is not a regular file", path);
  }
  size_ = static_cast<size_t>(info.st_size);
  position_ = 0;
  begin_ = end_ = 0;
  return Status::Ok();
}

Status FileReader::read(void* data, size_t bytes) {
  if (fd_ < 0) return Status::Error(StatusCode::kFailedPrecondition, "file: not open");
  uint8_t* p = static_cast<uint8_t*>(data);
  while (bytes > 0) {
    if (begin_ < end_) {
      const size_t take = bytes < end_ - begin_ ? bytes : end_ - begin_;
      std::memcpy(p, buffer_ + begin_, take);
      begin_ += take;
      p += take;
      position_ += take;
      bytes -= take;
      continue;
    }
    // Large reads go straight to the caller's memory; small ones refill the buffer.
    const bool direct = bytes >= sizeof(buffer_);
    if (const int error = io_faults::before(Op::kRead, path_)) {
      return Status::Error(StatusCode::kIoError, "file: reading %s: %s", path_,
                           std::strerror(error));
    }
    const ssize_t got = ::read(fd_, direct ? p : buffer_, direct ? bytes : sizeof(buffer_));
    if (got < 0) {
      if (errno == EINTR) continue;
      return Status::Error(StatusCode::kIoError, "file: reading %s: %s", path_,
                           std::strerror(errno));
    }
    if (got == 0) {
      return Status::Error(StatusCode::kDataLoss, "file: %s ends at byte %zu, %zu more expected",
                           path_, position_, bytes);
    }
    if (direct) {
      p += got;
      position_ += static_cast<size_t>(got);
      bytes -= static_cast<size_t>(got);
    } else {
      begin_ = 0;
      end_ = static_cast<size_t>(got);
    }
  }
  return Status::Ok();
}

}  // namespace rls
